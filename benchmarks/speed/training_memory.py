"""Resident memory growth per env step of a training, with the heap's free pages released every
``release_heap_every`` updates (as shipped) and never (0), and the env steps/s of both.

The training is ``python -m rl_zoo3.train --algo rsacd --env LunarLanderNoVel-v3`` with the entry of
``hyperparams/rsacd.yml`` as it stands (Box2D: a simulator that allocates in C), run in this process
as the sweep runs it, without evaluations and with ``--params`` on top (by default 1000 warm-up steps
instead of the entry's, so that more of the run trains). Each run is a fresh process (the allocator's
state is per process); the settings alternate run by run, in the reverse order every other round
(ABBA), so that a drift of the machine's load hits both alike. Growth and speed are read from 10k
env steps to the end.

usage: python benchmarks/speed/training_memory.py [--algo rsacd] [--env LunarLanderNoVel-v3] [--steps 40000]
       [--rounds 2] [--params learning_starts:1000 ...]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import subprocess
import sys
import tempfile
import time

MARK_EVERY = 5000


def one_run(algo: str, env_id: str, steps: int, every: int, params: list[str]) -> dict[str, float]:
    """One rl-zoo3 training with ``release_heap_every = every``: growth and speed from 10k env steps on."""
    import rl_zoo3.train
    from stable_baselines3.common.callbacks import BaseCallback

    import sb3_recurrent_offpolicy.zoo  # noqa: F401  (registers the algorithms)
    from sb3_recurrent_offpolicy.common.memory import resident_mib
    from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm

    class Marks(BaseCallback):
        """(env steps, resident MiB, seconds) every ``MARK_EVERY`` env steps."""

        def __init__(self) -> None:
            super().__init__()
            self.marks: list[tuple[int, float, float]] = []

        def _on_step(self) -> bool:
            if self.num_timesteps % MARK_EVERY == 0:
                self.marks.append((self.num_timesteps, resident_mib(), time.perf_counter()))
            return True

    marks = Marks()
    learn = RecurrentOffPolicyAlgorithm.learn

    def learn_with_marks(self, *args, callback=None, **kwargs):
        self.release_heap_every = every
        callbacks = callback if isinstance(callback, list) else [callback] if callback is not None else []
        return learn(self, *args, callback=[*callbacks, marks], **kwargs)

    RecurrentOffPolicyAlgorithm.learn = learn_with_marks
    with tempfile.TemporaryDirectory() as logs, contextlib.redirect_stdout(io.StringIO()):
        sys.argv = ["rl_zoo3.train", "--algo", algo, "--env", env_id, "-n", str(steps), "-f", logs, "--seed", "0"]
        sys.argv += ["--num-threads", "1", "--eval-freq", "-1", "--hyperparams", *params]
        rl_zoo3.train.train()
    (t0, rss0, s0), (t1, rss1, s1) = marks.marks[1], marks.marks[-1]
    return {"kib_per_step": (rss1 - rss0) * 1024 / (t1 - t0), "steps_per_s": (t1 - t0) / (s1 - s0), "rss_end": rss1}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--algo", default="rsacd")
    parser.add_argument("--env", default="LunarLanderNoVel-v3")
    parser.add_argument("--steps", type=int, default=40_000)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--params", nargs="+", default=["learning_starts:1000"])
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)  # a single run, in this process
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(one_run(args.algo, args.env, args.steps, args.one, args.params)))
        return
    from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm

    settings = [RecurrentOffPolicyAlgorithm.release_heap_every, 0]
    print(f"{args.algo} on {args.env}, {args.steps} env steps a run, params {' '.join(args.params)}; from 10k steps on")
    print("| release_heap_every | round | resident growth, KiB per env step | env steps/s | resident at the end, MiB |")
    print("|---|---|---|---|---|")
    for round_ in range(args.rounds):
        for every in settings if round_ % 2 == 0 else settings[::-1]:
            command = [sys.executable, __file__, "--algo", args.algo, "--env", args.env, "--steps", str(args.steps)]
            command += ["--one", str(every), "--params", *args.params]
            run = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout.splitlines()[-1])
            growth, speed, end = run["kib_per_step"], run["steps_per_s"], run["rss_end"]
            print(f"| {every} | {round_} | {growth:.2f} | {speed:.0f} | {end:.0f} |", flush=True)


if __name__ == "__main__":
    main()
