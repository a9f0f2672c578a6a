# The head-to-head with sb3-contrib's RecurrentPPO on rl-zoo3's own POMDP ids (velocities masked), each agent with
# its own rl-zoo3 entry as typed (`python -m rl_zoo3.train --algo ALGO --env ENV`): ppo_lstm at its budget
# (Pendulum and CartPole 100k env steps, MountainCarContinuous 300k, MountainCar 1M), ours at a quarter of it (25k,
# 75k, 250k). 3 seeds, 10 deterministic evaluation episodes every 2500 env steps (every 5000 on MountainCarContinuous,
# whose episodes run to 999 steps: at 2500, evaluating would step more than ppo_lstm trains; every 10k on MountainCar).
# The `_100k` and `_300k` cells run our entries at ppo_lstm's budget instead (the issue's second column).
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/novel.yml --out ../runs/novel
seeds: [0, 1, 2]
eval_freq: 2500
eval_episodes: 10
grids:
  - {algos: [ppo_lstm], envs: [PendulumNoVel-v1, CartPoleNoVel-v1]}
  - {algos: [rsac], envs: [PendulumNoVel-v1]}
  - {algos: [rsacd], envs: [CartPoleNoVel-v1]}
  # the CartPoleNoVel entry's gamma is 0.98; the CartPole-V entry's 0.9, which suits 200 steps, scored lower over 500
  - {algos: [rsacd], envs: [CartPoleNoVel-v1], variants: {gamma0.9: {params: {gamma: 0.9}}}}
  # RecurrentTD3: its entry explores with OU noise 0.5 (rl-zoo3's TD3 setting for MountainCarContinuous-v0)
  - {algos: [ppo_lstm, rtd3], envs: [MountainCarContinuousNoVel-v0], eval_freq: 5000}
  # MountainCarNoVel-v0 (discrete, 200-step episodes): ppo_lstm's budget is 1M, ours 250k; 10 episodes every 10k
  - {algos: [ppo_lstm, rsacd], envs: [MountainCarNoVel-v0], eval_freq: 10000}
  # LunarLander (the `[box2d]` extra), 1000-step episodes: ppo_lstm's budget is 5M, ours 1.25M; 10 episodes every 50k.
  # rl-zoo3 tunes ppo_lstm here only under the v2 ids gymnasium 1.x no longer has: hyperparams/baselines/ppo_lstm.yml
  # carries those entries, unchanged, for the v3 ids
  - {algos: [ppo_lstm, rsac], envs: [LunarLanderContinuousNoVel-v3], eval_freq: 50000, conf_file: &lunar_conf {ppo_lstm: hyperparams/baselines/ppo_lstm.yml}}
  - {algos: [ppo_lstm, rsacd], envs: [LunarLanderNoVel-v3], eval_freq: 50000, conf_file: *lunar_conf}
  # ours at RecurrentPPO's budget
  - {algos: [rsac], envs: [PendulumNoVel-v1], variants: {100k: {n_timesteps: 100000}}}
  - {algos: [rsacd], envs: [CartPoleNoVel-v1], variants: {100k: {n_timesteps: 100000}}}
  - {algos: [rtd3], envs: [MountainCarContinuousNoVel-v0], eval_freq: 5000, variants: {300k: {n_timesteps: 300000}}}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  target:
    - PendulumNoVel-v1=-281.1
    - CartPoleNoVel-v1=440.9
    - MountainCarContinuousNoVel-v0=93.2
    - MountainCarNoVel-v0=-200
    - LunarLanderNoVel-v3=204.4
    - LunarLanderContinuousNoVel-v3=177.0
