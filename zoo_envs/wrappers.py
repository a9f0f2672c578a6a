"""The few wrappers every family shares: occlusion, unit actions, oracle inputs, k-episode tasks.

Each concept lives here once; the family modules only compose them. The per-step costs matter for
the cheap envs (Pendulum, the point robots: 10-50 microseconds a step), so the meta-RL trial is
one wrapper layer (unit actions, task and done bit in one step), and the unit-action map and the
kept indices are plain objects that a fused env (``zoo_envs.pomdp.PendulumPOMDP``,
``zoo_envs.point.PointTrial``) can use without a wrapper around it.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Sequence
from functools import partial
from operator import add, mul
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

#: ``info`` key set by the multi-episode (meta-RL) tasks on every step: True on the step that ends an
#: inner episode. ``sb3_recurrent_offpolicy``'s ``HistoryWrapper`` reads it for the history input ``d``.
INNER_DONE_KEY = "inner_done"


def kept_entries(box: spaces.Box, indices: Sequence[int]) -> tuple[np.ndarray, spaces.Box]:
    """Occlusion: (index array, Box of the kept entries) for keeping ``indices`` of a 1-D ``box``."""
    assert isinstance(box, spaces.Box) and len(box.shape) == 1, box
    kept = np.asarray(indices, dtype=np.intp)
    if kept.size == 0 or kept.max() >= box.shape[0] or kept.min() < 0:
        raise ValueError(f"indices {list(indices)} do not fit an observation of size {box.shape[0]}")
    return kept, spaces.Box(box.low[kept], box.high[kept], dtype=box.dtype)


class KeepIndices(gym.ObservationWrapper):
    """Occlusion: keep only the observation entries at ``indices`` (the -P / -V POMDPs)."""

    def __init__(self, env: gym.Env, indices: Sequence[int]) -> None:
        super().__init__(env)
        self.indices, self.observation_space = kept_entries(env.observation_space, indices)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Slice the kept entries (a copy, so callers may keep it)."""
        return observation[self.indices]


class UnitMap:
    """The linear map of [-1, 1]^n onto a Box's [low, high], computed in the Box's dtype.

    ``__call__`` clips the result to the bounds (what :class:`UnitActions` sends). ``unclipped``
    and ``floats`` are the fast paths of the fused envs. They skip that clip, for envs that clip
    their actions to the same bounds (or tighter) themselves, so the action acted on is the same.
    For a symmetric box (mid 0) they also skip the ``+ mid``, whose only effect is to turn an
    input -0.0 into +0.0: the same value, which Pendulum and the point robots only multiply or
    add to terms that are never -0.0 on a reachable state, so their outputs are the same.
    ``floats`` gives the values of ``unclipped(a).tolist()`` without a numpy ufunc (float32 boxes
    only): a float32 product or sum is the float64 one rounded to float32 (``array("f")``), exactly.
    For a symmetric box ``unclipped`` is ``np.multiply`` itself, partially applied (no Python frame:
    it is the hot path of Pendulum, whose whole step is about 30 microseconds).
    """

    def __init__(self, box: spaces.Box) -> None:
        assert isinstance(box, spaces.Box) and np.all(np.isfinite(box.low)) and np.all(np.isfinite(box.high)), box
        self.dtype = box.dtype
        self.low, self.high = box.low.copy(), box.high.copy()
        self.mid = ((box.high.astype(np.float64) + box.low) / 2.0).astype(box.dtype)
        self.half = ((box.high.astype(np.float64) - box.low) / 2.0).astype(box.dtype)
        self.space = spaces.Box(-1.0, 1.0, shape=box.shape, dtype=np.float32)
        self._half_floats: list[float] = self.half.ravel().tolist()
        #: None for a symmetric box
        self._mid_floats: list[float] | None = self.mid.ravel().tolist() if np.any(self.mid != 0) else None
        #: ``half * action + mid`` in the Box's dtype, a fresh array (no add for a symmetric box);
        #: ``np.multiply(..., dtype, casting="unsafe")`` casts as ``np.asarray(action, dtype)`` does
        self.unclipped: Callable[[Any], np.ndarray] = (
            partial(np.multiply, self.half, dtype=self.dtype, casting="unsafe")  # half * a == a * half
            if self._mid_floats is None
            else self._shifted
        )

    def __call__(self, action: Any) -> np.ndarray:
        """[-1, 1] -> [low, high]; out-of-range inputs land on the bounds."""
        native = self._shifted(action)
        return native.clip(self.low, self.high, out=native)

    def _shifted(self, action: Any) -> np.ndarray:
        # an in-place add is slower here
        return np.multiply(action, self.half, dtype=self.dtype, casting="unsafe") + self.mid

    def floats(self, action: Any) -> array:
        """:attr:`unclipped` as an ``array("f")`` (items are Python floats), for a float32 Box."""
        if self.dtype != np.float32:
            raise TypeError(f"floats() needs a float32 Box, not {self.dtype}")
        scaled = array("f", map(mul, np.asarray(action, dtype=np.float32).tolist(), self._half_floats))
        return scaled if self._mid_floats is None else array("f", map(add, scaled, self._mid_floats))


