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
from zoo_envs.wrappers import meta_trial

MAX_STEP = 0.1


class PointRobotEnv(HasTask, gym.Env):
    """2-D point robot, sparse goal reward; subclasses define the task (goal or wind) and the start."""

    metadata = {"render_modes": []}
    goal_radius: float = 0.2
    #: (low, high) of the task vector
    TASK_BOUNDS: tuple[tuple[float, float], tuple[float, float]]

    def __init__(self, tasks: TaskSource) -> None:
        self.tasks = tasks
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-MAX_STEP, MAX_STEP, shape=(2,), dtype=np.float32)
        self._init_task(*self.TASK_BOUNDS)
        self._pos = np.zeros(2)

    # -- what subclasses vary ------------------------------------------------------------------
    def goal(self) -> np.ndarray:
        """Goal position of the current task."""
        raise NotImplementedError

    def drift(self) -> np.ndarray:
        """Displacement added to every step besides the action."""
        return np.zeros(2)

    def start(self) -> np.ndarray:
        """Start position of an episode."""
        raise NotImplementedError

    # -- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """New episode; a new task unless ``options={"keep_task": True}``."""
        super().reset(seed=seed)
        if not keep_task(options):
            self._task = self.tasks.pick(self.np_random, options)
        self._pos = self.start()
        return self._pos.astype(np.float32), {"task": self._task.copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move by ``clip(action) + drift``; reward 1 within ``goal_radius`` of the goal."""
        move = np.minimum(np.maximum(np.asarray(action, dtype=np.float64), -MAX_STEP), MAX_STEP)
        self._pos = self._pos + move + self.drift()
        goal = self.goal()
        distance = math.hypot(self._pos[0] - goal[0], self._pos[1] - goal[1])
        reward = float(distance <= self.goal_radius)
        return self._pos.astype(np.float32), reward, False, False, {"distance": distance}


def _semicircle_goals(rng: np.random.Generator, n: int) -> np.ndarray:
    angles = rng.uniform(0.0, np.pi, size=n)
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _winds(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-0.08, 0.08, size=(n, 2))


class SemiCircleEnv(PointRobotEnv):
    """Semi-Circle: the task is the goal position on the unit upper semicircle."""

    goal_radius = 0.2
    TASK_BOUNDS = ((-1.0, 0.0), (1.0, 1.0))

    def goal(self) -> np.ndarray:
        return self._task

    def start(self) -> np.ndarray:
        return np.array([self.np_random.uniform(-1.5, 1.5), self.np_random.uniform(-0.5, 1.5)])


class WindEnv(PointRobotEnv):
    """Wind: the task is a constant wind; the goal (0, 1) and the start (0, 0) are fixed."""

    goal_radius = 0.03
    GOAL = np.array([0.0, 1.0])
    TASK_BOUNDS = ((-0.08, -0.08), (0.08, 0.08))

    def goal(self) -> np.ndarray:
        return self.GOAL

    def drift(self) -> np.ndarray:
        return self._task

    def start(self) -> np.ndarray:
        return np.zeros(2)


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
    return meta_trial(cls(TaskSource(draw, n_train, n_eval, split=split, task_seed=task_seed)), oracle, horizon, k)
