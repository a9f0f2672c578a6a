# SB3's DQN (`--algo dqn`) on this package's discrete-action ids: the Markovian baseline of docs/benchmarks.md
# (benchmarks/learning/discrete.yml). rl-zoo3's dqn.yml has no entry for these ids.
# Use: python -m rl_zoo3.train --algo dqn --env CartPoleV-v0 --conf-file hyperparams/baselines/dqn.yml

# ---- CartPole (horizon 200): rl-zoo3's own tuned CartPole-v1 setting (rl-zoo3 2.9 hyperparams/dqn.yml), unchanged
# but for the budget, 20k env steps (the runs there)
CartPoleV-v0: &cartpole
  n_timesteps: 20000
  policy: MlpPolicy
  learning_rate: 0.0023
  batch_size: 64
  buffer_size: 100000
  learning_starts: 1000
  gamma: 0.99
  target_update_interval: 10
  train_freq: 256
  gradient_steps: 128
  exploration_fraction: 0.16
  exploration_final_eps: 0.04
  policy_kwargs: "dict(net_arch=[256, 256])"
CartPoleP-v0: *cartpole
CartPoleOracle-v0: *cartpole

# ---- temporal credit assignment (pixel observations), the short versions run there: the current frame only,
# flattened by MlpPolicy, MLP [64, 64], one update per env step like RecurrentSACD's CPU-fitted setting,
# target update every 1000 steps, exploration over the first 20 % of the budget
DelayedCatch-v0: &credit
  n_timesteps: 100000
  policy: MlpPolicy
  learning_rate: 0.0001
  gamma: 0.99
  batch_size: 32
  buffer_size: 100000
  learning_starts: 1000
  train_freq: 1
  target_update_interval: 1000
  exploration_fraction: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"
KeyToDoor-v0:
  <<: *credit
  n_timesteps: 20000
