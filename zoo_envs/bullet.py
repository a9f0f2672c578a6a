"""PyBullet locomotion: the base robots, and the robust-RL / generalization dynamics randomization.

Findings on the installed pybullet-envs-gymnasium (checked in tests): the robot's MJCF is loaded
once, at the first reset; later resets call ``restoreState`` (joint and base states only) and
re-randomise joint positions, so link masses, inertias and frictions set through
``changeDynamics`` persist until changed again. :class:`BulletDynamics` therefore writes the
sampled parameters at every reset, right after the robot's own reset, and never during an episode.
Parameter mapping (SunBlaze on Roboschool -> PyBullet):
- density: every link's mass and inertia scaled by density / 1000 (the MJCF default density);
- friction: every link's lateral friction (the MJCF default 0.8 is SunBlaze's D value);
- power: ``robot.power`` (Hopper 0.75, HalfCheetah 0.90 by default), the torque scale.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import threading
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np

from zoo_envs._deps import require
from zoo_envs.tasks import HasTask, ParamSpace, TaskSource, strip_task_options
from zoo_envs.wrappers import AppendTask

#: robot -> class name in pybullet_envs_gymnasium.gym_locomotion_envs
BULLET_CLASSES = {
    "Hopper": "HopperBulletEnv",
    "Walker": "Walker2DBulletEnv",
    "Ant": "AntBulletEnv",
    "Cheetah": "HalfCheetahBulletEnv",
}
DEFAULT_DENSITY = 1000.0
#: success in the generalization benchmark: the torso reaches this x at least once
SUCCESS_X = 20.0


def make_bullet(robot: str, render_mode: str | None = None) -> gym.Env:
    """The unwrapped PyBullet env of ``robot`` (no time limit: the registry adds it), reset once.

    Why the warm-up reset: the upstream env adds the floor to ``robot.parts`` only at the end of
    its first reset, and the mean x-y of the parts enters the walking potential, so the first
    step of a fresh env's first episode was paid differently (about 0.1) from every later first
    step. After one reset every episode, the user's first included, starts the same way, and a
    seeded reset reproduces an episode whatever ran before it.
    """
    module = require("pybullet_envs_gymnasium.gym_locomotion_envs")
    env = getattr(module, BULLET_CLASSES[robot])(render_mode=render_mode)
    with _c_stdout_silenced():  # the first reset connects to the physics server, which prints "argv[0]=" lines
        env.reset()
    return env


@contextlib.contextmanager
def _c_stdout_silenced() -> Iterator[None]:
    """Send what C code prints to the process's standard output (file descriptor 1) to /dev/null meanwhile.

    Done only where it is safe: in the main thread (no other Python thread is expected to print in
    that moment), with a real file descriptor 1 and the C library's ``fflush`` at hand (so that
    buffered C output is flushed while the descriptor still points at /dev/null); elsewhere the
    output is left as it is.
    """
    try:
        fd = sys.__stdout__.fileno() if sys.__stdout__ is not None else -1
        libc = ctypes.CDLL(None)
    except (OSError, ValueError, AttributeError):
        fd = -1
    if fd != 1 or threading.current_thread() is not threading.main_thread():
        yield
        return
    sys.__stdout__.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


class BulletDynamics(HasTask, gym.Wrapper):
    """Draw density / friction / power at every reset and hold them for the whole episode.

    ``params`` names a subset of ("density", "friction", "power") with their ranges; parameters
    it does not name keep the robot's defaults. ``info["dynamics"]`` reports the values in use.
    """

    PARAMS = ("density", "friction", "power")

    def __init__(self, env: gym.Env, params: ParamSpace, bounds: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        super().__init__(env)
        unknown = set(params.names) - set(self.PARAMS)
        if unknown:
            raise ValueError(f"unknown dynamics parameters {sorted(unknown)}")
        self.params = params
        self.tasks = TaskSource(params.draw)
        self._init_task(*(bounds if bounds is not None else params.bounds()))
        self._named: dict[str, float] = {}
        self._defaults: dict[tuple[int, int], tuple[float, float, tuple[float, ...]]] | None = None
        self._default_power: float | None = None

    def _apply(self, values: dict[str, float]) -> None:
        base = self.env.unwrapped
        p = base._p
        if self._defaults is None:  # first reset: the MJCF has just been loaded, untouched
            self._defaults = {}
            for body in base.robot.objects:
                for link in range(-1, p.getNumJoints(body)):
                    mass, friction, inertia = p.getDynamicsInfo(body, link)[:3]
                    self._defaults[(body, link)] = (mass, friction, tuple(inertia))
            self._default_power = float(base.robot.power)
        scale = values.get("density", DEFAULT_DENSITY) / DEFAULT_DENSITY
        for (body, link), (mass, friction, inertia) in self._defaults.items():
            if mass <= 0.0:  # massless helper links (planar sliders) carry no geometry
                continue
            p.changeDynamics(
                body,
                link,
                mass=mass * scale,
                localInertiaDiagonal=[scale * i for i in inertia],
                lateralFriction=values.get("friction", friction),
            )
        base.robot.power = values.get("power", self._default_power)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Reset the robot, then draw (or take ``options["task"]``) and apply new dynamics."""
        obs, info = self.env.reset(seed=seed, options=strip_task_options(options))
        self._task = self.tasks.pick(self.np_random, options)
        self._named = dict(zip(self.params.names, map(float, self._task)))
        self._apply(self._named)
        info["dynamics"] = dict(self._named)
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Step with the episode's dynamics unchanged."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["dynamics"] = dict(self._named)  # a fresh dict per info, as gymnasium asks
        return obs, reward, terminated, truncated, info


