# Hopper-V design factors at the CPU setting's cost (issue: evidence on the paper's benchmarks): the CPU setting
# (`--conf-file cpu`: LSTM 64, MLP [64, 64], `oa`, 16 windows of 64 steps) reaches 0.16 of the oracle on HopperV-v0
# by 300k steps (hopper_cpu.yml, mean of 3 seeds), against the 0.3 asked. Each variant changes one factor the
# paper names and keeps the 1024 transitions per update, so a cell costs what a hopper_cpu.yml cell costs (about
# 2.3 h on one core):
#   oar    the previous reward joins the history inputs (the paper's oa -> oar ablation: x1.3 on Walker-P)
#   ctx16  context 16 with 64 windows (the paper's shorter-context ablation: 64 -> 5 gave x2.2 on Walker-V)
#   burnin64  R2D2's burn-in: each window's RNN first runs over up to 64 steps of its episode before the window,
#          with no loss on them (the windows and the losses unchanged); the CPU setting starts each window mid-episode
#          from a zero state, so its first steps cannot draw on the velocities' history that Hopper-V's positions must
#          be read from, while acting carries the state over the whole episode. The RNN runs over 128 steps per
#          window: an update takes 1.5-2x as long (docs/benchmarks.md, "Update speed"), about 5.5 h a cell beside
#          another training
#   gru    the paper's RNN, a GRU of 64 in place of the CPU setting's LSTM (its variant is td3-gru-64-oa); nn.GRU
#          updates 1.7x slower at 16 windows of 64 steps on one core (docs/benchmarks.md, "Update speed"): about
#          4 h a cell beside another training
# Same protocol as hopper_cpu.yml: 300k env steps, 10 deterministic episodes every 10k; the oracle and the
# Markovian TD3 are hopper_cpu.yml's; the results are in docs/benchmarks.md ("The Hopper-V variants").
# A first pass runs seed 0 of each variant:
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/hopper_v_variants.yml --out ../runs/hopper_v --only '*_s0'
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/hopper_v --spec benchmarks/learning/hopper_v_variants.yml
# (the report's rows '(hopper_cpu)' are hopper_cpu.yml's cells: the CPU setting, the Markovian TD3, the oracle).
algos: [rtd3]
envs: [HopperV-v0]
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 10
conf_file: {rtd3: cpu}
variants:
  oar: {params: {policy_kwargs.history_inputs: oar}}
  ctx16: {params: {context_length: 16, batch_size: 64}}
  burnin64: {params: {burn_in: 64}}
  gru: {params: {policy_kwargs.rnn_type: gru}}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  compare:
    - benchmarks/learning/results/hopper_cpu
  oracle:
    - HopperV-v0=HopperOracle-v0
