"""Where the wall time of one rl-zoo3 training goes: updates, acting, env, replay buffer, evaluation, logging.

Runs ``python -m rl_zoo3.train`` in this process (rl-zoo3's own ``train()``, as the sweep runner
does) with timers around the parts of SB3's loop, and prints each part's share of the training's
wall time. Timers, not a profiler: a profiler inflates the parts made of many small Python calls.

- updates: ``train()`` (gradient steps), of which buffer sampling: ``SequenceReplayBuffer.sample``
- acting: ``_sample_action`` (the policy's step, noise, scaling)
- env: the training VecEnv's ``step`` (wrappers and Monitor included)
- buffer add: ``_store_transition``
- evaluation: ``EvalCallback`` (its episodes, env and policy alike)
- logging: ``Logger.dump``

usage: python benchmarks/speed/run_profile.py --algo rtd3 --env HopperV-v0 [-n 12000] [--eval-freq 10000]
       [--eval-episodes 10] [--params learning_starts:1000 ...]
The ``--params`` default is the CPU-sized setting (RNN 64, MLP [64, 64], 32 windows of 32 steps).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
import sys
import tempfile
import time
from collections import defaultdict

CPU_SETTING = [
    "learning_starts:1000",
    "batch_size:32",
    "context_length:32",
    "policy_kwargs:dict(history_inputs='oa', rnn_hidden_size=64, net_arch=[64, 64])",
]


def timed(owner: type, name: str, part: str, totals: dict[str, float], skip_inside: list[str] | None = None) -> None:
    """Add the time spent in ``owner.name`` to ``totals[part]`` (not counted while a ``skip_inside`` part runs)."""
    original = getattr(owner, name)
    active: list[str] = totals.setdefault("_active", [])  # type: ignore[assignment]

    @functools.wraps(original)
    def wrapper(*args, **kwargs):
        if skip_inside and any(p in active for p in skip_inside):
            return original(*args, **kwargs)
        active.append(part)
        start = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[part] += time.perf_counter() - start
            active.pop()

    setattr(owner, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--algo", default="rtd3")
    parser.add_argument("--env", default="PendulumV-v0")
    parser.add_argument("-n", type=int, default=12_000)
    parser.add_argument("--eval-freq", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--params", nargs="+", default=CPU_SETTING)
    args = parser.parse_args()

    import rl_zoo3.train
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import DummyVecEnv

    import sb3_recurrent_offpolicy.zoo  # noqa: F401  (registers the algorithms)
    from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer
    from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm

    totals: dict[str, float] = defaultdict(float)
    timed(RecurrentOffPolicyAlgorithm, "train", "updates", totals)
    timed(SequenceReplayBuffer, "sample", "buffer sampling (in updates)", totals)
    timed(RecurrentOffPolicyAlgorithm, "_sample_action", "acting", totals)
    timed(RecurrentOffPolicyAlgorithm, "_store_transition", "buffer add", totals)
    timed(DummyVecEnv, "step_wait", "env", totals, skip_inside=["evaluation"])
    timed(EvalCallback, "_on_step", "evaluation", totals)
    timed(Logger, "dump", "logging", totals)
    timed(RecurrentOffPolicyAlgorithm, "learn", "learn (all)", totals)

    with tempfile.TemporaryDirectory() as logs, contextlib.redirect_stdout(io.StringIO()):
        sys.argv = ["rl_zoo3.train", "--algo", args.algo, "--env", args.env, "-n", str(args.n), "-f", logs]
        sys.argv += ["--num-threads", "1", "--eval-freq", str(args.eval_freq), "--eval-episodes", str(args.eval_episodes)]
        sys.argv += ["--seed", "0", "--hyperparams", *args.params]
        rl_zoo3.train.train()

    total = totals["learn (all)"]
    parts = ["updates", "acting", "env", "buffer add", "evaluation", "logging"]
    rest = total - sum(totals[p] for p in parts)
    print(f"{args.algo} on {args.env}, {args.n} env steps, evaluation {args.eval_episodes} episodes every {args.eval_freq}")
    print(f"params: {' '.join(args.params)}")
    print(f"wall time of learn(): {total:.1f} s ({args.n / total:.1f} env steps/s)")
    print("| part | seconds | share |")
    print("|---|---|---|")
    for part in [*parts[:1], "buffer sampling (in updates)", *parts[1:]]:
        print(f"| {part} | {totals[part]:.1f} | {totals[part] / total:.1%} |")
    print(f"| rest of SB3's loop (callbacks, bookkeeping) | {rest:.1f} | {rest / total:.1%} |")


if __name__ == "__main__":
    main()