class TorsoSuccess(gym.Wrapper):
    """SunBlaze success: ``info["is_success"]`` becomes True once the torso x reaches ``SUCCESS_X``.

    The flag is sticky within an episode (success = at least once); ``info["torso_x"]`` is the
    current torso x. ``is_success`` is the key SB3's EvalCallback and rl-zoo3 read at episode end.
    """

    def __init__(self, env: gym.Env, target_x: float = SUCCESS_X) -> None:
        super().__init__(env)
        self.target_x = float(target_x)
        self._success = False

    def _torso_x(self) -> float:
        return float(self.env.unwrapped.robot.body_real_xyz[0])  # torso pose, refreshed by every calc_state

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict]:
        """Clear the flag."""
        obs, info = self.env.reset(**kwargs)
        self._success = False
        info["is_success"], info["torso_x"] = False, self._torso_x()
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Update the sticky success flag."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        x = self._torso_x()
        self._success = self._success or x >= self.target_x
        info["is_success"], info["torso_x"] = self._success, x
        return obs, reward, terminated, truncated, info


# -- robust RL (MRPO's ranges) and generalization (SunBlaze's D / R / E) --------------------
ROBUST_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "Hopper": {"density": (750.0, 1250.0), "friction": (0.5, 1.1)},
    "Walker": {"density": (750.0, 1250.0), "friction": (0.2, 2.5)},
    "Cheetah": {"density": (750.0, 1250.0), "friction": (0.2, 2.25)},
}

_DENSITY = {"D": 1000.0, "R": (750.0, 1250.0), "E": ((500.0, 750.0), (1250.0, 1500.0))}
_FRICTION = {"D": 0.8, "R": (0.5, 1.1), "E": ((0.2, 0.5), (1.1, 1.4))}
GENERALIZE_RANGES: dict[str, dict[str, dict[str, Any]]] = {
    robot: {r: {"density": _DENSITY[r], "friction": _FRICTION[r], "power": power[r]} for r in ("D", "R", "E")}
    for robot, power in {
        "Hopper": {"D": 0.75, "R": (0.6, 0.9), "E": ((0.4, 0.6), (0.9, 1.1))},
        "Cheetah": {"D": 0.9, "R": (0.7, 1.1), "E": ((0.5, 0.7), (1.1, 1.3))},
    }.items()
}


def make_robust(robot: str, oracle: bool = False, render_mode: str | None = None) -> gym.Env:
    """``{robot}Robust``: density and friction resampled every episode within MRPO's ranges."""
    env: gym.Env = BulletDynamics(make_bullet(robot, render_mode), ParamSpace(ROBUST_RANGES[robot]))
    return AppendTask(env) if oracle else env


def make_generalize(robot: str, param_range: str = "R", oracle: bool = False, render_mode: str | None = None) -> gym.Env:
    """``{robot}Generalize``: density, friction, power from SunBlaze's ``param_range`` (D, R or E).

    ``info["is_success"]`` says whether the torso has reached x >= 20 in this episode.
    """
    if param_range not in ("D", "R", "E"):
        raise ValueError(f"param_range must be 'D', 'R' or 'E', got {param_range!r}")
    space = ParamSpace(GENERALIZE_RANGES[robot][param_range])
    # One oracle observation space for D, R and E, so a policy trained on one range runs on another.
    every = [ParamSpace(GENERALIZE_RANGES[robot][r]) for r in ("D", "R", "E")]
    hull = ParamSpace({name: sum((s.ranges[name] for s in every), ()) for name in space.names})
    env: gym.Env = TorsoSuccess(BulletDynamics(make_bullet(robot, render_mode), space, bounds=hull.bounds()))
    return AppendTask(env) if oracle else env
