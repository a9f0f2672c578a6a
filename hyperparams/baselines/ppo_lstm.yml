# sb3-contrib's RecurrentPPO (`--algo ppo_lstm`) on rl-zoo3's LunarLander NoVel ids as gymnasium 1.x registers them
# (v3). rl-zoo3 2.9's ppo_lstm.yml tunes these tasks only under their v2 ids, which gymnasium 1.x no longer has, so
# `--algo ppo_lstm --env LunarLanderNoVel-v3` would fall back to its untuned `default`; each entry here is rl-zoo3's
# v2 entry, unchanged. rl-zoo3's other NoVel entries match their ids and need no file.
# Use: python -m rl_zoo3.train --algo ppo_lstm --env LunarLanderNoVel-v3 --conf-file hyperparams/baselines/ppo_lstm.yml

lunar_lander: &lunar_lander
  normalize: true
  n_envs: 32
  n_timesteps: !!float 5e6
  policy: MlpLstmPolicy
  n_steps: 512
  batch_size: 128
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01
  policy_kwargs: "dict(ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=64, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"

LunarLanderNoVel-v3: *lunar_lander
LunarLanderContinuousNoVel-v3: *lunar_lander
