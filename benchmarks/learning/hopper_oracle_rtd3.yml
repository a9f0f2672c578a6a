# Is the CPU setting's shortfall on Hopper-V a matter of memory or of the setting itself? (issue: evidence on the
# paper's benchmarks). RecurrentTD3 with the CPU setting (`--conf-file cpu`: LSTM 64, MLP [64, 64], `oa`, 16 windows
# of 64 steps) on HopperOracle-v0, the full state, where no memory is needed: if it learns what SB3's TD3 learns there
# (2112.3 over 3 seeds at 300k, hopper_cpu.yml), the setting can walk the hopper and what Hopper-V lacks is the use
# of the history; if it does not, the setting (its size, step sizes, batch) is the first thing to change.
# Same protocol as hopper_cpu.yml: 300k env steps, 10 deterministic episodes every 10k steps, about 2.3 h per cell on
# one core:
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/hopper_oracle_rtd3.yml --out ../runs/hopper_oracle_rtd3 --only '*_s0'
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/hopper_oracle_rtd3 --spec benchmarks/learning/hopper_oracle_rtd3.yml
algos: [rtd3]
envs: [HopperOracle-v0]
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 10
conf_file: {rtd3: cpu}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  compare:
    - benchmarks/learning/results/hopper_cpu
  oracle:
    - HopperOracle-v0=HopperOracle-v0:td3 (hopper_cpu)
