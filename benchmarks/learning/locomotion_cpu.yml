# The rest of the occlusion benchmark on a CPU (issue: evidence on the paper's benchmarks): Cheetah, Walker and Ant,
# -V and -P, with hopper_cpu.yml's three agents and protocol: RecurrentTD3 with the CPU setting (`--conf-file cpu`,
# hyperparams/cpu/rtd3.yml) beside SB3 TD3 on the same env (Markovian) and on the full-state oracle, rl-zoo3's pybullet
# TD3 setting (hyperparams/baselines/td3.yml). 3 seeds, 300k env steps, 10 deterministic evaluation episodes every 10k
# steps. 45 cells, each mostly updates (93 % of a HopperV-v0 training's time: docs/benchmarks.md, "Where a training's
# time goes"); it runs in parts, one robot and seed at a time, Cheetah first (the paper's Cheetah-P is its strongest
# -P result, over 80 % of the oracle), e.g.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/locomotion_cpu.yml --out ../runs/cheetah --only 'rtd3_Cheetah*_s0'
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/cheetah --spec benchmarks/learning/locomotion_cpu.yml
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 10
conf_file: {rtd3: cpu, td3: hyperparams/baselines/td3.yml}
grids:
  - algos: [rtd3]
    envs: [CheetahV-v0, CheetahP-v0, WalkerV-v0, WalkerP-v0, AntV-v0, AntP-v0]
  - algos: [td3]
    envs: [CheetahOracle-v0, CheetahV-v0, CheetahP-v0, WalkerOracle-v0, WalkerV-v0, WalkerP-v0, AntOracle-v0, AntV-v0,
           AntP-v0]
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  oracle:
    - CheetahV-v0=CheetahOracle-v0
    - CheetahP-v0=CheetahOracle-v0
    - WalkerV-v0=WalkerOracle-v0
    - WalkerP-v0=WalkerOracle-v0
    - AntV-v0=AntOracle-v0
    - AntP-v0=AntOracle-v0
