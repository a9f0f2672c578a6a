# RecurrentTD3 (`--algo rtd3`) sized for a CPU: the setting selected with `--conf-file cpu`, e.g.
#   python -m rl_zoo3.train --algo rtd3 --env HopperV-v0 --conf-file cpu --num-threads 1 -P
# The default entries (hyperparams/rtd3.yml) carry the paper's sizes, days per run on a CPU (docs/benchmarks.md).
# Here the RNN (an LSTM of 64) and the MLPs ([64, 64]) shrink, an update reads at most 1024 transitions (16 windows
# of 64 steps) and TD3 delays its policy updates (every 2nd critic update, SB3's default; the paper has none), so
# that one core trains at 30-40 env steps/s on HopperV-v0 (3 at the paper's sizes); the budget is 300k env steps.
# The paper's context length, history inputs and step sizes stay; its GRU becomes an LSTM (faster here); the training
# ratio stays, except where the paper's budget is far beyond 300k steps (Cheetah-Vel).
# Status: the Hopper-V/-P runs are in docs/benchmarks.md ("Learning: the occlusion benchmark on a CPU"), the
# Semi-Circle and Wind runs in "Learning: the meta-RL point robots on a CPU", the Cheetah-Vel runs (CheetahVel-v0 and
# CheetahVelOracle-v0) in "Learning: Cheetah-Vel on a CPU", HopperOracle-v0 in the first, CheetahP-v0, CheetahV-v0,
# WalkerP-v0 and WalkerV-v0 (one seed so far: it does not learn to walk in 300k steps) in "Learning: Cheetah, Walker
# and Ant on a CPU"; the other entries (Ant, CheetahOracle-v0, WalkerOracle-v0, the point robots' Oracle ids) are
# UNVERIFIED here (the sweep of the locomotion ones: benchmarks/learning/locomotion_cpu.yml).
#
# Conventions as in hyperparams/rtd3.yml (rl-zoo3's): `policy_kwargs` is a Python expression, every other key
# that rl-zoo3 does not consume goes to RecurrentTD3(...); a training ratio r < 1 is train_freq 1/r, gradient_steps 1.

# ---- "standard" POMDPs, PyBullet locomotion: the paper's td3-gru-64-oa with an LSTM of 64 (nn.LSTM updates about
# 1.4x faster than nn.GRU on one core here, 1.7x at context 64: benchmarks/speed/update_speed.py), MLP [64, 64],
# 16 windows of 64 steps (1024 transitions per update, a quarter of the paper's 64 x 64), TD3's policy delay 2
# (1.2x more updates/s), ratio 1, 300k steps
HopperP-v0: &locomotion
  n_timesteps: 300000
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oa', rnn_hidden_size=64, net_arch=[64, 64])"
  context_length: 64
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 16
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  exploration_noise: 0.1
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_delay: 2
  normalize: false
  env_wrapper:
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oar
HopperV-v0: *locomotion
HopperOracle-v0: *locomotion
WalkerP-v0: *locomotion
WalkerV-v0: *locomotion
WalkerOracle-v0: *locomotion
AntP-v0: *locomotion
AntV-v0: *locomotion
AntOracle-v0: *locomotion
CheetahP-v0: *locomotion
CheetahV-v0: *locomotion
CheetahOracle-v0: *locomotion

# ---- meta-RL point robots (one episode = one task); the wrapper carries the done bit (oard) as in hyperparams/rtd3.yml
# Semi-Circle: td3-lstm-64-or, ratio 1/3, gamma 0.9; 16 windows of 64 steps
SemiCircle-v0: &semicircle
  <<: *locomotion
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='or', rnn_hidden_size=64, net_arch=[64, 64])"
  learning_starts: 12000
  gamma: 0.9
  train_freq: 3
  gradient_steps: 1
  env_wrapper: &wrap_oard
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oard
SemiCircleOracle-v0: *semicircle
# Wind: td3-lstm-64-oa, ratio 2/3, gamma 0.9
Wind-v0: &wind
  <<: *semicircle
  policy_kwargs: "dict(history_inputs='oa', rnn_hidden_size=64, net_arch=[64, 64])"
  learning_starts: 7500
  train_freq: 3
  gradient_steps: 2
WindOracle-v0: *wind
# Cheetah-Vel: td3-lstm-64-oar, MLP of three layers; the paper's ratio 0.02 over 5M steps is 100k updates, here
# ratio 0.2 over 300k steps is 60k
CheetahVel-v0: &cheetah_vel
  <<: *locomotion
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=64, net_arch=[64, 64, 64])"
  learning_starts: 20000
  train_freq: 5
  gradient_steps: 1
  env_wrapper: *wrap_oard
CheetahVelOracle-v0: *cheetah_vel