def needs_unit_map(space: spaces.Space) -> bool:
    """Whether ``space`` is a Box other than float32 [-1, 1]^n (a Discrete space needs none)."""
    if not isinstance(space, spaces.Box):
        return False
    return not (np.all(space.low == -1.0) and np.all(space.high == 1.0) and space.dtype == np.float32)


class UnitActions(gym.ActionWrapper):
    """Expose a Box action space as [-1, 1]^n: map linearly onto the env's bounds, clipped to them."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._map = UnitMap(env.action_space)
        self.action_space = self._map.space

    def action(self, action: np.ndarray) -> np.ndarray:
        """[-1, 1] -> [low, high]; out-of-range inputs land on the bounds."""
        return self._map(action)


def unit_actions(env: gym.Env) -> gym.Env:
    """Wrap ``env`` in :class:`UnitActions` unless its actions already are float32 [-1, 1] (or discrete)."""
    return UnitActions(env) if needs_unit_map(env.action_space) else env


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
    appended as the LAST observation entry; on every step ``info["inner_done"]`` (:data:`INNER_DONE_KEY`)
    tells whether that step ended an inner episode (what the history input ``d`` reads). The trial terminates
    when the last inner episode terminates and is truncated when it hits ``horizon``.

    One layer does the whole trial, so a step costs one wrapper call and one concatenation:
    ``unit_actions=True`` exposes Box actions in [-1, 1] (as :class:`UnitActions`) and
    ``oracle=True`` puts the task vector before the done bit (as :class:`AppendTask`).
    Subclasses may replace the three hooks ``_inner_step``, ``_inner_reset`` and ``_observe``.
    """

    def __init__(self, env: gym.Env, horizon: int, k: int, *, unit_actions: bool = False, oracle: bool = False) -> None:
        super().__init__(env)
        if horizon < 1 or k < 1:
            raise ValueError("horizon and k must be positive")
        self.horizon, self.k = int(horizon), int(k)
        self._unit = UnitMap(env.action_space) if unit_actions and needs_unit_map(env.action_space) else None
        if self._unit is not None:
            self.action_space = self._unit.space
        box = env.observation_space
        # self first: a subclass may own the task (zoo_envs.mujoco_meta.VelocityTrial)
        self._task_vector = self.get_wrapper_attr("task_vector") if oracle else None
        if oracle:
            box = _append_box(box, *self.get_wrapper_attr("task_bounds")())
        self._dtype = box.dtype
        self._bits = (np.zeros(1, box.dtype), np.ones(1, box.dtype))
        self.observation_space = _append_box(box, np.zeros(1), np.ones(1)) if k > 1 else box
        self._t = 0
        self._episode = 0

    # -- hooks -------------------------------------------------------------------------------------
    def _inner_step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict]:
        """One step of the wrapped env (``action`` in the exposed space)."""
        return self.env.step(action if self._unit is None else self._unit(action))

    def _inner_reset(self, seed: int | None, options: dict[str, Any] | None) -> tuple[Any, dict]:
        """Reset the wrapped env."""
        return self.env.reset(seed=seed, options=options)

    def _observe(self, observation: Any, done: bool | None) -> np.ndarray:
        """The inner observation, the task (oracle) and, for k > 1, the done bit (none if ``done`` is None)."""
        bit = done is not None and self.k > 1
        if self._task_vector is not None:
            if bit:
                return np.concatenate((observation, self._task_vector(), self._bits[done]), dtype=self._dtype)
            return np.concatenate((observation, self._task_vector()), dtype=self._dtype)
        return np.concatenate((observation, self._bits[done]), dtype=self._dtype) if bit else observation

    # -- gymnasium API -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start a new trial (new task, inner episode 0)."""
        self._t, self._episode = 0, 0
        obs, info = self._inner_reset(seed, options)
        info[INNER_DONE_KEY], info["inner_episode"] = False, 0
        return self._observe(obs, False), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        """Step the inner env; at an inner episode's end reset it on the same task."""
        obs, reward, terminated, truncated, info = self._inner_step(action)
        self._t += 1
        inner_done = bool(terminated or truncated or self._t >= self.horizon)
        info[INNER_DONE_KEY], info["inner_episode"] = inner_done, self._episode
        if not inner_done:
            return self._observe(obs, False), reward, False, False, info
        if self._episode + 1 >= self.k:
            return self._observe(obs, True), reward, bool(terminated), not terminated, info
        # Inner boundary: the agent sees the first observation of the next inner episode with
        # the done bit set; the last observation of the finished one (no bit) goes to info.
        info["inner_terminal_observation"] = self._observe(obs, None)
        self._episode += 1
        self._t = 0
        obs, reset_info = self._inner_reset(None, {"keep_task": True})
        info.update({f"reset_{key}": value for key, value in reset_info.items()})
        return self._observe(obs, True), reward, False, False, info
