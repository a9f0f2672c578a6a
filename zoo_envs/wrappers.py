"""The few wrappers every family shares: occlusion, unit actions, oracle inputs, k-episode tasks.

Each concept lives here once; the family modules only compose them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class KeepIndices(gym.ObservationWrapper):
    """Occlusion: keep only the observation entries at ``indices`` (the -P / -V POMDPs)."""

    def __init__(self, env: gym.Env, indices: Sequence[int]) -> None:
        super().__init__(env)
        box = env.observation_space
        assert isinstance(box, spaces.Box) and len(box.shape) == 1, box
        self.indices = np.asarray(indices, dtype=np.intp)
        if self.indices.size == 0 or self.indices.max() >= box.shape[0] or self.indices.min() < 0:
            raise ValueError(f"indices {list(indices)} do not fit an observation of size {box.shape[0]}")
        self.observation_space = spaces.Box(box.low[self.indices], box.high[self.indices], dtype=box.dtype)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Slice the kept entries (a copy, so callers may keep it)."""
        return observation[self.indices]


class UnitActions(gym.ActionWrapper):
    """Expose a Box action space as [-1, 1]^n: map linearly onto the env's bounds, clipped to them."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        box = env.action_space
        assert isinstance(box, spaces.Box) and np.all(np.isfinite(box.low)) and np.all(np.isfinite(box.high)), box
        self._dtype = box.dtype
        self._low, self._high = box.low.copy(), box.high.copy()
        self._mid = ((box.high.astype(np.float64) + box.low) / 2.0).astype(box.dtype)
        self._half = ((box.high.astype(np.float64) - box.low) / 2.0).astype(box.dtype)
        self.action_space = spaces.Box(-1.0, 1.0, shape=box.shape, dtype=np.float32)

    def action(self, action: np.ndarray) -> np.ndarray:
        """[-1, 1] -> [low, high]; out-of-range inputs land on the bounds (few numpy calls: hot path)."""
        native = np.asarray(action, dtype=self._dtype) * self._half
        native += self._mid
        return native.clip(self._low, self._high, out=native)


def unit_actions(env: gym.Env) -> gym.Env:
    """Wrap ``env`` in :class:`UnitActions` unless its actions already are float32 [-1, 1] (or discrete)."""
    space = env.action_space
    if not isinstance(space, spaces.Box):
        return env
    if np.all(space.low == -1.0) and np.all(space.high == 1.0) and space.dtype == np.float32:
        return env
    return UnitActions(env)


def _append_box(box: spaces.Box, low: np.ndarray, high: np.ndarray) -> spaces.Box:
    """A Box with ``low``/``high`` appended to ``box``'s bounds, in ``box``'s dtype."""
    return spaces.Box(
        np.concatenate([box.low, np.asarray(low, dtype=box.dtype)]),
        np.concatenate([box.high, np.asarray(high, dtype=box.dtype)]),
        dtype=box.dtype,
    )


class AppendTask(gym.ObservationWrapper):
    """Oracle input: append the env's hidden task / dynamics parameters to every observation.

    The wrapped stack must provide ``task_vector() -> np.ndarray`` (the current parameters, a
    read-only array) and ``task_bounds() -> (low, high)``, found through
    :meth:`gymnasium.Env.get_wrapper_attr`; the vector is read after ``reset`` and every ``step``.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        low, high = env.get_wrapper_attr("task_bounds")()
        self.observation_space = _append_box(env.observation_space, low, high)
        self._dtype = self.observation_space.dtype
        self._task_vector = env.get_wrapper_attr("task_vector")

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Concatenate observation and task vector (one numpy call: hot path)."""
        return np.concatenate((observation, self._task_vector()), dtype=self._dtype)


class MultiEpisodeTask(gym.Wrapper):
    """Meta-RL trial: ``k`` inner episodes of ``horizon`` steps on one task, one gymnasium episode.

    The wrapped env samples its task in ``reset`` (outer reset) and keeps it when reset with
    ``options={"keep_task": True}`` (inner reset). When ``k > 1`` the inner-episode done bit is
    appended as the LAST observation entry; on every step ``info["inner_done"]`` tells whether
    that step ended an inner episode (what the history input ``d`` reads). The trial terminates
    when the last inner episode terminates and is truncated when it hits ``horizon``.
    """

    def __init__(self, env: gym.Env, horizon: int, k: int) -> None:
        super().__init__(env)
        if horizon < 1 or k < 1:
            raise ValueError("horizon and k must be positive")
        self.horizon, self.k = int(horizon), int(k)
        box = env.observation_space
        if k > 1:
            self.observation_space = _append_box(box, np.zeros(1), np.ones(1))
        self._dtype = box.dtype
        self._bits = (np.zeros(1, box.dtype), np.ones(1, box.dtype))
        self._t = 0
        self._episode = 0

    def _with_bit(self, observation: np.ndarray, done: bool) -> np.ndarray:
        if self.k == 1:
            return observation
        return np.concatenate((observation, self._bits[done]), dtype=self._dtype)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start a new trial (new task, inner episode 0)."""
        self._t, self._episode = 0, 0
        obs, info = self.env.reset(seed=seed, options=options)
        info["inner_done"], info["inner_episode"] = False, 0
        return self._with_bit(obs, False), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        """Step the inner env; at an inner episode's end reset it on the same task."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._t += 1
        inner_done = bool(terminated or truncated or self._t >= self.horizon)
        info["inner_done"], info["inner_episode"] = inner_done, self._episode
        if not inner_done:
            return self._with_bit(obs, False), reward, False, False, info
        if self._episode + 1 >= self.k:
            return self._with_bit(obs, True), reward, bool(terminated), not terminated, info
        # Inner boundary: the agent sees the first observation of the next inner episode with
        # the done bit set; the last observation of the finished one goes to info.
        info["inner_terminal_observation"] = obs
        self._episode += 1
        self._t = 0
        obs, reset_info = self.env.reset(options={"keep_task": True})
        info.update({f"reset_{key}": value for key, value in reset_info.items()})
        return self._with_bit(obs, True), reward, False, False, info


def meta_trial(env: gym.Env, oracle: bool, horizon: int, k: int) -> gym.Env:
    """The meta-RL stack over a task env: unit actions, the task appended if ``oracle``, k inner episodes."""
    env = unit_actions(env)
    if oracle:
        env = AppendTask(env)
    return MultiEpisodeTask(env, horizon=horizon, k=k)
