"""One learning run: an agent on an env for a budget of env steps, evaluated every ``--eval-freq`` steps.

Writes ``<out>/<algo>_<env>_s<seed>/evaluations.npz`` (SB3's EvalCallback format: deterministic
returns of ``--eval-episodes`` episodes) and ``time.txt`` (wall seconds).

usage: python benchmarks/learning.py --algo rtd3 --env PendulumV-v0 --seed 0 [--steps 20000] [--out DIR]
       python benchmarks/learning.py --algo rsacd --env KeyToDoor-v0 --env-kwargs '{"distractor_steps": 10}' --tag=-short
Algorithms: rtd3, rsac (recurrent, CPU-sized config below), td3, sac (SB3's MlpPolicy, same gamma/lr/budget);
rsacd (the paper's credit-assignment settings, CPU-sized, below) and dqn (SB3's DQN, Markovian) on discrete-action envs.
The run folder is ``<algo>_<env><tag>_s<seed>``; ``--tag`` names an ``--env-kwargs`` variant (e.g. ``-runs5``).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium as gym
import torch as th
from stable_baselines3 import DQN, SAC, TD3
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise

import zoo_envs  # noqa: F401  (registers the env ids)
from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentTD3
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD

#: The CPU-sized recurrent configuration of the sanity benchmarks (the paper's sizes are 128 / [256, 256] / batch 64).
#: ``--history`` and ``--context`` override the history inputs and the window length.
RECURRENT = dict(
    learning_rate=3e-4,
    gamma=0.9,
    batch_size=32,
    context_length=16,
    learning_starts=1000,
    policy_kwargs=dict(rnn_hidden_size=64, net_arch=[64, 64], history_inputs="oar"),
)
MARKOV = dict(learning_rate=3e-4, gamma=0.9, batch_size=256, learning_starts=1000, policy_kwargs=dict(net_arch=[64, 64]))
#: RecurrentSACD on the pixel credit-assignment tasks: the paper's sacd-lstm-max-o (batch 32, gamma 0.99, fixed
#: temperature 0.1, whole-episode context, history ``o``), CPU-sized: RNN 64 and MLP [64, 64] (the paper's
#: 128 / [128, 128] cost about 0.2 s per update on one core of the dev VM), the frame flattened by
#: MlpLstmPolicy (half the cost of CnnLstmPolicy here), and faster learning for a budget of 10^4 env steps
#: instead of the paper's 10^6: one update per env step (the paper: 1/4), learning rate 1e-3 and tau 0.05
#: (the paper: 3e-4 and 0.005). ``--policy`` and ``--rsacd-kwargs`` override them.
CREDIT = dict(
    learning_rate=1e-3,
    gamma=0.99,
    batch_size=32,
    context_length=-1,
    learning_starts=1000,
    ent_coef=0.1,
    tau=0.05,
    train_freq=1,
    gradient_steps=1,
    policy_kwargs=dict(rnn_hidden_size=64, net_arch=[64, 64], history_inputs="o"),
)
CREDIT_POLICY = "MlpLstmPolicy"
#: SB3's DQN (Markovian: the current frame only, flattened by MlpPolicy), the same budget and ratio.
DQN_CONFIG = dict(
    learning_rate=1e-4,
    gamma=0.99,
    batch_size=32,
    buffer_size=100_000,
    learning_starts=1000,
    train_freq=1,
    target_update_interval=1000,
    exploration_fraction=0.2,
    policy_kwargs=dict(net_arch=[64, 64]),
)
#: SB3's DQN on the CartPole ids: rl-zoo3's tuned CartPole-v1 configuration (hyperparams/dqn.yml there).
DQN_CARTPOLE = dict(
    learning_rate=2.3e-3,
    gamma=0.99,
    batch_size=64,
    buffer_size=100_000,
    learning_starts=1000,
    train_freq=256,
    gradient_steps=128,
    target_update_interval=10,
    exploration_fraction=0.16,
    exploration_final_eps=0.04,
    policy_kwargs=dict(net_arch=[256, 256]),
)


def make_model(algo: str, env: gym.Env, seed: int, rsacd_policy: str = CREDIT_POLICY):
    if algo == "rtd3":
        return RecurrentTD3("MlpLstmPolicy", env, seed=seed, **RECURRENT)
    if algo == "rsac":
        return RecurrentSAC("MlpLstmPolicy", env, seed=seed, **RECURRENT)
    if algo == "td3":
        noise = NormalActionNoise(0.0 * env.action_space.low, 0.1 + 0.0 * env.action_space.low)
        return TD3("MlpPolicy", env, seed=seed, action_noise=noise, policy_delay=1, **MARKOV)
    if algo == "sac":
        return SAC("MlpPolicy", env, seed=seed, **MARKOV)
    if algo == "rsacd":
        return RecurrentSACD(rsacd_policy, env, seed=seed, **CREDIT)
    if algo == "dqn":
        cartpole = env.spec is not None and env.spec.id.startswith("CartPole")
        return DQN("MlpPolicy", env, seed=seed, **(DQN_CARTPOLE if cartpole else DQN_CONFIG))
    raise ValueError(f"unknown algo {algo!r}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--algo", required=True, choices=["rtd3", "rsac", "td3", "sac", "rsacd", "dqn"])
    parser.add_argument("--env", required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--eval-freq", type=int, default=2000)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", default="benchmarks/results/pendulum")
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="JSON dict of gym.make kwargs")
    parser.add_argument("--tag", default="", help="suffix of the env name in the run folder (for --env-kwargs)")
    parser.add_argument("--history", default=None, help="history inputs of the recurrent agents (default: oar)")
    parser.add_argument("--context", type=int, default=None, help="context length of the recurrent agents (default: 16)")
    parser.add_argument("--policy", default=CREDIT_POLICY, help=f"policy of rsacd (default: {CREDIT_POLICY})")
    parser.add_argument("--rsacd-kwargs", type=json.loads, default={}, help="JSON dict overriding CREDIT (rsacd)")
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    run_dir = os.path.join(args.out, f"{args.algo}_{args.env}{args.tag}_s{args.seed}")
    os.makedirs(run_dir, exist_ok=True)

    if args.history:
        RECURRENT["policy_kwargs"]["history_inputs"] = args.history
    if args.context:
        RECURRENT["context_length"] = args.context
    CREDIT.update(args.rsacd_kwargs)
    model = make_model(args.algo, Monitor(gym.make(args.env, **args.env_kwargs)), args.seed, args.policy)
    eval_env = Monitor(gym.make(args.env, **args.env_kwargs))
    if hasattr(model, "wrap_history"):
        eval_env = model.wrap_history(eval_env)
    eval_env.reset(seed=10_000 + args.seed)
    callback = EvalCallback(
        eval_env, eval_freq=args.eval_freq, n_eval_episodes=args.eval_episodes, log_path=run_dir, verbose=0
    )
    start = time.time()
    model.learn(args.steps, callback=callback)
    with open(os.path.join(run_dir, "time.txt"), "w") as f:
        f.write(f"{time.time() - start:.1f}\n")
    print(f"{run_dir}: done in {time.time() - start:.0f}s, last eval {callback.last_mean_reward:.1f}", flush=True)


if __name__ == "__main__":
    main()
