"""Meta-RL locomotion on gymnasium's MuJoCo v5 robots: Cheetah-Vel, Cheetah-Dir, Ant-Dir, Humanoid-Dir.

The task only changes the reward: ``w * g(v, task) + costs`` where ``v`` is the robot's planar
velocity reported by the v5 env, ``costs`` are the v5 env's own control / contact / survival
terms (``info["reward_ctrl"]`` etc., weights as in the reference: HalfCheetah control 0.05,
Ant 0.5 / 5e-4 / +1, Humanoid 0.1 / 5e-7 / +5) and ``g`` is
- Cheetah-Vel: ``-|v_x - v*|``, target speed v* ~ U[0, 3], 100 train / 20 eval tasks;
- Cheetah-Dir: ``d * v_x``, d in {-1, +1} drawn per task;
- Ant-Dir, Humanoid-Dir: ``(v_x, v_y) . (cos a, sin a)``; Ant: a in {-1, +1} rad as the reference
  code did (``direction_mode="forward_backward"``: a in {0, pi}, as the paper's text says);
  Humanoid: a ~ U[0, 2 pi); Humanoid's forward weight w is 1.25 (the reference's 0.25 / timestep).
Each task is 2 episodes of 200 steps.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np

from zoo_envs._deps import require
from zoo_envs.tasks import Draw, HasTask, TaskSource, keep_task, strip_task_options
from zoo_envs.wrappers import MultiEpisodeTask

HORIZON, EPISODES_PER_TASK = 200, 2
#: the one MuJoCo warning silenced: gymnasium's own half_cheetah.xml sets the compiler attribute that MuJoCo deprecates
SETTOTALMASS_WARNING = "compiler attribute 'settotalmass' is deprecated"


class VelocityTrial(HasTask, MultiEpisodeTask):
    """Meta-RL trial on a v5 locomotion env with a task-conditioned velocity reward, in one layer.

    ``mode="speed"``: g = -|v_x - task[0]|; ``mode="direction"``: g = (v_x, v_y)[:dim] . task.
    A task is drawn from ``tasks`` at every outer reset (a new trial), kept on the inner resets;
    ``info["base_reward"]`` is the v5 env's own reward, ``info["task"]`` the task. The trial
    itself (k inner episodes, unit actions, task and done bit in the observation) is
    :class:`~zoo_envs.wrappers.MultiEpisodeTask`'s; this class supplies its inner step and reset.
    """

    def __init__(
        self,
        env: gym.Env,
        tasks: TaskSource,
        mode: str,
        bounds: tuple[np.ndarray, np.ndarray],
        forward_weight: float = 1.0,
        *,
        horizon: int = HORIZON,
        k: int = EPISODES_PER_TASK,
        oracle: bool = False,
    ) -> None:
        if mode not in ("speed", "direction"):
            raise ValueError(mode)
        self.tasks, self.mode, self.forward_weight = tasks, mode, float(forward_weight)
        self._speed = mode == "speed"
        self._init_task(*bounds)  # before the trial's init, which reads the task bounds (oracle)
        self._weights: tuple[float, ...] = tuple(self._task)
        super().__init__(env, horizon, k, unit_actions=True, oracle=oracle)

    def task_reward(self, vx: float, vy: float, info: dict[str, Any]) -> float:
        """Reward of a step with planar velocity (vx, vy) and the v5 env's cost terms in ``info``.

        On Python floats: the v5 terms are numpy float32 / float64 scalars, whose mixed arithmetic
        costs microseconds a step; converted first, every sum and product is the same IEEE one.
        """
        w = self._weights
        vx = float(vx)
        if self._speed:
            progress = -abs(vx - w[0])
        else:
            progress = vx * w[0] + (float(vy) * w[1] if len(w) > 1 else 0.0)
        get = info.get
        costs = float(get("reward_ctrl", 0.0)) + float(get("reward_contact", 0.0)) + float(get("reward_survive", 0.0))
        return self.forward_weight * progress + costs

    def _inner_reset(self, seed: int | None, options: dict[str, Any] | None) -> tuple[Any, dict]:
        """Reset the robot; draw a new task unless asked to keep it."""
        obs, info = self.env.reset(seed=seed, options=strip_task_options(options))
        if not keep_task(options):
            self._task = self.tasks.pick(self.np_random, options)
            self._weights = tuple(float(x) for x in self._task)
        info["task"] = self._task.copy()  # a fresh object per info, as gymnasium asks
        return obs, info

    def _inner_step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        """Step the robot and recompute the reward for the current task."""
        native = action if self._unit is None else self._unit(action)
        obs, base_reward, terminated, truncated, info = self.env.step(native)
        reward = self.task_reward(info["x_velocity"], info.get("y_velocity", 0.0), info)
        info["base_reward"], info["task"] = base_reward, self._task.copy()
        return obs, reward, terminated, truncated, info


def _speeds(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(0.0, 3.0, size=(n, 1))


def _signs(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.choice([-1.0, 1.0], size=(n, 1))


def _unit_vectors(angles: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _ant_directions(mode: str) -> Draw:
    choices = {"reference": (-1.0, 1.0), "forward_backward": (0.0, np.pi)}
    if mode not in choices:
        raise ValueError(f"direction_mode must be one of {sorted(choices)}, got {mode!r}")
    return lambda rng, n: _unit_vectors(rng.choice(choices[mode], size=n))


def _circle_directions(rng: np.random.Generator, n: int) -> np.ndarray:
    return _unit_vectors(rng.uniform(0.0, 2.0 * np.pi, size=n))


@contextlib.contextmanager
def _settotalmass_warning_silenced(mujoco: Any) -> Iterator[None]:
    """Drop MuJoCo's :data:`SETTOTALMASS_WARNING` meanwhile; every other MuJoCo warning is printed as usual."""
    get, set_ = getattr(mujoco, "get_mju_user_warning", None), getattr(mujoco, "set_mju_user_warning", None)
    if get is None or set_ is None:
        yield
        return
    previous = get()

    def warning(message: str) -> None:
        if SETTOTALMASS_WARNING in message:
            return
        if previous is not None:
            previous(message)
        else:  # as MuJoCo's own handler
            print(f"WARNING: {message}\n", file=sys.stderr, flush=True)

    set_(warning)
    try:
        yield
    finally:
        set_(previous)


