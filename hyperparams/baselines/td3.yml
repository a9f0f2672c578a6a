# SB3's TD3 (`--algo td3`) on this package's occlusion ids: the Markovian baseline (on -P/-V, which hide part of
# the state) and the oracle (on the Oracle ids, which observe all of it). rl-zoo3's td3.yml has no entry for
# these ids; each PyBullet entry here is rl-zoo3's own tuned PyBullet setting (rl-zoo3 2.9 hyperparams/td3.yml,
# `pybullet-defaults`, used for HopperBulletEnv-v0 and the other PyBullet locomotion envs), unchanged; the
# Pendulum entries at the end are the CPU-sized baseline of docs/benchmarks.md.
# Use: python -m rl_zoo3.train --algo td3 --env HopperOracle-v0 --conf-file hyperparams/baselines/td3.yml

pybullet: &pybullet
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 10000
  noise_type: normal
  noise_std: 0.1
  gradient_steps: 1
  train_freq: 1
  batch_size: 256
  learning_rate: !!float 7e-4
  policy_kwargs: "dict(net_arch=[400, 300])"

HopperOracle-v0: *pybullet
HopperP-v0: *pybullet
HopperV-v0: *pybullet
WalkerOracle-v0: *pybullet
WalkerP-v0: *pybullet
WalkerV-v0: *pybullet
CheetahOracle-v0: *pybullet
CheetahP-v0: *pybullet
CheetahV-v0: *pybullet
AntOracle-v0: *pybullet
AntP-v0: *pybullet
AntV-v0: *pybullet

# ---- Pendulum (sanity task sized for a CPU, horizon 200): not rl-zoo3's tuned Pendulum-v1 setting but the
# Markovian baseline and oracle of docs/benchmarks.md (benchmarks/learning/pendulum.yml): the sizes, gamma, learning
# rate and warm-up of the recurrent agents' entries (hyperparams/rtd3.yml), MLP [64, 64], batch 256, Gaussian
# noise 0.1, no policy delay; the budgets of the runs there (the oracle also at 30k, in the sweep file).
PendulumV-v0: &pendulum
  n_timesteps: 15000
  policy: MlpPolicy
  learning_rate: 0.0003
  gamma: 0.9
  batch_size: 256
  learning_starts: 1000
  policy_kwargs: "dict(net_arch=[64, 64])"
  policy_delay: 1
  noise_type: normal
  noise_std: 0.1
PendulumP-v0:
  <<: *pendulum
  n_timesteps: 10000
PendulumOracle-v0: *pendulum

# ---- meta-RL point robots (one episode = one task): the Markovian baseline on SemiCircle-v0 / Wind-v0 (position and
# done bit; the goal or the wind hidden) and the oracle on the Oracle ids (the task observed). rl-zoo3 has no setting
# for these envs: here the budget, training ratio, gamma, learning rate, warm-up and exploration noise are those of the
# recurrent CPU entries (hyperparams/cpu/rtd3.yml), SB3's TD3 default policy delay 2, MLP [256, 256] (the paper's
# heads for its "standard" POMDPs; its meta-RL heads are [128, 128, 128], the recurrent CPU entries' [64, 64]: the
# Markovian baseline is not short of capacity), batch 256 transitions.
SemiCircle-v0: &semicircle
  n_timesteps: 300000
  policy: MlpPolicy
  learning_rate: !!float 3e-4
  gamma: 0.9
  batch_size: 256
  buffer_size: 300000
  learning_starts: 12000
  train_freq: 3
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"
SemiCircleOracle-v0: *semicircle
Wind-v0: &wind
  <<: *semicircle
  learning_starts: 7500
  gradient_steps: 2
WindOracle-v0: *wind

# ---- Cheetah-Vel (meta-RL, one trial = one target speed, 2 x 200 steps): the Markovian baseline on CheetahVel-v0 (the
# target speed hidden, the done bit observed) and the oracle on CheetahVelOracle-v0 (the target speed observed).
# rl-zoo3 has no setting for it: as for the point robots, the budget, training ratio (0.2), gamma, learning rate,
# warm-up and exploration noise of the recurrent CPU entry (hyperparams/cpu/rtd3.yml), SB3's TD3 default policy
# delay 2, the paper's MLP for this task ([128, 128, 128]), batch 256 transitions.
CheetahVel-v0: &cheetah_vel
  n_timesteps: 300000
  policy: MlpPolicy
  learning_rate: !!float 3e-4
  gamma: 0.99
  batch_size: 256
  buffer_size: 300000
  learning_starts: 20000
  train_freq: 5
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[128, 128, 128])"
CheetahVelOracle-v0: *cheetah_vel
