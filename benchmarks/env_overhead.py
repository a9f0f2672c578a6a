"""Wrapper overhead of zoo_envs: env steps/s of each registered id vs the env it wraps.

    nice python benchmarks/env_overhead.py --steps 1000 --rounds 7 --out overhead.md

Both sides step pre-sampled random actions (resetting at episode ends, so reset costs count);
each round measures the base env and the wrapped one back to back (alternating which goes
first), and the table reports the medians over rounds, the ratio being the median of the
per-round ratios, which cancels most of the drift of a shared machine's load. "Wraps" is the upstream gymnasium / PyBullet id, made with
``gym.make`` like the wrapped id; the point robots have no upstream env, so their base is the
bare simulator-free env with a plain time limit (what the wrapper stack adds is then all there is).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import zoo_envs  # noqa: E402
from zoo_envs.point import POINT_TASKS  # noqa: E402
from zoo_envs.tasks import TaskSource  # noqa: E402

#: zoo_envs robot / task name -> upstream id it wraps
UPSTREAM = {
    "Pendulum": "Pendulum-v1",
    "CartPole": "CartPole-v1",
    "Hopper": "HopperBulletEnv-v0",
    "Walker": "Walker2DBulletEnv-v0",
    "Ant": "AntBulletEnv-v0",
    "Cheetah": "HalfCheetahBulletEnv-v0",
    "CheetahVel": "HalfCheetah-v5",
    "CheetahDir": "HalfCheetah-v5",
    "AntDir": "Ant-v5",
    "HumanoidDir": "Humanoid-v5",
}


def base_of(env_id: str) -> tuple[str, Callable[[], gym.Env]]:
    """(label, maker) of the env that ``env_id`` wraps."""
    kwargs = gym.spec(env_id).kwargs
    name = kwargs.get("robot", kwargs.get("name"))
    if name in POINT_TASKS:
        cls, draw, n_train, n_eval, horizon, _ = POINT_TASKS[name]
        return f"bare {cls.__name__}", lambda: gym.wrappers.TimeLimit(cls(TaskSource(draw, n_train, n_eval)), horizon)
    upstream = UPSTREAM[name]
    if upstream.endswith("BulletEnv-v0"):
        import pybullet_envs_gymnasium  # noqa: F401  (registers the upstream ids)
    return upstream, lambda: gym.make(upstream)


def steps_per_second(make: Callable[[], gym.Env], n_steps: int, seed: int) -> float:
    """Random-action env steps per second, resets included."""
    env = make()
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return n_steps / elapsed


def measure(env_id: str, n_steps: int, rounds: int) -> tuple[str, float, float, float]:
    """(base label, median base steps/s, median wrapped steps/s, median per-round wrapped / base)."""
    label, make_base = base_of(env_id)
    base, wrapped = [], []
    for r in range(rounds):
        pair = [(base, make_base), (wrapped, lambda: gym.make(env_id))]
        for out, make in pair if r % 2 == 0 else pair[::-1]:
            out.append(steps_per_second(make, n_steps, r))
    ratio = statistics.median(w / b for w, b in zip(wrapped, base))
    return label, statistics.median(base), statistics.median(wrapped), ratio


def main() -> None:
    """Measure and print (and optionally write) the markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1000, help="env steps per measurement")
    parser.add_argument("--rounds", type=int, default=7, help="base / wrapped measurement pairs")
    parser.add_argument("--ids", nargs="*", default=None, help="ids to measure (default: every registered id)")
    parser.add_argument("--out", default=None, help="also write the table to this file")
    args = parser.parse_args()
    rows = ["| id | wraps | base steps/s | wrapped steps/s | wrapped / base |", "|---|---|---:|---:|---:|"]
    print("\n".join(rows), flush=True)
    for env_id in args.ids or zoo_envs.ENV_IDS:
        label, base, wrapped, ratio = measure(env_id, args.steps, args.rounds)
        rows.append(f"| `{env_id}` | {label} | {base:,.0f} | {wrapped:,.0f} | {ratio:.2f} |")
        print(rows[-1], flush=True)
    if args.out:
        Path(args.out).write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
