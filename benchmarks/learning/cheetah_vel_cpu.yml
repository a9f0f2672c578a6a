# Cheetah-Vel (meta-RL: HalfCheetah with a hidden target speed, one task per trial of 2 x 200 steps) on a CPU (issue:
# evidence on the paper's benchmarks): RecurrentTD3 with the CPU setting (`--conf-file cpu`, hyperparams/cpu/rtd3.yml:
# `oar` plus the done bit, LSTM 64, MLP [64, 64, 64], 16 windows of 64 steps, training ratio 0.2) beside SB3 TD3 on the
# same env (Markovian: the target speed hidden) and on its oracle (the target speed observed), same budget and training
# ratio (hyperparams/baselines/td3.yml), and RecurrentTD3's own setting on the oracle (the same-setting oracle that
# the normalised scores are read against, docs/benchmarks.md). 3 seeds, 300k env steps (the paper: 5M). The paper's metric: the average
# return over the held-out tasks, so the evaluation env draws its tasks from the eval split (`split: eval`, 20 tasks)
# while training uses the 100 train tasks; 20 deterministic trials every 10k env steps.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/cheetah_vel_cpu.yml --out ../runs/cheetah_vel
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/cheetah_vel --spec benchmarks/learning/cheetah_vel_cpu.yml
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 20
eval_env_kwargs: {split: eval}
conf_file: {rtd3: cpu, td3: hyperparams/baselines/td3.yml}
grids:
  - algos: [rtd3]
    envs: [CheetahVel-v0]
  # the same-setting oracle: RecurrentTD3's CPU setting with the target speed observed (does the TD3 oracle end below
  # RecurrentTD3 for want of RecurrentTD3's setting: 4 times the transitions per update?)
  - algos: [rtd3]
    envs: [CheetahVelOracle-v0]
  - algos: [td3]
    envs: [CheetahVelOracle-v0, CheetahVel-v0]
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  oracle:
    - CheetahVel-v0=CheetahVelOracle-v0
