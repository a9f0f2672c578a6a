"""Wrapper overhead of zoo_envs: env steps/s of each registered id vs the env it wraps.

    nice python benchmarks/speed/env_overhead.py --steps 1000 --rounds 7 --out overhead.md

Both sides step pre-sampled random actions (resetting at episode ends, so reset costs count);
each round measures the base env and the wrapped one back to back (alternating which goes
first), and the table reports the medians over rounds, the ratio being the median of the
per-round ratios, which cancels most of the drift of a shared machine's load. Time is the
process's CPU time (``time.process_time``), not wall time: on a loaded machine wall time also
counts the slices the scheduler gives to other jobs, CPU time only this process's own work.

Both sides are made with ``gym.make`` (the same checker / order / time-limit wrappers). "Wraps"
is the upstream gymnasium / PyBullet / MuJoCo id. The point robots have no upstream env: by
default (``--point-base trial``) their base is the same dynamics and unit actions without the
meta-RL machinery, i.e. ``PointTrial`` with one episode of the whole horizon (k = 1), no task
and no done bit in the observation (which ``Wind-v0`` itself is: its ratio is 1 by
construction); ``--point-base native`` compares with the bare env's own step instead (native
actions, the move-and-reward step only).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
from gymnasium.envs.registration import EnvSpec

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import zoo_envs  # noqa: E402
from zoo_envs.point import POINT_TASKS, PointTrial  # noqa: E402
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


def point_base(name: str, native: bool) -> tuple[str, Callable[[], gym.Env]]:
    """(label, maker) of a point robot's base: its trial without the meta-RL machinery, or the bare env."""
    cls, draw, n_train, n_eval, horizon, k = POINT_TASKS[name]

    def bare() -> gym.Env:
        return cls(TaskSource(draw, n_train, n_eval))

    def single() -> gym.Env:
        return PointTrial(bare(), horizon * k, 1)

    label = f"bare {cls.__name__}" if native else f"{name}, k=1, no task / bit"
    spec = EnvSpec(f"{name}Base-v0", entry_point=bare if native else single, max_episode_steps=horizon * k)
    return label, lambda: gym.make(spec)


def base_of(env_id: str, native_point: bool = False) -> tuple[str, Callable[[], gym.Env]]:
    """(label, maker) of the env that ``env_id`` wraps."""
    kwargs = gym.spec(env_id).kwargs
    name = kwargs.get("robot", kwargs.get("name"))
    if name in POINT_TASKS:
        return point_base(name, native_point)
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
    start = time.process_time()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.process_time() - start
    env.close()
    return n_steps / elapsed


def measure(env_id: str, n_steps: int, rounds: int, native_point: bool = False) -> tuple[str, float, float, float]:
    """(base label, median base steps/s, median wrapped steps/s, median per-round wrapped / base)."""
    label, make_base = base_of(env_id, native_point)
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
    parser.add_argument("--ids", nargs="*", default=None, help="ids to measure (default: every id that wraps an upstream env)")
    parser.add_argument("--out", default=None, help="also write the table to this file")
    parser.add_argument(
        "--point-base", choices=("trial", "native"), default="trial",
        help="point robots' base: their trial without meta-RL machinery (default), or the bare env's step",
    )  # fmt: skip
    args = parser.parse_args()
    rows = ["| id | wraps | base steps/s | wrapped steps/s | wrapped / base |", "|---|---|---:|---:|---:|"]
    print("\n".join(rows), flush=True)
    # the credit-assignment envs are written from scratch: no upstream env to compare with
    default_ids = [i for i in zoo_envs.ENV_IDS if zoo_envs.FAMILY_OF[i] != "credit"]
    for env_id in args.ids or default_ids:
        label, base, wrapped, ratio = measure(env_id, args.steps, args.rounds, args.point_base == "native")
        rows.append(f"| `{env_id}` | {label} | {base:,.0f} | {wrapped:,.0f} | {ratio:.2f} |")
        print(rows[-1], flush=True)
    if args.out:
        Path(args.out).write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
