"""Resident memory growth per env step of a training, with the heap's free pages released every
``release_heap_every`` updates (as shipped) and never (0), and the env steps/s of both.

RecurrentSACD on LunarLanderNoVel-v3 (Box2D: a simulator that allocates in C) at the sizes of its
``hyperparams/rsacd.yml`` entry (LSTM 64, MLP [64, 64], ``oar``, 32 windows of 32 steps, one update
every 10 env steps), with 1000 warm-up steps instead of 10000 so that more of the run trains. Each run
is a fresh process (the allocator's state is per process); the settings alternate run by run, in
the reverse order every other round (ABBA), so that a drift of the machine's load hits both alike.
Growth and speed are read from 10k env steps to the end.

usage: python benchmarks/speed/training_memory.py [--env LunarLanderNoVel-v3] [--steps 40000] [--rounds 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import gymnasium as gym
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentSACD
from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm

MARK_EVERY = 5000


def resident_mib() -> float:
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmRSS")) / 1024


class Marks(BaseCallback):
    """(env steps, resident MiB, seconds) every ``MARK_EVERY`` env steps."""

    def __init__(self) -> None:
        super().__init__()
        self.marks: list[tuple[int, float, float]] = []

    def _on_step(self) -> bool:
        if self.num_timesteps % MARK_EVERY == 0:
            self.marks.append((self.num_timesteps, resident_mib(), time.perf_counter()))
        return True


def one_run(env_id: str, steps: int, every: int) -> dict[str, float]:
    import rl_zoo3.import_envs  # noqa: F401  (registers the NoVel ids)

    th.set_num_threads(1)
    env = gym.make(env_id)
    algo = RecurrentSACD if isinstance(env.action_space, gym.spaces.Discrete) else RecurrentSAC
    model = algo(
        "MlpLstmPolicy",
        env,
        policy_kwargs=dict(history_inputs="oar", rnn_hidden_size=64, net_arch=[64, 64]),
        context_length=32,
        batch_size=32,
        learning_starts=1000,
        train_freq=10,
        seed=0,
    )
    model.release_heap_every = every
    marks = Marks()
    model.learn(steps, callback=marks)
    (t0, rss0, s0), (t1, rss1, s1) = marks.marks[1], marks.marks[-1]
    return {"kib_per_step": (rss1 - rss0) * 1024 / (t1 - t0), "steps_per_s": (t1 - t0) / (s1 - s0), "rss_end": rss1}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--env", default="LunarLanderNoVel-v3")
    parser.add_argument("--steps", type=int, default=40_000)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)  # a single run, in this process
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(one_run(args.env, args.steps, args.one)))
        return
    settings = [RecurrentOffPolicyAlgorithm.release_heap_every, 0]
    print(f"{args.env}, {args.steps} env steps a run, growth and speed from 10k steps on")
    print("| release_heap_every | round | resident growth, KiB per env step | env steps/s | resident at the end, MiB |")
    print("|---|---|---|---|---|")
    for round_ in range(args.rounds):
        for every in settings if round_ % 2 == 0 else settings[::-1]:
            command = [sys.executable, __file__, "--env", args.env, "--steps", str(args.steps), "--one", str(every)]
            run = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout.splitlines()[-1])
            growth, speed, end = run["kib_per_step"], run["steps_per_s"], run["rss_end"]
            print(f"| {every} | {round_} | {growth:.2f} | {speed:.0f} | {end:.0f} |", flush=True)


if __name__ == "__main__":
    main()
