# Pendulum with occluded observations (docs/benchmarks.md; results: benchmarks/learning/results/pendulum/):
# RecurrentTD3 and RecurrentSAC on PendulumV-v0 and PendulumP-v0 with their entries in hyperparams/rtd3.yml and
# rsac.yml as typed, SB3's Markovian TD3 and SAC on the same ids, and the same on the full-state PendulumOracle-v0,
# the oracle of the normalised score (hyperparams/baselines/{td3,sac}.yml); 3 seeds, 5 deterministic evaluation
# episodes every 2000 env steps.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/pendulum.yml --out OUT
#   python -m sb3_recurrent_offpolicy.sweep report OUT --spec benchmarks/learning/pendulum.yml
#       PendulumP-v0=PendulumOracle-v0 PendulumOracle-v0=PendulumOracle-v0
seeds: [0, 1, 2]
eval_freq: 2000
eval_episodes: 5
conf_file: {td3: hyperparams/baselines/td3.yml, sac: hyperparams/baselines/sac.yml}
grids:
  # the recurrent agents, each entry as typed (PendulumP-v0: 10k env steps, not the entry's budget)
  - {algos: [rtd3], envs: [PendulumV-v0], n_timesteps: 30000}
  - {algos: [rsac], envs: [PendulumV-v0], n_timesteps: 20000}
  - {algos: [rtd3, rsac], envs: [PendulumP-v0], n_timesteps: 10000}
  # RecurrentSAC for 15k env steps; the settings spelled out are the entry's (this run came from the deleted
  # benchmarks/learning.py, whose keyword arguments they are)
  - algos: [rsac]
    envs: [PendulumV-v0]
    variants:
      15k:
        n_timesteps: 15000
        params:
          policy: MlpLstmPolicy
          learning_rate: 0.0003
          gamma: 0.9
          batch_size: 32
          context_length: 16
          learning_starts: 1000
          policy_kwargs: {rnn_hidden_size: 64, net_arch: [64, 64], history_inputs: oar}
  # SB3's TD3 and SAC: Markovian on -V and -P, the oracle on PendulumOracle-v0
  - {algos: [td3, sac], envs: [PendulumV-v0, PendulumOracle-v0], n_timesteps: 15000}
  - {algos: [td3, sac], envs: [PendulumP-v0], n_timesteps: 10000}
  # the oracles at the recurrent agents' budgets
  - {algos: [td3], envs: [PendulumOracle-v0], variants: {30k: {n_timesteps: 30000}}}
  - {algos: [sac], envs: [PendulumOracle-v0], variants: {20k: {n_timesteps: 20000}}}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  oracle:
    - PendulumV-v0=PendulumOracle-v0
    - PendulumP-v0=PendulumOracle-v0
    - PendulumOracle-v0=PendulumOracle-v0
  random_episodes: 20
