# SAC-Discrete on CartPole-V and the short credit-assignment tasks (docs/benchmarks.md; results:
# benchmarks/learning/results/discrete/): RecurrentSACD against SB3's Markovian DQN (hyperparams/baselines/dqn.yml).
# On CartPoleV-v0 RecurrentSACD is its hyperparams/rsacd.yml entry as typed; on Key-to-Door and Delayed-Catch it is
# the CPU-fitted setting below (`credit`), which lives in no YAML entry: the paper's sacd-lstm-max-o (whole-episode
# windows, history o, fixed temperature, gamma 0.99, batch 32) with RNN 64 and MLP [64, 64], the frame flattened
# (MlpLstmPolicy), learning rate 1e-3 and tau 0.05 for a budget of 10^4-10^5 env steps.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/discrete.yml --out OUT
#   python -m sb3_recurrent_offpolicy.sweep report OUT --spec benchmarks/learning/discrete.yml
seeds: [0, 1, 2]
eval_freq: 2000
eval_episodes: 20
conf_file: {dqn: hyperparams/baselines/dqn.yml}
grids:
  # CartPole-V, 5 evaluation episodes every 2000 env steps
  - {algos: [rsacd], envs: [CartPoleV-v0], n_timesteps: 10000, eval_episodes: 5}
  - {algos: [dqn], envs: [CartPoleV-v0], n_timesteps: 20000, eval_episodes: 5}
  # Key-to-Door with a 10-step distractor phase (15 + 10 + 10 steps), one update per env step
  - algos: [rsacd]
    envs: [KeyToDoor-v0]
    env_kwargs: {distractor_steps: 10}
    params: &credit
      policy: MlpLstmPolicy
      learning_rate: 0.001
      gamma: 0.99
      batch_size: 32
      context_length: -1
      learning_starts: 1000
      ent_coef: 0.1
      tau: 0.05
      train_freq: 1
      gradient_steps: 1
      policy_kwargs: {rnn_hidden_size: 64, net_arch: [64, 64], history_inputs: o}
    variants: {short: {n_timesteps: 20000}}
  - {algos: [dqn], envs: [KeyToDoor-v0], env_kwargs: {distractor_steps: 10}, variants: {short: {n_timesteps: 20000}}}
  # Delayed-Catch with 5 runs: temperature 0.03, tau 0.01, the paper's ratio of one update per 4 env steps;
  # 20 evaluation episodes every 4000 env steps
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 5}
    eval_freq: 4000
    params: {<<: *credit, ent_coef: 0.03, tau: 0.01, train_freq: 4}
    variants: {runs5: {n_timesteps: 100000}, runs5-200k: {n_timesteps: 200000}}
  - algos: [dqn]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 5}
    eval_freq: 4000
    variants: {runs5: {n_timesteps: 100000}, runs5-200k: {n_timesteps: 200000}}
  - algos: [dqn]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 5}
    eval_freq: 3000
    variants: {runs5-60k: {n_timesteps: 60000}}
  # the earlier Delayed-Catch-5 setting, one update per env step (seed 0 for 60k env steps, seeds 1 and 2 for 30k),
  # and the same with the multi-step critic target td_lambda 0.95 (seeds 0 and 1); evaluations every 3000 env steps
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    seeds: [0]
    env_kwargs: {runs: 5}
    eval_freq: 3000
    params: &ratio1 {<<: *credit, ent_coef: 0.03, tau: 0.01}
    variants: {runs5-ratio1: {n_timesteps: 60000}}
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    seeds: [1, 2]
    env_kwargs: {runs: 5}
    eval_freq: 3000
    params: *ratio1
    variants: {runs5-ratio1: {n_timesteps: 30000}}
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    seeds: [0, 1]
    env_kwargs: {runs: 5}
    eval_freq: 3000
    params: {<<: *ratio1, td_lambda: 0.95}
    variants: {runs5-ratio1-lambda: {n_timesteps: 30000}}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  target:
    - CartPoleV-v0=200
    - DelayedCatch-v0=4.5
