"""Updates/s of RecurrentSACD on the credit-assignment tasks, and what a full-size run would cost.

Fills the buffer with random episodes of the task (no update), then times ``--steps`` updates of
whole-episode windows (context -1). Sizes: the paper's (RNN 128, MLP [128, 128], batch 32, CNN
embedders) and the CPU-sized benchmark setting of ``benchmarks/learning/discrete.yml`` (RNN 64, MLP
[64, 64]). The cost of a full run is the paper's budget times its ratio of 1/4 gradient steps per
env step, divided by the measured rate (acting and evaluation not counted).

usage: python benchmarks/speed/credit_update_speed.py [--steps 10] [--threads 1] [--device cpu]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch as th

import zoo_envs  # noqa: F401
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD

#: (label, env id, env kwargs, the paper's env-step budget)
TASKS = [
    ("Delayed-Catch, 40 runs (280 steps)", "DelayedCatch-v0", {}, 2.5e6),
    ("Delayed-Catch, 5 runs (35 steps)", "DelayedCatch-v0", {"runs": 5}, None),
    ("Key-to-Door, 15/60/10 (85 steps)", "KeyToDoor-v0", {}, 4e6),
]
SIZES = {"paper": (128, [128, 128]), "cpu": (64, [64, 64])}


def rate(env_id: str, env_kwargs: dict, rnn: int, mlp: list[int], steps: int, device: str) -> float:
    env = gym.make(env_id, **env_kwargs)
    fill = 4 * 300
    model = RecurrentSACD(
        "CnnLstmPolicy", env, learning_starts=fill, batch_size=32, context_length=-1, ent_coef=0.1, device=device,
        buffer_size=10_000, policy_kwargs=dict(rnn_hidden_size=rnn, net_arch=mlp, history_inputs="o"), seed=0,
    )  # fmt: skip
    model.learn(fill)
    model.train(gradient_steps=2, batch_size=32)  # warm-up
    if device != "cpu":
        th.cuda.synchronize()
    start = time.perf_counter()
    model.train(gradient_steps=steps, batch_size=32)
    if device != "cpu":
        th.cuda.synchronize()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--device", default="cpu")
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    print(f"torch {th.__version__}, threads {th.get_num_threads()}, device {args.device}, batch 32 whole episodes")
    print("| task | sizes | updates/s | full run: updates (ratio 1/4) | hours at this rate |")
    print("|---|---|---:|---:|---:|")
    for label, env_id, kwargs, budget in TASKS:
        for size, (rnn, mlp) in SIZES.items():
            ups = rate(env_id, kwargs, rnn, mlp, args.steps, args.device)
            updates = f"{budget / 4:,.0f}" if budget else "-"
            hours = f"{budget / 4 / ups / 3600:,.0f}" if budget else "-"
            print(f"| {label} | {size} (RNN {rnn}, MLP {mlp}) | {ups:.2f} | {updates} | {hours} |", flush=True)


if __name__ == "__main__":
    main()
