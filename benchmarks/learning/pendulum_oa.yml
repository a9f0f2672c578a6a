# The history-input ablation on PendulumV-v0 (docs/benchmarks.md; results: benchmarks/learning/results/pendulum_oa/):
# RecurrentTD3 and RecurrentSAC with history oa (observation and previous action, no previous reward) and
# context 32, the Pendulum entries' sizes otherwise, 20k env steps, one seed each; 5 deterministic evaluation
# episodes every 2000 env steps. The settings spelled out are the keyword arguments of the (deleted)
# benchmarks/learning.py, which ran it.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/pendulum_oa.yml --out OUT
#   python -m sb3_recurrent_offpolicy.sweep report OUT --spec benchmarks/learning/pendulum_oa.yml
algos: [rtd3, rsac]
envs: [PendulumV-v0]
seeds: [0]
eval_freq: 2000
eval_episodes: 5
variants:
  oa:
    n_timesteps: 20000
    params:
      policy: MlpLstmPolicy
      learning_rate: 0.0003
      gamma: 0.9
      batch_size: 32
      context_length: 32
      learning_starts: 1000
      policy_kwargs: {rnn_hidden_size: 64, net_arch: [64, 64], history_inputs: oa}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  compare:
    - benchmarks/learning/results/pendulum
  oracle:
    - PendulumV-v0=PendulumOracle-v0
  random_episodes: 20
