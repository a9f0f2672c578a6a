# The occlusion benchmark's Hopper-V and Hopper-P on a CPU (issue: evidence on the paper's benchmarks): RecurrentTD3
# with the CPU setting (`--conf-file cpu`, hyperparams/cpu/rtd3.yml) beside SB3 TD3 on the same env (Markovian) and on
# the full-state oracle, same budget, rl-zoo3's pybullet TD3 setting (hyperparams/baselines/td3.yml). 3 seeds, 300k env
# steps, 10 deterministic evaluation episodes every 10k steps. Too long for one sitting (on one core 2.3 h per rtd3
# cell, 1.7 h per td3 cell): it runs in parts, e.g.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/hopper_cpu.yml --out ../runs/hopper_cpu --only 'rtd3_*_s0'
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/hopper_cpu --spec benchmarks/learning/hopper_cpu.yml
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 10
conf_file: {rtd3: cpu, td3: hyperparams/baselines/td3.yml}
grids:
  - algos: [rtd3]
    envs: [HopperV-v0, HopperP-v0]
  - algos: [td3]
    envs: [HopperOracle-v0, HopperV-v0, HopperP-v0]
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  oracle:
    - HopperV-v0=HopperOracle-v0
    - HopperP-v0=HopperOracle-v0
