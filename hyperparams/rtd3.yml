# RecurrentTD3 (`--algo rtd3`) for rl-zoo3: one entry per continuous-action env id of zoo_envs, and `default`.
# The CartPole ids have discrete actions: they are in rsacd.yml.
#
# Status of the entries
# - Verified by runs on this machine's CPU, as typed through rl-zoo3 (benchmarks/learning/results/pendulum/, docs/benchmarks.md):
#   PendulumV-v0 (30k steps): normalised score 0.93 +- 0.12 over 3 seeds (0.76, 1.03, 1.00; 0.90 against the
#   15k-step oracle); PendulumP-v0 shares the entry and was run with -n 10000 (3 seeds, see docs/benchmarks.md).
#   PendulumOracle-v0 shares it too, not run with it here.
# - Every other entry carries the paper's settings UNVERIFIED here (days of CPU per run): the paper's best
#   single variant for the benchmark (the paper's notation rl-encoder-context-inputs, Ni et al. ICML 2022), its env
#   step budget, and its training ratio of gradient steps to env steps (Ni et al. 2022, table of
#   hyperparameters; per-env values from the reference configs where the table gives one example):
#     standard POMDP -P/-V  td3-gru-64-oa     1.5M steps  ratio 1     batch 64  MLP [256, 256]
#     Semi-Circle           td3-lstm-64-or    1.5M        ratio 1/3   batch 32  MLP [128, 128]       gamma 0.9
#     Wind                  td3-lstm-64-oa    0.75M       ratio 2/3   batch 64  MLP [128, 128]       gamma 0.9
#     Cheetah-Vel           td3-lstm-64-oar   5M          ratio 0.02  batch 32  MLP [128, 128, 128]
#     Cheetah/Ant/Humanoid-Dir  (paper: SAC, see rsac.yml) here td3-gru-full-oard, same budgets 20M/30M/30M
#     Robust, Generalize    td3-lstm-64-o     3M          ratio 0.2   batch 64  MLP [256, 256]
#   Everywhere: RNN 128, embedders obs 32 / action 16 / reward 16, Adam lr 3e-4, gamma 0.99 unless said,
#   tau 0.005, buffer 1e6, TD3 noises 0.1 / 0.2 / clip 0.5, no policy delay, no gradient clipping, no
#   normalization; learning_starts = the reference's random warm-up episodes x horizon.
#   Oracle ids (full state observed) use the settings of their partially observable counterpart.
#
# Conventions (rl-zoo3's): `policy_kwargs` is a Python expression; every other key that rl-zoo3 does not
# consume goes to RecurrentTD3(...). A ratio r of gradient steps per env step is train_freq 1 /
# gradient_steps r (r >= 1) or train_freq 1/r / gradient_steps 1. `context_length: -1` = whole episode.
#
# env_wrapper: HistoryWrapper appends the previous reward ("r") and the done bit of multi-episode tasks
# ("d") to the observation, which the history inputs "or"/"oar"/"oard" read. Each entry's wrapper carries the
# LARGEST input set the paper used on that benchmark (oar: standard POMDP and generalization; oard:
# meta-RL; none needed for oa: robust RL), while the model reads the best variant's inputs: a model reads
# a subset of the columns its env carries, so `-optimize` can search every history input the wrapper provides.
#
# search_space (optional, read by the optuna sampler, never passed to the algorithm): narrows the tuned
# factors, e.g. `search_space: {context_length: [5, 64, -1], rnn_type: [gru]}`; see docs/tuning.md.

default: &default
  n_timesteps: !!float 1e6
  policy: MlpGruPolicy
  policy_kwargs: "dict(history_inputs='oa', rnn_hidden_size=128, net_arch=[256, 256])"
  context_length: 64
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 64
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  exploration_noise: 0.1
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  policy_delay: 1
  normalize: false

# ---- "standard" POMDPs, PyBullet locomotion: td3-gru-64-oa, 1.5M steps, ratio 1 (paper's table)
HopperP-v0: &pomdp_bullet
  <<: *default
  n_timesteps: !!float 1.5e6
  env_wrapper: &wrap_oar
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oar
HopperV-v0: *pomdp_bullet
HopperOracle-v0: *pomdp_bullet
WalkerP-v0: *pomdp_bullet
WalkerV-v0: *pomdp_bullet
WalkerOracle-v0: *pomdp_bullet
AntP-v0: *pomdp_bullet
AntV-v0: *pomdp_bullet
AntOracle-v0: *pomdp_bullet
CheetahP-v0: *pomdp_bullet
CheetahV-v0: *pomdp_bullet
CheetahOracle-v0: *pomdp_bullet

# ---- sanity task sized for a CPU: Pendulum (horizon 200). Run as typed:
#   python -m rl_zoo3.train --algo rtd3 --env PendulumV-v0 --num-threads 1   (30k steps, 30-35 min on one busy core)
# The reference code reached about -190 on Pendulum-V after about 30k steps (TD3-LSTM, context 64, batch 32).
PendulumV-v0: &pendulum
  <<: *default
  n_timesteps: 30000
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=64, net_arch=[64, 64])"
  context_length: 32
  learning_starts: 1000
  batch_size: 32
  gamma: 0.9
  env_wrapper: *wrap_oar
