"""Point-robot meta-RL tasks with no simulator: Semi-Circle and Wind (off-policy variBAD's benchmark).

The robot moves by its action (native box [-0.1, 0.1]^2, exposed as [-1, 1]^2) and is paid 1
on every step that ends within ``goal_radius`` of the goal, else 0.
- Semi-Circle: the hidden goal lies on the unit upper semicircle (angle ~ U[0, pi]); the start
  is U([-1.5, 1.5] x [-0.5, 1.5]); 80 train / 20 eval tasks; 2 episodes of 60 steps per task.
- Wind: the goal is fixed at (0, 1), the start at (0, 0); a hidden wind ~ U[-0.08, 0.08]^2 is
  added to every step; 40 train / 20 eval tasks; 1 episode of 75 steps per task.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from zoo_envs.tasks import HasTask, TaskSource, keep_task
from zoo_envs.wrappers import MultiEpisodeTask

MAX_STEP = 0.1
#: a 2-D point as Python floats
XY = tuple[float, float]


class PointRobotEnv(HasTask, gym.Env):
    """2-D point robot, sparse goal reward; subclasses define the task (goal or wind) and the start.

    Native actions (the box [-0.1, 0.1]^2). The dynamics are :meth:`move`, on Python floats (the
    numpy version of this step cost about twice as much); :class:`PointTrial` drives the same
    :meth:`move` with unit actions. ``_pos`` (read as a copy, set as a whole) and ``_task`` may be
    set directly (tests do).
    """

    metadata = {"render_modes": []}
    goal_radius: float = 0.2
    #: (low, high) of the task vector
    TASK_BOUNDS: tuple[tuple[float, float], tuple[float, float]]
    #: the current task vector as Python floats
    task_floats: tuple[float, ...]

    def __init__(self, tasks: TaskSource) -> None:
        self.tasks = tasks
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-MAX_STEP, MAX_STEP, shape=(2,), dtype=np.float32)
        #: current position
        self.xy: XY = (0.0, 0.0)
        self._init_task(*self.TASK_BOUNDS)

    # -- what subclasses vary ------------------------------------------------------------------
    def goal(self, task: tuple[float, ...]) -> XY:
        """Goal position of ``task``."""
        raise NotImplementedError

    def drift(self, task: tuple[float, ...]) -> XY:
        """Displacement that ``task`` adds to every step besides the action."""
        return (0.0, 0.0)

    def start(self) -> XY:
        """Start position of an episode."""
        raise NotImplementedError

    # -- state: numpy views of the float state ---------------------------------------------------
    @property
    def _pos(self) -> np.ndarray:
        return np.array(self.xy)

    @_pos.setter
    def _pos(self, value: Any) -> None:
        x, y = np.asarray(value, dtype=np.float64).tolist()
        self.xy = (x, y)

    @property
    def _task(self) -> np.ndarray:
        return self._task_array

    @_task.setter
    def _task(self, value: np.ndarray) -> None:
        self._task_array = value
        self.task_floats = tuple(np.asarray(value, dtype=np.float64).tolist())
        self._goal, self._drift = self.goal(self.task_floats), self.drift(self.task_floats)

    # -- dynamics ------------------------------------------------------------------------------------
    def move(self, dx: float, dy: float) -> tuple[float, float, float, float]:
        """Move by ``clip(d, -MAX_STEP, MAX_STEP) + drift``: (x, y, reward, distance to the goal).

        Reward 1 within ``goal_radius`` of the goal, else 0. Clipping as ``np.clip`` (NaN stays NaN).
        """
        dx = -MAX_STEP if dx < -MAX_STEP else MAX_STEP if dx > MAX_STEP else dx
        dy = -MAX_STEP if dy < -MAX_STEP else MAX_STEP if dy > MAX_STEP else dy
        (x, y), (wx, wy), (gx, gy) = self.xy, self._drift, self._goal
        x, y = x + dx + wx, y + dy + wy
        self.xy = (x, y)
        distance = math.hypot(x - gx, y - gy)
        return x, y, float(distance <= self.goal_radius), distance

    # -- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """New episode; a new task unless ``options={"keep_task": True}``."""
        super().reset(seed=seed)
        if not keep_task(options):
            self._task = self.tasks.pick(self.np_random, options)
        self.xy = self.start()
        return np.array(self.xy, dtype=np.float32), {"task": self._task.copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One :meth:`move` by a native action."""
        x, y, reward, distance = self.move(*np.asarray(action, dtype=np.float64).tolist())
        return np.array((x, y), dtype=np.float32), reward, False, False, {"distance": distance}


