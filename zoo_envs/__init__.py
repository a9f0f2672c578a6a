"""The paper's benchmark environments, registered with gymnasium on ``import zoo_envs``.

Registration only records string entry points: importing this package imports neither torch,
Stable-Baselines3, PyBullet nor MuJoCo; a simulator is imported when one of its envs is made.
See ``docs/environments.md`` for the table of ids.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

__all__ = ["ENV_IDS", "FAMILY_OF", "ORACLE_OF"]

#: every id this package registers, in registration order
ENV_IDS: list[str] = []
#: env id -> id of its oracle variant (hidden state / task parameters observed)
ORACLE_OF: dict[str, str] = {}
#: env id -> benchmark family: "pomdp", "meta", "robust", "generalize" or "credit"
FAMILY_OF: dict[str, str] = {}


def _register(
    env_id: str,
    family: str,
    entry_point: str,
    max_episode_steps: int | None,
    oracle_id: str | None = None,
    /,
    **kwargs: Any,
) -> None:
    """Register ``env_id`` (with env ``kwargs``) once; re-imports and reloads are harmless.

    ``max_episode_steps=None`` adds no ``TimeLimit`` (for envs that end their own episodes).
    """
    if env_id not in registry:
        register(id=env_id, entry_point=entry_point, max_episode_steps=max_episode_steps, kwargs=kwargs)
    if env_id not in ENV_IDS:
        ENV_IDS.append(env_id)
    FAMILY_OF[env_id] = family
    if oracle_id is not None:
        ORACLE_OF[env_id] = oracle_id


def _with_oracle(name: str, family: str, entry_point: str, horizon: int, /, **kwargs: Any) -> None:
    """Register ``{name}-v0`` and its oracle ``{name}Oracle-v0`` (the same kwargs plus ``oracle=True``)."""
    _register(f"{name}Oracle-v0", family, entry_point, horizon, None, oracle=True, **kwargs)
    _register(f"{name}-v0", family, entry_point, horizon, f"{name}Oracle-v0", **kwargs)


# "Standard" POMDPs: occlusion of classic control and PyBullet locomotion; the oracle is the full
# observation. Horizons: 1000, Pendulum 200, CartPole 200 (the reference wrapped CartPole-v0).
_POMDP_HORIZON = {"Pendulum": 200, "CartPole": 200, "Hopper": 1000, "Walker": 1000, "Ant": 1000, "Cheetah": 1000}
for _robot, _horizon in _POMDP_HORIZON.items():
    _register(f"{_robot}Oracle-v0", "pomdp", "zoo_envs.pomdp:make_pomdp", _horizon, None, robot=_robot, kept=None)
    for _kept in ("P", "V"):
        _register(
            f"{_robot}{_kept}-v0", "pomdp", "zoo_envs.pomdp:make_pomdp", _horizon, f"{_robot}Oracle-v0",
            robot=_robot, kept=_kept,
        )  # fmt: skip

# Meta-RL: one gymnasium episode = one task = k inner episodes (horizon x k).
_META = {
    "SemiCircle": ("zoo_envs.point:make_point", 60 * 2),
    "Wind": ("zoo_envs.point:make_point", 75 * 1),
    "CheetahVel": ("zoo_envs.mujoco_meta:make_meta_mujoco", 200 * 2),
    "CheetahDir": ("zoo_envs.mujoco_meta:make_meta_mujoco", 200 * 2),
    "AntDir": ("zoo_envs.mujoco_meta:make_meta_mujoco", 200 * 2),
    "HumanoidDir": ("zoo_envs.mujoco_meta:make_meta_mujoco", 200 * 2),
}
for _name, (_entry, _horizon) in _META.items():
    _with_oracle(_name, "meta", _entry, _horizon, name=_name)

# Robust RL: density and friction resampled every episode (MRPO's ranges), horizon 1000.
for _robot in ("Hopper", "Walker", "Cheetah"):
    _with_oracle(f"{_robot}Robust", "robust", "zoo_envs.bullet:make_robust", 1000, robot=_robot)

# Generalization: density, friction and power from SunBlaze's D (default), R (interpolation) or
# E (extrapolation) ranges, horizon 1000, success = torso x >= 20 once (info["is_success"]).
for _robot in ("Hopper", "Cheetah"):
    for _range in ("D", "R", "E"):
        _with_oracle(
            f"{_robot}Generalize{_range}", "generalize", "zoo_envs.bullet:make_generalize", 1000,
            robot=_robot, param_range=_range,
        )  # fmt: skip

# Temporal credit assignment: no simulator, discrete actions, no oracle. Each env terminates its
# own episode at a fixed length (Delayed-Catch 7 x runs = 280 steps, Key-to-Door 15 + 60 + 10 = 85
# at most), so no TimeLimit is added: size kwargs (``gym.make("DelayedCatch-v0", runs=5)``) may
# change the length without a time limit cutting it short.
_register("DelayedCatch-v0", "credit", "zoo_envs.credit:DelayedCatchEnv", None, None, runs=40)
_register(
    "KeyToDoor-v0", "credit", "zoo_envs.credit:KeyToDoorEnv", None, None,
    key_steps=15, distractor_steps=60, door_steps=10,
)  # fmt: skip
