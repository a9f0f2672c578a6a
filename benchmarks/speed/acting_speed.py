"""Environment steps/s of ``learn()`` with ``gradient_steps=0``: recurrent policies vs SB3's TD3 MlpPolicy.

Both act through their policy from the first step (``learning_starts=0``), on the same env, in
alternating rounds; the recurrent policies run at the paper's sizes (RNN 128, MLP [256, 256]).

usage: python benchmarks/speed/acting_speed.py [--env PendulumV-v0] [--steps 5000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import TD3

import zoo_envs  # noqa: F401
from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentTD3


def rate(make_model, steps: int) -> float:
    model = make_model()
    model.learn(200)  # warm-up (allocations, first resets)
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--env", default="PendulumV-v0")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    common = dict(learning_starts=0, gradient_steps=0, seed=0)
    makers = {
        "SB3 TD3 MlpPolicy": lambda: TD3("MlpPolicy", gym.make(args.env), **common),
        "RecurrentTD3 MlpLstmPolicy": lambda: RecurrentTD3("MlpLstmPolicy", gym.make(args.env), **common),
        "RecurrentTD3 MlpGruPolicy": lambda: RecurrentTD3("MlpGruPolicy", gym.make(args.env), **common),
        "RecurrentSAC MlpLstmPolicy (oar)": lambda: RecurrentSAC(
            "MlpLstmPolicy", gym.make(args.env), policy_kwargs=dict(history_inputs="oar"), **common
        ),
    }
    rates: dict[str, list[float]] = {name: [] for name in makers}
    for _ in range(args.rounds):
        for name, make_model in makers.items():
            rates[name].append(rate(make_model, args.steps))
    base = float(np.median(rates["SB3 TD3 MlpPolicy"]))
    print(f"env {args.env}, {args.steps} steps x {args.rounds} rounds, torch threads {th.get_num_threads()}")
    print("| policy | env steps/s (median) | vs SB3 TD3 |")
    print("|---|---|---|")
    for name, values in rates.items():
        med = float(np.median(values))
        print(f"| {name} | {med:.0f} | {med / base:.2f} |")


if __name__ == "__main__":
    main()
