# The first RecurrentTD3 setting on PendulumV-v0 (docs/benchmarks.md; results:
# benchmarks/learning/results/pendulum_rtd3_ctx16/): hyperparams/rtd3.yml's Pendulum entry but with context 16
# (the entry: 32) and 15k env steps (the entry: 30k), superseded by the entry; 3 seeds, 5 deterministic evaluation
# episodes every 2000 env steps. The settings spelled out are the keyword arguments of the (deleted)
# benchmarks/learning.py, which ran it.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/pendulum_rtd3_ctx16.yml --out OUT
#   python -m sb3_recurrent_offpolicy.sweep report OUT --spec benchmarks/learning/pendulum_rtd3_ctx16.yml
algos: [rtd3]
envs: [PendulumV-v0]
seeds: [0, 1, 2]
eval_freq: 2000
eval_episodes: 5
variants:
  ctx16:
    n_timesteps: 15000
    params:
      policy: MlpLstmPolicy
      learning_rate: 0.0003
      gamma: 0.9
      batch_size: 32
      context_length: 16
      learning_starts: 1000
      policy_kwargs: {rnn_hidden_size: 64, net_arch: [64, 64], history_inputs: oar}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  compare:
    - benchmarks/learning/results/pendulum
  oracle:
    - PendulumV-v0=PendulumOracle-v0
  random_episodes: 20