PendulumP-v0: *pendulum
PendulumOracle-v0: *pendulum

# ---- meta-RL (one episode = one task of k inner episodes); the wrapper carries the done bit (oard)
SemiCircle-v0: &semicircle
  <<: *default
  n_timesteps: !!float 1.5e6
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='or', rnn_hidden_size=128, net_arch=[128, 128])"
  learning_starts: 48000
  batch_size: 32
  gamma: 0.9
  train_freq: 3
  gradient_steps: 1
  env_wrapper: &wrap_oard
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oard
SemiCircleOracle-v0: *semicircle

Wind-v0: &wind
  <<: *default
  n_timesteps: !!float 7.5e5
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oa', rnn_hidden_size=128, net_arch=[128, 128])"
  learning_starts: 7500
  gamma: 0.9
  train_freq: 3
  gradient_steps: 2
  env_wrapper: *wrap_oard
WindOracle-v0: *wind

CheetahVel-v0: &cheetah_vel
  <<: *default
  n_timesteps: !!float 5e6
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=128, net_arch=[128, 128, 128])"
  learning_starts: 200000
  batch_size: 32
  train_freq: 50
  gradient_steps: 1
  env_wrapper: *wrap_oard
CheetahVelOracle-v0: *cheetah_vel

# the paper's best variant here is SAC (rsac.yml): these are its settings with TD3
CheetahDir-v0: &dir
  <<: *default
  n_timesteps: !!float 2e7
  policy: MlpGruPolicy
  policy_kwargs: "dict(history_inputs='oard', rnn_hidden_size=128, net_arch=[128, 128, 128])"
  context_length: -1
  learning_starts: 200000
  batch_size: 32
  train_freq: 50
  gradient_steps: 1
  env_wrapper: *wrap_oard
CheetahDirOracle-v0: *dir
AntDir-v0: &dir_30m
  <<: *dir
  n_timesteps: !!float 3e7
AntDirOracle-v0: *dir_30m
HumanoidDir-v0: &humanoid_dir
  <<: *dir_30m
  # larger embedders for the 349-dim observation, as the reference config
  policy_kwargs: "dict(history_inputs='oard', rnn_hidden_size=128, net_arch=[128, 128, 128], obs_embed_dim=128, action_embed_dim=32)"
HumanoidDirOracle-v0: *humanoid_dir

# ---- robust RL (density/friction resampled per episode): td3-lstm-64-o, 3M steps, ratio 0.2
HopperRobust-v0: &robust
  <<: *default
  n_timesteps: !!float 3e6
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='o', rnn_hidden_size=128, net_arch=[256, 256])"
  train_freq: 5
  gradient_steps: 1
HopperRobustOracle-v0: *robust
WalkerRobust-v0: *robust
WalkerRobustOracle-v0: *robust
CheetahRobust-v0: *robust
CheetahRobustOracle-v0: *robust

# ---- generalization (SunBlaze D/R/E ranges): td3-lstm-64-o, 3M steps, ratio 0.2; the wrapper carries r (oar)
HopperGeneralizeD-v0: &generalize
  <<: *robust
  env_wrapper: *wrap_oar
HopperGeneralizeDOracle-v0: *generalize
HopperGeneralizeR-v0: *generalize
HopperGeneralizeROracle-v0: *generalize
HopperGeneralizeE-v0: *generalize
HopperGeneralizeEOracle-v0: *generalize
CheetahGeneralizeD-v0: *generalize
CheetahGeneralizeDOracle-v0: *generalize
CheetahGeneralizeR-v0: *generalize
CheetahGeneralizeROracle-v0: *generalize
CheetahGeneralizeE-v0: *generalize
CheetahGeneralizeEOracle-v0: *generalize

# rl-zoo3's own POMDP ids (rl-zoo3's MaskVelocityWrapper zeroes the velocities), the head-to-head with sb3-contrib's
# RecurrentPPO (`--algo ppo_lstm`). Each budget is a quarter of ppo_lstm's. UNVERIFIED here but for what
# docs/benchmarks.md reports (RecurrentSAC is this package's measured agent on PendulumNoVel-v1, see rsac.yml;
# MountainCarContinuousNoVel-v0, 3 seeds: reaches ppo_lstm's final return, 93.2, at 40k-50k env steps, final
# 77.5 +- 20.7 over 60k-75k, where one evaluation collapsed on each of two seeds; at ppo_lstm's 300k, seed 0: 94.0).
PendulumNoVel-v1:
  <<: *pendulum
  n_timesteps: 25000
MountainCarContinuousNoVel-v0: &novel_cpu
  <<: *default
  n_timesteps: 75000
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=64, net_arch=[64, 64])"
  context_length: 32
  learning_starts: 10000
  batch_size: 32
  # the sparse goal needs persistent exploration: rl-zoo3's TD3 entry for MountainCarContinuous-v0 uses OU noise 0.5
  noise_type: ornstein-uhlenbeck
  noise_std: 0.5
  env_wrapper: *wrap_oar
LunarLanderContinuousNoVel-v3:
  <<: *novel_cpu
  n_timesteps: !!float 1.25e6
  noise_type: normal
  noise_std: 0.1
