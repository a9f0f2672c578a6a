# The head-to-head with sb3-contrib's RecurrentPPO on rl-zoo3's own POMDP ids (velocities masked), each agent with
# its own rl-zoo3 entry as typed (`python -m rl_zoo3.train --algo ALGO --env ENV`): ppo_lstm at its budget
# (100k env steps), ours at a quarter of it (25k). 3 seeds, 10 deterministic evaluation episodes every 2500 env steps.
#   python -m sb3_recurrent_offpolicy.sweep run --spec benchmarks/learning/novel.yml --out ../runs/novel
seeds: [0, 1, 2]
eval_freq: 2500
eval_episodes: 10
grids:
  - {algos: [ppo_lstm], envs: [PendulumNoVel-v1, CartPoleNoVel-v1]}
  - {algos: [rsac], envs: [PendulumNoVel-v1]}
  - {algos: [rsacd], envs: [CartPoleNoVel-v1]}
  # the CartPoleNoVel entry's gamma is 0.98; the CartPole-V entry's 0.9, which suits 200 steps, scored lower over 500
  - {algos: [rsacd], envs: [CartPoleNoVel-v1], variants: {gamma0.9: {params: {gamma: 0.9}}}}
