# RecurrentSACD (SAC-Discrete, `--algo rsacd`) for rl-zoo3: the discrete-action env ids of zoo_envs, and `default`.
# rl-zoo3 lists `rsacd` only once sb3_recurrent_offpolicy.rsacd (class RecurrentSACD) exists.
#
# Status: CartPoleV-v0 verified by runs here, as typed through rl-zoo3 (benchmarks/learning/results/discrete/): solved (mean
# deterministic return 200, the horizon) from 4k env steps on (docs/benchmarks.md has every seed run).
# CartPoleP-v0 / CartPoleOracle-v0 share the entry, not run here. Everything else UNVERIFIED here;
# tests/test_zoo.py builds a model from every entry.
# - CartPole (sanity task, horizon 200), sized for a CPU: the reference code's CartPole-V run, sacd-lstm-oar
#   (action and reward embedders of 8), MLP [128, 128], batch 32, gamma 0.9, ratio 1, automatic temperature
#   with target entropy 0.7 log|A|, solved in about 10k steps; but context 32 instead of the whole episode
#   (whole 200-step episodes ran at 10 env steps/s or less on one core of the dev VM);
#   learning_starts = its 5 random warm-up episodes (at most 1000 steps).
#   Run as typed: python -m rl_zoo3.train --algo rsacd --env CartPoleV-v0
# - The temporal credit-assignment tasks carry the paper's settings (UNVERIFIED at full size here):
#   sacd-lstm-max-o (whole-episode context, observations only), CNN embedders (CnnLstmPolicy), RNN 128,
#   MLP [128, 128], batch 32, gamma 0.99, FIXED temperature 0.1, Delayed-Catch 2.5M / Key-to-Door 4M env steps
#   (the paper's result budgets), ratio 1/4 (5M env steps : 1.25M gradient steps in its table).
#   What was measured here is the CPU-sized variant of benchmarks/learning/discrete.yml (MlpLstmPolicy, RNN 64,
#   MLP [64, 64], learning rate 1e-3, on the short versions): Key-to-Door with distractor_steps=10 solved at
#   ratio 1; Delayed-Catch with runs=5 at this file's ratio 1/4 (temperature 0.03, tau 0.01) solved: 5.00 +- 0.00
#   of 5 on 3 seeds over 160k-200k env steps (3.89 +- 0.93 at 100k). docs/benchmarks.md has the commands and curves.
# Oracle ids use the settings of their counterpart. Conventions, env_wrapper and search_space: as in rtd3.yml.

default: &default
  n_timesteps: !!float 1e6
  policy: MlpLstmPolicy
  policy_kwargs: "dict(history_inputs='o', rnn_hidden_size=128, net_arch=[128, 128])"
  context_length: -1
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 32
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  normalize: false

CartPoleV-v0: &cartpole
  <<: *default
  n_timesteps: 10000
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=128, net_arch=[128, 128], action_embed_dim=8, reward_embed_dim=8)"
  context_length: 32
  learning_starts: 1000
  gamma: 0.9
  target_entropy_ratio: 0.7
  env_wrapper:
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oar
CartPoleP-v0: *cartpole
CartPoleOracle-v0: *cartpole

# ---- temporal credit assignment (pixel observations): sacd-lstm-max-o, fixed temperature 0.1, ratio 1/4
DelayedCatch-v0: &credit
  <<: *default
  n_timesteps: !!float 2.5e6
  policy: CnnLstmPolicy
  policy_kwargs: "dict(history_inputs='o', rnn_hidden_size=128, net_arch=[128, 128])"
  context_length: -1
  batch_size: 32
  gamma: 0.99
  ent_coef: 0.1
  train_freq: 4
  gradient_steps: 1
KeyToDoor-v0:
  <<: *credit
  n_timesteps: !!float 4e6

# rl-zoo3's own POMDP ids (rl-zoo3's MaskVelocityWrapper zeroes the velocities), the head-to-head with sb3-contrib's
# RecurrentPPO (`--algo ppo_lstm`). Each budget is a quarter of ppo_lstm's.
# CartPoleNoVel-v1 (positions only, horizon 500): the CartPole-V/P entry, 25k steps, gamma 0.98 (0.9 suits CartPole-V's
# 200 steps; over 500 steps it scored 290.9 +- 89.9 against 413.7 +- 61.4 with 0.98, 3 seeds each: the cells
# rsacd_gamma0.9 and rsacd of benchmarks/learning/novel.yml; RecurrentPPO 440.9 +- 83.5 at 100k; docs/benchmarks.md).
# At RecurrentPPO's 100k (cell rsacd_CartPoleNoVel-v1_100k, 3 seeds): final 498.7 +- 1.7, first past 440.9 at
# 15k, 17.5k and 27.5k; over 20k-25k those runs score 234.3, 500.0 and 237.0 (docs/benchmarks.md).
# MountainCarNoVel-v0, run on seeds 0, 1 and 2 (250k steps): none reaches the flag (-200 at every evaluation and in
# every training episode), nor does RecurrentPPO on 3 seeds at 1M (neither has an exploration bonus).
# LunarLanderNoVel-v3 with this file's default target entropy (0.98 log|A| = 1.36 nats of 1.39): one seed stopped at
# 450k, not learning (-1340 at 450k; docs/benchmarks.md). The policy held its entropy at the target, as near uniform
# as that demands, while the temperature ran away (2.8 at 50k, 21.6 at 200k, 121 at 450k; Q values 44 -> 4470): the
# entropy bonus drowned the rewards. The entry targets 0.7 log|A| instead, as CartPole's does: seeds 0, 1 and 2 learn
# (41.3, 60.2 and 142.7 over 1M-1.25M, 81.4 +- 44.0; best 126, 197 and 199; temperature 0.45, 0.41 and 0.39 at the
# end), far from 200 (solved) and from RecurrentPPO's 204.4 +- 31.5 at 5M (3 seeds).
CartPoleNoVel-v1:
  <<: *cartpole
  n_timesteps: 25000
  gamma: 0.98
MountainCarNoVel-v0: &novel_cpu
  <<: *default
  n_timesteps: 250000
  policy_kwargs: "dict(history_inputs='oar', rnn_hidden_size=64, net_arch=[64, 64])"
  context_length: 32
  learning_starts: 10000
  env_wrapper:
    - sb3_recurrent_offpolicy.common.history.HistoryWrapper:
        history_inputs: oar
# LunarLander (1000-step episodes): one update every 10 env steps, so that 1.25M env steps take about 2 h on one core
# (at one update per env step about 12 h: 30 env steps/s, docs/benchmarks.md).
LunarLanderNoVel-v3:
  <<: *novel_cpu
  n_timesteps: !!float 1.25e6
  train_freq: 10
  target_entropy_ratio: 0.7
