"""The "standard" POMDPs: occluded classic control and PyBullet locomotion (-P / -V / oracle).

``-P`` keeps positions, angles and foot contacts; ``-V`` keeps velocities; the oracle keeps the
full observation (the hidden state is exactly what the occlusion removed).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.classic_control.pendulum import PendulumEnv

from zoo_envs.wrappers import KeepIndices, UnitMap, as_slice, kept_entries, unit_actions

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


class UnitPendulum(PendulumEnv):
    """Pendulum with unit torques: ``UnitActions(PendulumEnv())`` as one env (the oracle id).

    Pendulum clips the torque to ``[-max_torque, max_torque]`` itself, which is the clip
    UnitActions would do, so one numpy multiply maps the action (see
    :attr:`~zoo_envs.wrappers.UnitMap.unclipped`); tests pin the two step by step.
    """

    def __init__(self, render_mode: str | None = None) -> None:
        super().__init__(render_mode=render_mode)
        unit = UnitMap(self.action_space)
        self.action_space = unit.space
        self._native = unit.unclipped

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Pendulum's step with the unit action mapped onto its torque range."""
        return PendulumEnv.step(self, self._native(action))


class PendulumPOMDP(UnitPendulum):
    """Pendulum with unit torques and only the ``kept`` observation entries: one env, no wrappers.

    ``KeepIndices(UnitActions(PendulumEnv()), kept)`` as one env (tests pin it): the kept
    entries are a basic slice (a view) of the fresh array Pendulum builds for each observation.
    """

    def __init__(self, kept: Sequence[int], render_mode: str | None = None) -> None:
        super().__init__(render_mode=render_mode)
        indices, self.observation_space = kept_entries(self.observation_space, kept)
        self._kept = as_slice(indices) or indices

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Pendulum's step with the unit action mapped onto its torque range; the kept entries."""
        obs, reward, terminated, truncated, info = PendulumEnv.step(self, self._native(action))
        return obs[self._kept], reward, terminated, truncated, info

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Pendulum's reset; the kept entries."""
        obs, info = PendulumEnv.reset(self, seed=seed, options=options)
        return obs[self._kept], info


def make_base(robot: str, render_mode: str | None = None) -> gym.Env:
    """The full-observation env ``robot`` wraps, without a time limit (the registry adds it)."""
    if robot in BULLET_ROBOTS:
        from zoo_envs.bullet import make_bullet

        return make_bullet(robot, render_mode=render_mode)
    if robot == "Pendulum":
        return PendulumEnv(render_mode=render_mode)
    if robot == "CartPole":
        from gymnasium.envs.classic_control.cartpole import CartPoleEnv

        return CartPoleEnv(render_mode=render_mode)
    raise ValueError(f"unknown robot {robot!r}; expected one of {sorted(OCCLUSION)}")


def make_pomdp(robot: str, kept: str | None = None, render_mode: str | None = None) -> gym.Env:
    """``robot`` with only the ``kept`` ("P" or "V") entries observed; ``None`` = oracle (full).

    Continuous actions are exposed in [-1, 1]. Pendulum is :class:`UnitPendulum` /
    :class:`PendulumPOMDP`, fused: its step is about 30 microseconds, which the two generic
    wrappers slowed by a quarter.
    """
    if kept not in ("P", "V", None):
        raise ValueError(f"kept must be 'P', 'V' or None, got {kept!r}")
    if robot == "Pendulum":
        if kept is None:
            return UnitPendulum(render_mode=render_mode)
        return PendulumPOMDP(OCCLUSION[robot][kept], render_mode=render_mode)
    env = unit_actions(make_base(robot, render_mode=render_mode))
    return env if kept is None else KeepIndices(env, OCCLUSION[robot][kept])
