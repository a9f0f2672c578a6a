# Hopper-P steadiness (issue: evidence on the paper's benchmarks): the CPU setting (`--conf-file cpu`: LSTM 64, MLP
# [64, 64], `oa`, 16 windows of 64 steps) reaches 0.67 of the oracle on HopperP-v0 by 300k steps (hopper_cpu.yml, mean
# of 3 seeds), against the 0.7 asked, and 0.65 on the full state on its first seed (hopper_oracle_rtd3.yml; its seeds 1
# and 2 later scored 1.00 and 1.05): it learns to hop at TD3's pace but falls back often, so the lever tried here
# is the setting's steadiness. Each variant keeps the 1024 transitions per update, so a cell but mlp256's costs what
# a hopper_cpu.yml cell costs (about 2.3 h on one core):
#   ctx16  context 16 with 64 windows: 4x as many independent starts per batch (TD3 samples 256 independent
#          transitions); Hopper-P needs little memory (the velocities are two positions apart)
#   normobs  rl-zoo3's observation normalisation (VecNormalize, running mean and std, rewards left as they are):
#            the CPU setting feeds the raw PyBullet observations, whose columns' std ranges from about 3e-4
#            (heading, roll) and 0.06 (height) to 0.26-0.46 (pitch, joints, foot contact) and 1.9 (the previous
#            reward) over the first 1500 steps of a run
#   gamma98  discount 0.98, rl-zoo3's TD3 value for the PyBullet envs (the oracle and the Markovian TD3 use it):
#            a shorter horizon gives the critic a smaller, less noisy target
#   mlp256  the paper's MLP heads, [256, 256], on the CPU setting's LSTM 64 and batch: the full-state check
#           (hopper_oracle_rtd3.yml) hops as high as TD3 but on its seed 0 falls back often, and its [64, 64] heads
#           are a sixth to a fifth of TD3's [400, 300] in width; 13 env steps/s in training, about 6.4 h a cell
#           beside another training
# Same protocol as hopper_cpu.yml: 300k env steps, 10 deterministic episodes every 10k; the oracle and the
# Markovian TD3 are hopper_cpu.yml's; the results are in docs/benchmarks.md ("The Hopper-P variants").
# A first pass runs seed 0:
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/hopper_p_variants.yml --out ../runs/hopper_p --only '*_s0'
#   python -m sb3_recurrent_offpolicy.sweep report ../runs/hopper_p --spec benchmarks/learning/hopper_p_variants.yml
algos: [rtd3]
envs: [HopperP-v0]
seeds: [0, 1, 2]
n_timesteps: 300000
eval_freq: 10000
eval_episodes: 10
conf_file: {rtd3: cpu}
variants:
  ctx16: {params: {context_length: 16, batch_size: 64}}
  normobs: {params: {normalize: {norm_obs: true, norm_reward: false}}}
  gamma98: {params: {gamma: 0.98}}
  mlp256: {params: {policy_kwargs.net_arch: [256, 256]}}
# what `sweep report OUT --spec` this file reads: the report's normalisation, targets and comparisons
report:
  compare:
    - benchmarks/learning/results/hopper_cpu
  oracle:
    - HopperP-v0=HopperOracle-v0
