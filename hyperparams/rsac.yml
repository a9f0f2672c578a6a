# RecurrentSAC (`--algo rsac`) for rl-zoo3: one entry per continuous-action env id of zoo_envs, and `default`.
# The CartPole ids have discrete actions: they are in rsacd.yml.
#
# Status of the entries
# - Verified by runs on this machine's CPU (docs/benchmarks.md): PendulumV-v0 as typed through rl-zoo3
#   (python -m rl_zoo3.train --algo rsac --env PendulumV-v0 -n 20000, = this entry's budget; benchmarks/learning/results/pendulum/):
#   see docs/benchmarks.md for the 3 seeds; the same settings at 15k steps (its rsac_15k cells) gave
#   0.88 +- 0.11. PendulumP-v0 shares the entry and was run with -n 10000 (3 seeds). PendulumOracle-v0 shares it
#   too, not run with it here.
# - Every other entry carries the paper's settings UNVERIFIED here (days of CPU per run). The paper's best
#   single variant is SAC only on the Dir meta-RL tasks (sac-gru-full-oard: Cheetah-Dir 20M, Ant-Dir and
#   Humanoid-Dir 30M steps, ratio 0.02, batch 32, MLP [128, 128, 128]); elsewhere these entries are that
#   benchmark's best TD3 variant with SAC in place of TD3 (same inputs, context, budget, ratio; see
#   rtd3.yml for the table). SAC: entropy coefficient learned from 1 (log alpha 0), target entropy -dim(A).
#   Everywhere: RNN 128, embedders 32/16/16, Adam lr 3e-4, gamma 0.99 unless said, tau 0.005, buffer 1e6,
#   no gradient clipping, no normalization. Oracle ids use the settings of their counterpart.
#
# Conventions, env_wrapper and search_space: as in rtd3.yml.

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
  ent_coef: auto
  target_entropy: auto
  target_update_interval: 1
  normalize: false

# ---- "standard" POMDPs, PyBullet locomotion: sac-gru-64-oa (the paper's best is td3-gru-64-oa), 1.5M steps, ratio 1 (paper's table)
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
#   python -m rl_zoo3.train --algo rsac --env PendulumV-v0 --num-threads 1   (20k steps, 15-20 min on one core)
PendulumV-v0: &pendulum
  <<: *default
  n_timesteps: 20000
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=64, net_arch=[64, 64])"
  context_length: 16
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

# the paper's best variant here: sac-gru-full-oar(d) (the done bit read as an input), 20M/30M/30M steps, ratio 0.02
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

# ---- robust RL (density/friction resampled per episode): sac-lstm-64-o (the paper's best is td3-lstm-64-o), 3M steps, ratio 0.2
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

# ---- generalization (SunBlaze D/R/E ranges): sac-lstm-64-o (the paper's best is td3-lstm-64-o), 3M steps, ratio 0.2; the wrapper carries r (oar)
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
# RecurrentPPO (`--algo ppo_lstm`, whose rl-zoo3 entries cover these ids). Each budget is a quarter of ppo_lstm's.
# PendulumNoVel-v1 keeps cos and sin of the angle, as PendulumP-v0 does: the PendulumV/P entry, 25k steps.
# Verified by runs (benchmarks/learning/novel.yml, docs/benchmarks.md): PendulumNoVel-v1, -197.0 +- 7.3 over 20k-25k on
# 3 seeds against RecurrentPPO's -281.1 +- 38.5 over 80k-100k. LunarLanderContinuousNoVel-v3, 3 seeds:
# 137.4, -20.8 and -60.5 over 1M-1.25M (18.7 +- 85.5; seeds 1 and 2 peaked at 185 and 110), 1.8 h, 2.7 h and 1.3 h,
# below RecurrentPPO's 177.0 +- 33.1 over 3 seeds at its 5M budget (187.6, 211.2, 132.2 over 4M-5M; seeds 0 and 1
# at -103 and -133 at 1.25M). The others UNVERIFIED.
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
  env_wrapper: *wrap_oar
# LunarLander (1000-step episodes): one update every 10 env steps, so that 1.25M env steps take about 2 h on one core
# (at one update per env step about 12 h: 28 env steps/s, docs/benchmarks.md).
LunarLanderContinuousNoVel-v3:
  <<: *novel_cpu
  n_timesteps: !!float 1.25e6
  train_freq: 10
