# Pilots for a CPU-budget RecurrentTD3 setting on Hopper-V (issue: evidence on the paper's benchmarks), one seed
# each, beside SB3 TD3 on the same env (Markovian) and on the full-state oracle, through the sweep runner:
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/hopper_pilot.yml --out ../runs/hopper_pilot
# Every cell: 10 deterministic evaluation episodes every 10k env steps, warm-up of 10k random steps.
seeds: [0]
eval_freq: 10000
eval_episodes: 10
conf_file: {td3: hyperparams/baselines/td3.yml}
grids:
  # RecurrentTD3 at the CPU size (RNN 64, MLP [64, 64], 1024 transitions per update), history o + a
  - algos: [rtd3]
    envs: [HopperV-v0]
    n_timesteps: 300000
    params:
      learning_starts: 10000
      policy_kwargs.history_inputs: oa
      policy_kwargs.rnn_hidden_size: 64
      policy_kwargs.net_arch: [64, 64]
    variants:
      # rl-zoo3's tuned TD3 step sizes (lr 7e-4, gamma 0.98) on the LSTM, context 32, 32 windows
      cpu-zoo-lr: {params: {policy: MlpLstmPolicy, context_length: 32, batch_size: 32, learning_rate: 0.0007, gamma: 0.98}}
      # the paper's variant for -P/-V (GRU, context 64, lr 3e-4, gamma 0.99), 16 windows of 64 steps
      cpu-gru64: {params: {policy: MlpGruPolicy, context_length: 64, batch_size: 16}}
  - algos: [td3]
    envs: [HopperOracle-v0, HopperV-v0]
    n_timesteps: 150000
