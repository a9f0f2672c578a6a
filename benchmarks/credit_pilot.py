"""Quick pilot of a RecurrentSACD setting on a credit-assignment env: learn in 5 chunks, evaluate after each.

The base settings are the paper's sacd-lstm-max-o at CPU size (RNN 64, MLP [64, 64], lr 3e-4, tau
0.005, temperature 0.1, ratio 1/4, whole episodes); ``OVERRIDES`` (JSON) changes any of them.
Prints, per chunk, the mean deterministic return of EPISODES (20) episodes and the success rate (``is_success``).

usage: python benchmarks/credit_pilot.py ENV_ID ENV_KWARGS STEPS POLICY OVERRIDES [EPISODES]
       python benchmarks/credit_pilot.py DelayedCatch-v0 '{"runs": 5}' 30000 MlpLstmPolicy \\
           '{"train_freq": 1, "learning_rate": 1e-3, "tau": 0.01, "ent_coef": 0.03}'
"""

from __future__ import annotations

import json
import sys
import time

import gymnasium as gym
import numpy as np
import torch as th
from learning import CREDIT  # benchmarks/ is on the path when this runs as a script
from stable_baselines3.common.evaluation import evaluate_policy

import zoo_envs  # noqa: F401  (registers the env ids)
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD

#: learning.py's CREDIT with the paper's learning rate, tau and ratio put back
BASE = {**CREDIT, "learning_rate": 3e-4, "tau": 0.005, "train_freq": 4}


def main() -> None:
    env_id, env_kwargs, steps, policy = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    settings = {**BASE, **json.loads(sys.argv[5])}
    episodes = int(sys.argv[6]) if len(sys.argv) > 6 else 20
    th.set_num_threads(1)
    model = RecurrentSACD(policy, gym.make(env_id, **env_kwargs), seed=0, **settings)
    start, chunk = time.time(), steps // 5
    for i in range(1, 6):
        model.learn(chunk, reset_num_timesteps=False)
        successes: list[float] = []

        def record(local: dict, _: dict, successes: list[float] = successes) -> None:
            if local["done"]:
                successes.append(float(local["info"].get("is_success", 0.0)))

        mean, std = evaluate_policy(model, gym.make(env_id, **env_kwargs), episodes, deterministic=True, callback=record)
        print(f"{i * chunk} steps {time.time() - start:.0f}s return {mean:.2f}+-{std:.2f} "
              f"success {np.mean(successes):.2f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
