# The first Delayed-Catch pilots (docs/benchmarks.md; results: benchmarks/learning/results/credit_ratio4/), one seed
# each: RecurrentSACD with the paper's learning rate 3e-4, tau 0.005 (the default) and ratio of one update per 4 env
# steps, temperature 0.1, CnnLstmPolicy, RNN 64 and MLP [64, 64], on 5 runs (20k env steps) and 1 run (10k), and SB3's
# DQN on 5 runs at the same ratio (hyperparams/baselines/dqn.yml with train_freq 4). The settings spelled out are the
# keyword arguments of the (deleted) benchmarks/learning.py, which ran them.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/credit_ratio4.yml --out OUT
#   python -m sb3_recurrent_offpolicy.sweep report OUT --spec benchmarks/learning/credit_ratio4.yml
seeds: [0]
conf_file: {dqn: hyperparams/baselines/dqn.yml}
grids:
  # 5 runs: 10 evaluation episodes every 2000 env steps
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 5}
    eval_freq: 2000
    eval_episodes: 10
    params: &credit
      policy: CnnLstmPolicy
      learning_rate: 0.0003
      gamma: 0.99
      batch_size: 32
      context_length: -1
      learning_starts: 1000
      ent_coef: 0.1
      train_freq: 4
      gradient_steps: 1
      policy_kwargs: {rnn_hidden_size: 64, net_arch: [64, 64], history_inputs: o}
    variants: {runs5: {n_timesteps: 20000}}
  - algos: [dqn]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 5}
    eval_freq: 2000
    eval_episodes: 10
    params: {train_freq: 4}
    variants: {runs5: {n_timesteps: 20000}}
  # 1 run (7-step episodes): 20 evaluation episodes every 1000 env steps
  - algos: [rsacd]
    envs: [DelayedCatch-v0]
    env_kwargs: {runs: 1}
    eval_freq: 1000
    eval_episodes: 20
    params: *credit
    variants: {runs1: {n_timesteps: 10000}}