def _half_cheetah(render_mode: str | None) -> gym.Env:
    """Gymnasium's HalfCheetah v5 with the paper's control cost weight (and without MuJoCo's warning on its model)."""
    cls = _v5_class("HalfCheetah")
    with _settotalmass_warning_silenced(require("mujoco")):
        return cls(ctrl_cost_weight=0.05, render_mode=render_mode)


def _v5_class(robot: str) -> type[gym.Env]:
    """Import gymnasium's MuJoCo v5 class lazily (clear error when mujoco is missing)."""
    require("mujoco")
    module = {"HalfCheetah": "half_cheetah_v5", "Ant": "ant_v5", "Humanoid": "humanoid_v5"}[robot]
    return getattr(require(f"gymnasium.envs.mujoco.{module}"), f"{robot}Env")


def make_meta_mujoco(
    name: str,
    oracle: bool = False,
    split: str = "train",
    task_seed: int = 0,
    direction_mode: str = "reference",
    render_mode: str | None = None,
) -> gym.Env:
    """One of ``CheetahVel``, ``CheetahDir``, ``AntDir``, ``HumanoidDir`` as a 2 x 200-step trial env."""
    unit_box = (-np.ones(2), np.ones(2))
    trial = {"oracle": oracle, "horizon": HORIZON, "k": EPISODES_PER_TASK}
    if name == "CheetahVel":
        robot = _half_cheetah(render_mode)
        tasks = TaskSource(_speeds, 100, 20, split, task_seed)
        return VelocityTrial(robot, tasks, "speed", (np.zeros(1), np.full(1, 3.0)), **trial)
    if name == "CheetahDir":
        robot = _half_cheetah(render_mode)
        return VelocityTrial(robot, TaskSource(_signs), "direction", (-np.ones(1), np.ones(1)), **trial)
    if name == "AntDir":
        robot = _v5_class("Ant")(render_mode=render_mode)
        return VelocityTrial(robot, TaskSource(_ant_directions(direction_mode)), "direction", unit_box, **trial)
    if name == "HumanoidDir":
        robot = _v5_class("Humanoid")(render_mode=render_mode)
        tasks = TaskSource(_circle_directions)
        return VelocityTrial(robot, tasks, "direction", unit_box, forward_weight=1.25, **trial)
    raise ValueError(f"unknown meta-RL MuJoCo task {name!r}")
