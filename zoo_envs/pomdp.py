"""The "standard" POMDPs: occluded classic control and PyBullet locomotion (-P / -V / oracle).

``-P`` keeps positions, angles and foot contacts; ``-V`` keeps velocities; the oracle keeps the
full observation (the hidden state is exactly what the occlusion removed).
"""

from __future__ import annotations

import gymnasium as gym

from zoo_envs.wrappers import KeepIndices, unit_actions

#: robot -> {"P": kept indices, "V": kept indices} of the full observation (REFERENCE.md, section 3).
#: PyBullet layout: [z - z0, sin, cos (angle to target), 0.3 vx, 0.3 vy, 0.3 vz, roll, pitch],
#: then (position, speed) per joint, then foot contacts; tests check it against the simulator.
OCCLUSION: dict[str, dict[str, tuple[int, ...]]] = {
    "Pendulum": {"P": (0, 1), "V": (2,)},
    "CartPole": {"P": (0, 2), "V": (1, 3)},
    "Hopper": {"P": (0, 1, 2, 6, 7, 8, 10, 12, 14), "V": (3, 4, 5, 9, 11, 13)},
    "Walker": {"P": (0, 1, 2, 6, 7, 8, 10, 12, 14, 16, 18, 20, 21), "V": (3, 4, 5, 9, 11, 13, 15, 17, 19)},
    "Ant": {
        "P": (0, 1, 2, 6, 7, 8, 10, 12, 14, 16, 18, 20, 22, 24, 25, 26, 27),
        "V": (3, 4, 5, 9, 11, 13, 15, 17, 19, 21, 23),
    },
    "Cheetah": {
        "P": (0, 1, 2, 6, 7, 8, 10, 12, 14, 16, 18, 20, 21, 22, 23, 24, 25),
        "V": (3, 4, 5, 9, 11, 13, 15, 17, 19),
    },
}

#: robots that need PyBullet (the others are gymnasium's classic control)
BULLET_ROBOTS = ("Hopper", "Walker", "Ant", "Cheetah")


def make_base(robot: str, render_mode: str | None = None) -> gym.Env:
    """The full-observation env ``robot`` wraps, without a time limit (the registry adds it)."""
    if robot in BULLET_ROBOTS:
        from zoo_envs.bullet import make_bullet

        return make_bullet(robot, render_mode=render_mode)
    if robot == "Pendulum":
        from gymnasium.envs.classic_control.pendulum import PendulumEnv

        return PendulumEnv(render_mode=render_mode)
    if robot == "CartPole":
        from gymnasium.envs.classic_control.cartpole import CartPoleEnv

        return CartPoleEnv(render_mode=render_mode)
    raise ValueError(f"unknown robot {robot!r}; expected one of {sorted(OCCLUSION)}")


def make_pomdp(robot: str, kept: str | None = None, render_mode: str | None = None) -> gym.Env:
    """``robot`` with only the ``kept`` ("P" or "V") entries observed; ``None`` = oracle (full).

    Continuous actions are exposed in [-1, 1].
    """
    env = unit_actions(make_base(robot, render_mode=render_mode))
    if kept is None:
        return env
    if kept not in ("P", "V"):
        raise ValueError(f"kept must be 'P', 'V' or None, got {kept!r}")
    return KeepIndices(env, OCCLUSION[robot][kept])
