# The meta-RL point robots on a CPU (issue: evidence on the paper's benchmarks): RecurrentTD3 with the CPU setting
# (`--conf-file cpu`, hyperparams/cpu/rtd3.yml: Semi-Circle `or`, Wind `oa`, LSTM 64, MLP [64, 64], 16 windows of 64
# steps) beside SB3 TD3 on the same env (Markovian: the task hidden) and on its oracle (the task observed), same
# budget and training ratio (hyperparams/baselines/td3.yml). 3 seeds, 300k env steps (the paper: 1.5M on Semi-Circle,
# 0.75M on Wind). The paper's metric: the average return over the held-out tasks, so the evaluation env draws its
# tasks from the eval split (`split: eval`) while training uses the train split; 20 deterministic episodes (tasks)
# every 5000 env steps.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/point_cpu.yml --out ../runs/point_cpu
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/point_cpu --spec benchmarks/learning/point_cpu.yml
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 5000
eval_episodes: 20
eval_env_kwargs: {split: eval}
conf_file: {rtd3: cpu, td3: hyperparams/baselines/td3.yml}
grids:
  - algos: [rtd3]
    envs: [SemiCircle-v0, Wind-v0]
  - algos: [td3]
    envs: [SemiCircleOracle-v0, SemiCircle-v0, WindOracle-v0, Wind-v0]
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  oracle:
    - SemiCircle-v0=SemiCircleOracle-v0
    - Wind-v0=WindOracle-v0
