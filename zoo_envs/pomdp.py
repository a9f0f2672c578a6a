"""The "standard" POMDPs: occluded classic control and PyBullet locomotion (-P / -V / oracle).

``-P`` keeps positions, angles and foot contacts; ``-V`` keeps velocities; the oracle keeps the
full observation (the hidden state is exactly what the occlusion removed).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.classic_control.pendulum import PendulumEnv, angle_normalize

from zoo_envs.wrappers import KeepIndices, UnitMap, kept_entries, unit_actions

#: robot -> {"P": kept indices, "V": kept indices} of the full observation: the -P / -V split of Ni et al. (ICML 2022),
#: listed in docs/environments.md.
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

    :meth:`advance` is ``PendulumEnv.step``'s arithmetic, operation for operation and in the same
    numpy types (so the same floats; tests pin it step by step against the generic wrappers over
    actions inside and outside [-1, 1]), with two changes that cost nothing in exactness: the unit
    action is mapped onto the torque range by one multiply (Pendulum clips the torque to
    ``[-max_torque, max_torque]`` itself, which is the clip UnitActions would do; see
    :attr:`~zoo_envs.wrappers.UnitMap.unclipped`), and both clips are ``min``/``max`` on scalars
    instead of ``np.clip`` (exact, and a fifth of the step's time). Subclasses build only the
    observation entries they keep.
    """

    def __init__(self, render_mode: str | None = None) -> None:
        super().__init__(render_mode=render_mode)
        unit = UnitMap(self.action_space)
        self.action_space = unit.space
        self._native = unit.unclipped
        self._torque_bounds = (np.float32(-self.max_torque), np.float32(self.max_torque))

    def advance(self, action: Any) -> np.float64:
        """One step of Pendulum's dynamics from a unit action; returns the reward (``self.state`` is updated)."""
        th, thdot = self.state
        low, high = self._torque_bounds
        u = min(max(self._native(action)[0], low), high)  # np.clip(u, -max_torque, max_torque)[0], a float32
        self.last_u = u  # for rendering
        costs = angle_normalize(th) ** 2 + 0.1 * thdot**2 + 0.001 * (u**2)
        newthdot = thdot + (3 * self.g / (2 * self.l) * np.sin(th) + 3.0 / (self.m * self.l**2) * u) * self.dt
        newthdot = min(max(newthdot, -self.max_speed), self.max_speed)
        self.state = np.array([th + newthdot * self.dt, newthdot])
        if self.render_mode == "human":
            self.render()
        return -costs

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Pendulum's step with the unit action mapped onto its torque range."""
        reward = self.advance(action)
        return self._get_obs(), reward, False, False, {}


class PendulumPOMDP(UnitPendulum):
    """Pendulum with unit torques and only the ``kept`` observation entries: one env, no wrappers.

    ``KeepIndices(UnitActions(PendulumEnv()), kept)`` as one env (tests pin it); the observation
    is built from the kept entries only (the same float32 values as slicing Pendulum's).
    """

    def __init__(self, kept: Sequence[int], render_mode: str | None = None) -> None:
        super().__init__(render_mode=render_mode)
        indices, self.observation_space = kept_entries(self.observation_space, kept)
        self._kept = tuple(int(i) for i in indices)
        self._velocity_only = self._kept == (2,)

    def _get_obs(self) -> np.ndarray:
        theta, thetadot = self.state
        if self._velocity_only:
            return np.array([thetadot], dtype=np.float32)
        full = (np.cos(theta), np.sin(theta), thetadot)
        return np.array([full[i] for i in self._kept], dtype=np.float32)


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
    wrappers slowed by a quarter (and the fused step's scalar clips win back more than the wrapping costs).
    """
    if kept not in ("P", "V", None):
        raise ValueError(f"kept must be 'P', 'V' or None, got {kept!r}")
    if robot == "Pendulum":
        if kept is None:
            return UnitPendulum(render_mode=render_mode)
        return PendulumPOMDP(OCCLUSION[robot][kept], render_mode=render_mode)
    env = unit_actions(make_base(robot, render_mode=render_mode))
    return env if kept is None else KeepIndices(env, OCCLUSION[robot][kept])
