"""Environment steps/s of ``learn()`` with ``gradient_steps=0``: the recurrent policies vs SB3's Markovian ones.

Every model acts through its policy from the first step (``learning_starts=0``), in alternating
rounds (one round runs each model once), so that a change of the machine's load hits all of them.
Continuous actions (``--env``): RecurrentTD3 (LSTM, GRU) and RecurrentSAC with ``oar`` against SB3's
TD3 ``MlpPolicy``; discrete actions (``--discrete-env``): RecurrentSACD against SB3's DQN
``MlpPolicy``. The recurrent policies run at the paper's sizes (RNN 128, MLP [256, 256]).

usage: python benchmarks/speed/acting_speed.py [--env PendulumV-v0] [--discrete-env CartPoleV-v0] [--steps 5000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import DQN, TD3

import zoo_envs  # noqa: F401
from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentSACD, RecurrentTD3


def rate(make_model, steps: int) -> float:
    model = make_model()
    model.learn(200)  # warm-up (allocations, first resets)
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--env", default="PendulumV-v0")
    parser.add_argument("--discrete-env", default="CartPoleV-v0")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    common = dict(learning_starts=0, gradient_steps=0, seed=0)
    box, discrete = (lambda: gym.make(args.env)), (lambda: gym.make(args.discrete_env))
    oar = dict(history_inputs="oar")
    makers = {  # name -> (baseline of its row, model maker)
        "SB3 TD3 MlpPolicy": (None, lambda: TD3("MlpPolicy", box(), **common)),
        "RecurrentTD3 MlpLstmPolicy": ("SB3 TD3 MlpPolicy", lambda: RecurrentTD3("MlpLstmPolicy", box(), **common)),
        "RecurrentTD3 MlpGruPolicy": ("SB3 TD3 MlpPolicy", lambda: RecurrentTD3("MlpGruPolicy", box(), **common)),
        "RecurrentSAC MlpLstmPolicy (oar)": (
            "SB3 TD3 MlpPolicy",
            lambda: RecurrentSAC("MlpLstmPolicy", box(), policy_kwargs=oar, **common),
        ),
        "SB3 DQN MlpPolicy": (None, lambda: DQN("MlpPolicy", discrete(), **common)),
        "RecurrentSACD MlpLstmPolicy": ("SB3 DQN MlpPolicy", lambda: RecurrentSACD("MlpLstmPolicy", discrete(), **common)),
    }
    rates: dict[str, list[float]] = {name: [] for name in makers}
    for _ in range(args.rounds):
        for name, (_, make_model) in makers.items():
            rates[name].append(rate(make_model, args.steps))
    print(f"{args.env} / {args.discrete_env}, {args.steps} steps x {args.rounds} rounds, torch threads {th.get_num_threads()}")
    print("| policy | env | env steps/s (median) | vs baseline |")
    print("|---|---|---|---|")
    for name, (baseline, _) in makers.items():
        med = float(np.median(rates[name]))
        env = args.env if "TD3" in name or "RecurrentSAC " in name else args.discrete_env
        ratio = f"{med / float(np.median(rates[baseline])):.2f} of {baseline}" if baseline else "1.00"
        print(f"| {name} | {env} | {med:.0f} | {ratio} |")


if __name__ == "__main__":
    main()