class PointTrial(MultiEpisodeTask):
    """The point robots' meta-RL trial: :class:`MultiEpisodeTask` with unit actions, fused.

    The same trial (observations, rewards, infos, seeding) as
    ``MultiEpisodeTask(env, horizon, k, unit_actions=True, oracle=oracle)`` over the env's own
    ``step`` (tests pin it), but each step is one :meth:`PointRobotEnv.move` on Python floats and
    one observation array: no numpy ufunc for the action, no concatenation.
    """

    env: PointRobotEnv

    def __init__(self, env: PointRobotEnv, horizon: int, k: int, oracle: bool = False) -> None:
        super().__init__(env, horizon, k, unit_actions=True, oracle=oracle)
        assert self._unit is not None
        self._floats = self._unit.floats  # unclipped: move() clips to the (tighter) float64 bounds
        self._oracle = oracle
        self._bit_floats = ((0.0,), (1.0,)) if self.k > 1 else ((), ())

    def _inner_step(self, action: Any) -> tuple[XY, float, bool, bool, dict]:
        """One move by a unit action; the position as floats."""
        x, y, reward, distance = self.env.move(*self._floats(action))
        return (x, y), reward, False, False, {"distance": distance}

    def _inner_reset(self, seed: int | None, options: dict[str, Any] | None) -> tuple[XY, dict]:
        """Reset the env; the start position as floats."""
        _, info = self.env.reset(seed=seed, options=options)
        return self.env.xy, info

    def _observe(self, observation: XY, done: bool | None) -> np.ndarray:
        """(x, y), the task (oracle), the done bit (k > 1, ``done`` not None): one float32 array."""
        values = observation + self.env.task_floats if self._oracle else observation
        return np.array(values if done is None else values + self._bit_floats[done], dtype=np.float32)


def _semicircle_goals(rng: np.random.Generator, n: int) -> np.ndarray:
    angles = rng.uniform(0.0, np.pi, size=n)
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _winds(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-0.08, 0.08, size=(n, 2))


class SemiCircleEnv(PointRobotEnv):
    """Semi-Circle: the task is the goal position on the unit upper semicircle."""

    goal_radius = 0.2
    TASK_BOUNDS = ((-1.0, 0.0), (1.0, 1.0))

    def goal(self, task: tuple[float, ...]) -> XY:
        return task[0], task[1]

    def start(self) -> XY:
        return float(self.np_random.uniform(-1.5, 1.5)), float(self.np_random.uniform(-0.5, 1.5))


class WindEnv(PointRobotEnv):
    """Wind: the task is a constant wind; the goal (0, 1) and the start (0, 0) are fixed."""

    goal_radius = 0.03
    GOAL: XY = (0.0, 1.0)
    TASK_BOUNDS = ((-0.08, -0.08), (0.08, 0.08))

    def goal(self, task: tuple[float, ...]) -> XY:
        return self.GOAL

    def drift(self, task: tuple[float, ...]) -> XY:
        return task[0], task[1]

    def start(self) -> XY:
        return (0.0, 0.0)


#: name -> (class, task draw, n_train, n_eval, horizon, episodes per task)
POINT_TASKS = {
    "SemiCircle": (SemiCircleEnv, _semicircle_goals, 80, 20, 60, 2),
    "Wind": (WindEnv, _winds, 40, 20, 75, 1),
}


def make_point(
    name: str,
    oracle: bool = False,
    split: str = "train",
    task_seed: int = 0,
    render_mode: str | None = None,
) -> gym.Env:
    """Semi-Circle or Wind trial env (``oracle`` appends the task; ``split`` picks train/eval tasks)."""
    if render_mode is not None:
        raise ValueError(f"{name} has no renderer")
    cls, draw, n_train, n_eval, horizon, k = POINT_TASKS[name]
    return PointTrial(cls(TaskSource(draw, n_train, n_eval, split=split, task_seed=task_seed)), horizon, k, oracle)
