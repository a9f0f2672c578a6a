# SB3's SAC (`--algo sac`) on this package's Pendulum occlusion ids: the Markovian baseline (on -P/-V, which hide
# part of the state) and the oracle (on PendulumOracle-v0, which observes all of it) of docs/benchmarks.md
# (benchmarks/learning/pendulum.yml). rl-zoo3's sac.yml has no entry for these ids. Not rl-zoo3's tuned Pendulum-v1
# setting: the sizes, gamma, learning rate and warm-up of the recurrent agents' entries (hyperparams/rsac.yml),
# MLP [64, 64], batch 256, SB3's SAC defaults otherwise (entropy coefficient learned); the budgets of the runs
# there (the oracle also at 20k, in the sweep file).
# Use: python -m rl_zoo3.train --algo sac --env PendulumOracle-v0 --conf-file hyperparams/baselines/sac.yml

PendulumV-v0: &pendulum
  n_timesteps: 15000
  policy: MlpPolicy
  learning_rate: 0.0003
  gamma: 0.9
  batch_size: 256
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[64, 64])"
PendulumP-v0:
  <<: *pendulum
  n_timesteps: 10000
PendulumOracle-v0: *pendulum
