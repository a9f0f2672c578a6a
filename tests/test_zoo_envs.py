"""zoo_envs without simulators: registry, shared wrappers, task sampling, point robots, metrics, evaluation loop.

The PyBullet / MuJoCo checks are in ``test_zoo_envs_sim.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import zoo_envs
from zoo_envs import evaluate, metrics
from zoo_envs._deps import MissingSimulatorError, require
from zoo_envs.point import MAX_STEP, POINT_TASKS, PointTrial, SemiCircleEnv, WindEnv
from zoo_envs.pomdp import OCCLUSION, PendulumPOMDP, UnitPendulum
from zoo_envs.tasks import ParamSpace, TaskSource, as_range, range_contains, sample_range
from zoo_envs.wrappers import KeepIndices, MultiEpisodeTask, UnitActions, UnitMap

ROOT = Path(__file__).resolve().parents[1]
#: the checker's notes on wrapped envs and unbounded boxes are expected here
pytestmark = [
    pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version"),
    pytest.mark.filterwarnings("ignore:.*observation space (minimum|maximum) value is"),
]

ISSUE_IDS = [
    *(f"{r}{k}-v0" for r in ("Hopper", "Walker", "Ant", "Cheetah", "Pendulum", "CartPole") for k in "PV"),
    "SemiCircle-v0", "Wind-v0", "CheetahVel-v0", "CheetahDir-v0", "AntDir-v0", "HumanoidDir-v0",
    "HopperRobust-v0", "WalkerRobust-v0", "CheetahRobust-v0",
    *(f"{r}Generalize{g}-v0" for r in ("Hopper", "Cheetah") for g in "DRE"),
]  # fmt: skip

#: id -> horizon the tables state (meta-RL: horizon x episodes per task)
HORIZONS = {
    **{f"{r}{k}-v0": 1000 for r in ("Hopper", "Walker", "Ant", "Cheetah") for k in "PV"},
    "PendulumP-v0": 200, "PendulumV-v0": 200, "CartPoleP-v0": 200, "CartPoleV-v0": 200,
    "SemiCircle-v0": 120, "Wind-v0": 75, "CheetahVel-v0": 400, "CheetahDir-v0": 400, "AntDir-v0": 400,
    "HumanoidDir-v0": 400, "HopperRobust-v0": 1000, "WalkerRobust-v0": 1000, "CheetahRobust-v0": 1000,
    **{f"{r}Generalize{g}-v0": 1000 for r in ("Hopper", "Cheetah") for g in "DRE"},
}  # fmt: skip

#: ids without an oracle (temporal credit assignment; tested in ``test_credit_envs.py``)
NO_ORACLE_IDS = ["DelayedCatch-v0", "KeyToDoor-v0"]

SIM_FREE = ["PendulumP-v0", "PendulumV-v0", "PendulumOracle-v0", "CartPoleP-v0", "CartPoleV-v0", "CartPoleOracle-v0",
            "SemiCircle-v0", "SemiCircleOracle-v0", "Wind-v0", "WindOracle-v0", *NO_ORACLE_IDS]  # fmt: skip


def rollout(env: gym.Env, seed: int, steps: int) -> tuple[list[np.ndarray], list[float]]:
    """Observations and rewards of ``steps`` seeded random steps (resetting on episode end)."""
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(float(reward))
        if terminated or truncated:
            obs, _ = env.reset()
            observations.append(obs)
    return observations, rewards


# -- registry ----------------------------------------------------------------------------------
def test_registry_has_every_issue_id_with_an_oracle_and_horizon() -> None:
    for env_id in ISSUE_IDS:
        assert env_id in zoo_envs.ENV_IDS
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == HORIZONS[env_id], env_id
        assert isinstance(spec.entry_point, str) and spec.entry_point.startswith("zoo_envs."), env_id
        oracle = zoo_envs.ORACLE_OF[env_id]
        assert oracle in zoo_envs.ENV_IDS and gym.spec(oracle).max_episode_steps == spec.max_episode_steps
        assert zoo_envs.FAMILY_OF[oracle] == zoo_envs.FAMILY_OF[env_id]
    assert set(zoo_envs.ENV_IDS) == set(ISSUE_IDS) | set(zoo_envs.ORACLE_OF.values()) | set(NO_ORACLE_IDS)
    assert not set(NO_ORACLE_IDS) & set(zoo_envs.ORACLE_OF)


def test_import_and_spec_lookup_import_no_heavy_module() -> None:
    code = (
        "import sys, gymnasium as gym, zoo_envs\n"
        "[gym.spec(i) for i in zoo_envs.ENV_IDS]\n"
        "gym.make('PendulumV-v0').reset(seed=0)\n"
        "for i in ('DelayedCatch-v0', 'KeyToDoor-v0'):\n"
        "    env = gym.make(i); env.reset(seed=0); env.step(0)\n"
        "print(sorted(m for m in ('torch', 'stable_baselines3', 'pybullet', 'pybullet_envs_gymnasium', 'mujoco')"
        " if m in sys.modules))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_reimport_is_harmless() -> None:
    import importlib

    before = list(zoo_envs.ENV_IDS)
    importlib.reload(zoo_envs)
    assert zoo_envs.ENV_IDS == before


def test_missing_simulator_error_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(MissingSimulatorError, match=r'pip install "sb3-recurrent-offpolicy\[mujoco\]"'):
        require("mujoco")
    monkeypatch.setitem(sys.modules, "pybullet_envs_gymnasium.gym_locomotion_envs", None)
    with pytest.raises(MissingSimulatorError, match=r"\[bullet\]"):
        gym.make("HopperP-v0")
    with pytest.raises(ImportError):  # a module that is no simulator keeps its own error
        require("zoo_envs_no_such_module")


# -- every simulator-free id: checker, seeds, spaces ----------------------------------------------
@pytest.mark.parametrize("env_id", SIM_FREE)
def test_checker_and_seeding_without_simulator(env_id: str) -> None:
    env = gym.make(env_id)
    check_env(env, skip_render_check=True)
    if isinstance(env.action_space, gym.spaces.Box):
        assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    first = rollout(env, 7, 150)
    again = rollout(gym.make(env_id), 7, 150)
    assert all(np.array_equal(a, b) for a, b in zip(first[0], again[0])) and first[1] == again[1]
    other = rollout(gym.make(env_id), 8, 150)
    assert not all(np.array_equal(a, b) for a, b in zip(first[0], other[0]))


def test_pendulum_occlusion_actions_and_time_limit() -> None:
    full, vel, pos = gym.make("Pendulum-v1"), gym.make("PendulumV-v0"), gym.make("PendulumP-v0")
    obs_f, _ = full.reset(seed=3)
    assert np.array_equal(vel.reset(seed=3)[0], obs_f[[2]]) and np.array_equal(pos.reset(seed=3)[0], obs_f[[0, 1]])
    for t in range(200):
        unit = np.array([np.sin(t)], dtype=np.float32)
        obs_f, r_f, te_f, tr_f, _ = full.step(2.0 * unit)  # Pendulum's torque bound is 2
        obs_v, r_v, te_v, tr_v, _ = vel.step(unit)
        pos.step(unit)
        assert np.allclose(obs_v, obs_f[[2]]) and np.isclose(r_v, r_f)
    assert tr_v and not te_v and tr_f


def test_cartpole_occlusion_terminates_not_truncates() -> None:
    env = gym.make("CartPoleV-v0")
    env.reset(seed=0)
    for _ in range(200):
        _, _, terminated, truncated, _ = env.step(1)
        if terminated or truncated:
            break
    assert terminated and not truncated


def test_keep_indices_and_unit_actions() -> None:
    base = gym.make("Pendulum-v1").unwrapped
    with pytest.raises(ValueError):
        KeepIndices(base, [0, 3])
    env = UnitActions(base)
    assert np.allclose(env.action(np.array([1.0])), [2.0]) and np.allclose(env.action(np.array([-5.0])), [-2.0])
    assert np.allclose(env.action(np.array([0.25])), [0.5])


# -- fused envs: the same as the generic wrapper stack, step by step ------------------------------------
def same(a: object, b: object) -> bool:
    """Exact equality of step / reset results: arrays by dtype, shape, values and zero signs; dicts by key order."""
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return (
            a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
            and np.array_equal(np.signbit(a), np.signbit(b))
        )  # fmt: skip
    return type(a) is type(b) and (a == b or (a != a and b != b))


def probe_actions(rng: np.random.Generator, shape: tuple[int, ...], n: int) -> list:
    """Actions a policy may send: float32 in range, float64 out of range, lists, the bounds, zeros of both signs."""
    specials = np.array([-1.0, 1.0, 0.0, -0.0, 1e-8, -1e-40, 1.7, -3.0])
    out: list = []
    for t in range(n):
        kind = t % 5
        if kind == 0:
            out.append(rng.uniform(-1.5, 1.5, shape))
        elif kind == 1:
            out.append(rng.choice(specials, shape).astype(np.float32))
        elif kind == 2:
            out.append(rng.uniform(-1.0, 1.0, shape).tolist())
        else:
            out.append(rng.uniform(-1.0, 1.0, shape).astype(np.float32))
    return out


def assert_same_trajectories(fused: gym.Env, generic: gym.Env, seeds: tuple[int, ...], steps: int) -> None:
    """Seeded resets and the same actions give identical results on both envs, step by step."""
    assert fused.observation_space == generic.observation_space and fused.action_space == generic.action_space
    for seed in seeds:
        assert same(fused.reset(seed=seed), generic.reset(seed=seed))
        for t, action in enumerate(probe_actions(np.random.default_rng(seed), fused.action_space.shape, steps)):
            result = fused.step(action)
            assert same(result, generic.step(action)), (seed, t)
            if result[2] or result[3]:
                assert same(fused.reset(), generic.reset())


def test_unit_map_fast_paths_match_the_clipped_map() -> None:
    rng = np.random.default_rng(0)
    for low, high in (([-2.0], [2.0]), ([-0.1, -0.1], [0.1, 0.1]), ([-0.4, 0.0, 1.0], [0.4, 3.0, 7.5])):
        box = gym.spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)
        unit = UnitMap(box)
        for action in probe_actions(rng, box.shape, 300) + [np.full(box.shape, np.nan, np.float32)]:
            a32 = np.asarray(action, dtype=np.float32)
            reference = a32 * unit.half + unit.mid  # what UnitActions computes, before its clip
            clipped = unit(action)
            assert clipped.dtype == np.float32 and same(clipped, np.clip(reference, box.low, box.high))
            fast = unit.unclipped(action)
            assert fast.dtype == np.float32 and np.array_equal(fast, reference, equal_nan=True)
            assert same(np.array(unit.floats(action), np.float32), fast)  # floats() == unclipped(), exactly
            if np.any(unit.mid != 0):
                assert same(fast, reference)  # with a mid the add runs: zero signs too
    with pytest.raises(TypeError):
        UnitMap(gym.spaces.Box(-1.0, 2.0, (2,), np.float64)).floats([0.0, 0.0])


@pytest.mark.parametrize("kept", [None, "P", "V"])
def test_fused_pendulum_is_the_generic_stack(kept: str | None) -> None:
    from gymnasium.envs.classic_control.pendulum import PendulumEnv

    generic: gym.Env = UnitActions(PendulumEnv())
    fused: gym.Env = UnitPendulum()
    if kept is not None:
        generic = KeepIndices(generic, OCCLUSION["Pendulum"][kept])
        fused = PendulumPOMDP(OCCLUSION["Pendulum"][kept])
    assert_same_trajectories(fused, generic, seeds=(0, 1, 2), steps=400)
    made = gym.make(f"Pendulum{kept or 'Oracle'}-v0")
    assert type(made.unwrapped) is type(fused) and made.observation_space == generic.observation_space


@pytest.mark.parametrize("name", sorted(POINT_TASKS))
@pytest.mark.parametrize("oracle", [False, True])
def test_fused_point_trial_is_the_generic_stack(name: str, oracle: bool) -> None:
    cls, draw, n_train, n_eval, horizon, k = POINT_TASKS[name]

    def core() -> gym.Env:
        return cls(TaskSource(draw, n_train, n_eval))

    generic = MultiEpisodeTask(core(), horizon, k, unit_actions=True, oracle=oracle)  # the env's own step
    fused = PointTrial(core(), horizon, k, oracle)
    assert_same_trajectories(fused, generic, seeds=(0, 3), steps=2 * horizon * k + 7)
    made = gym.make(f"{name}{'Oracle' if oracle else ''}-v0")
    assert isinstance(made.env.env.env, PointTrial) and made.observation_space == generic.observation_space


@pytest.mark.parametrize("cls", [SemiCircleEnv, WindEnv])
def test_point_float_dynamics_match_the_numpy_formula(cls: type) -> None:
    """The bare env's step on Python floats is the numpy step: clip, add drift, distance reward, float32 obs."""
    _, draw, n_train, n_eval, _, _ = POINT_TASKS[cls.__name__.removesuffix("Env")]
    env = cls(TaskSource(draw, n_train, n_eval))
    rng = np.random.default_rng(1)
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        pos = env._pos
        assert obs.dtype == np.float32 and same(obs, pos.astype(np.float32))
        task = info["task"]
        goal = task if cls is SemiCircleEnv else np.array([0.0, 1.0])
        drift = np.zeros(2) if cls is SemiCircleEnv else task
        for action in probe_actions(rng, (2,), 80) + [np.array([np.nan, 0.5])]:  # NaN last: it sticks
            move = np.minimum(np.maximum(np.asarray(action, dtype=np.float64) * 0.2, -MAX_STEP), MAX_STEP)
            pos = pos + move + drift
            distance = math.hypot(pos[0] - goal[0], pos[1] - goal[1])
            expected = (pos.astype(np.float32), float(distance <= env.goal_radius), False, False, {"distance": distance})
            assert same(env.step(np.asarray(action, dtype=np.float64) * 0.2), expected)


# -- task sampling -------------------------------------------------------------------------------
def test_ranges_and_param_space() -> None:
    rng = np.random.default_rng(0)
    union = as_range(((0.2, 0.5), (1.1, 1.4)))
    draws = np.array([sample_range(rng, union) for _ in range(2000)])
    assert all(range_contains(union, x) for x in draws)
    assert not np.any((draws > 0.5) & (draws < 1.1))
    assert 0.4 < np.mean(draws < 0.5) < 0.6  # equal lengths, equal shares
    assert as_range(0.8) == ((0.8, 0.8),) and sample_range(rng, as_range(0.8)) == 0.8
    with pytest.raises(ValueError):
        as_range((2.0, 1.0))
    space = ParamSpace({"a": (0.0, 1.0), "b": 3.0})
    vecs = space.draw(rng, 50)
    assert vecs.shape == (50, 2) and np.all(vecs[:, 1] == 3.0) and all(space.contains(v) for v in vecs)


def test_task_source_fixed_splits_are_disjoint_and_reproducible() -> None:
    def draw(rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(size=(n, 1))

    train, evals = TaskSource(draw, 8, 2, "train", 5), TaskSource(draw, 8, 2, "eval", 5)
    assert train.tasks.shape == (8, 1) and evals.tasks.shape == (2, 1)
    assert not set(train.tasks[:, 0]) & set(evals.tasks[:, 0])
    assert np.array_equal(TaskSource(draw, 8, 2, "train", 5).tasks, train.tasks)
    assert not np.array_equal(TaskSource(draw, 8, 2, "train", 6).tasks, train.tasks)
    rng = np.random.default_rng(0)
    for _ in range(20):
        task = train.sample(rng)
        assert any(np.array_equal(task, t) for t in train.tasks)
    assert np.array_equal(evals.pick(rng, {"task_index": 1}), evals.tasks[1])
    assert np.array_equal(train.pick(rng, {"task": [0.5]}), [0.5])
    with pytest.raises(ValueError):
        TaskSource(draw, split="test")
    with pytest.raises(ValueError):
        TaskSource(draw).pick(rng, {"task_index": 0})


# -- point robots ----------------------------------------------------------------------------------
@pytest.mark.parametrize(("env_id", "n_train", "n_eval"), [("SemiCircle-v0", 80, 20), ("Wind-v0", 40, 20)])
def test_point_task_sets(env_id: str, n_train: int, n_eval: int) -> None:
    train = gym.make(env_id).get_wrapper_attr("tasks").tasks
    evals = gym.make(env_id, split="eval").get_wrapper_attr("tasks").tasks
    assert train.shape == (n_train, 2) and evals.shape == (n_eval, 2)
    assert not {tuple(t) for t in train} & {tuple(t) for t in evals}
    if env_id == "SemiCircle-v0":
        every = np.concatenate([train, evals])
        assert np.allclose(np.linalg.norm(every, axis=1), 1.0) and np.all(every[:, 1] >= 0.0)
    else:
        assert np.all(np.abs(np.concatenate([train, evals])) <= 0.08)
    env = gym.make(env_id, split="eval")
    seen = {tuple(env.reset(seed=s)[1]["task"]) for s in range(60)}
    assert seen <= {tuple(t) for t in evals} and len(seen) > 1


def test_semicircle_start_reward_and_multi_episode_done_bit() -> None:
    env = gym.make("SemiCircle-v0")
    obs, info = env.reset(seed=1)
    assert obs.shape == (3,) and obs[-1] == 0.0 and not info["inner_done"]
    assert -1.5 <= obs[0] <= 1.5 and -0.5 <= obs[1] <= 1.5
    task = info["task"]
    core = env.unwrapped
    assert isinstance(core, SemiCircleEnv)
    bits, inner, rewards = [], [], []
    for t in range(120):
        if t == 30:  # constructed state: one step (action 0.5 -> 0.05) away from the goal
            core._pos = task + np.array([-0.05 - 0.19, 0.0])
        obs, reward, terminated, truncated, info = env.step(np.array([0.5, 0.0], dtype=np.float32))
        bits.append(obs[-1])
        inner.append(info["inner_done"])
        rewards.append(reward)
        assert np.array_equal(core.task_vector(), task)  # one task for the whole trial
        if t == 30:
            assert np.isclose(info["distance"], 0.19) and reward == 1.0
    assert [i for i, b in enumerate(bits) if b] == [59, 119] and [i for i, d in enumerate(inner) if d] == [59, 119]
    assert truncated and not terminated
    core._pos, core._task = np.zeros(2), np.array([1.0, 0.0])
    assert core.step(np.array([0.1, 0.0]))[1] == 0.0  # 0.9 away
    core._pos = np.array([0.75, 0.0])
    assert core.step(np.array([0.1, 0.0]))[1] == 1.0  # 0.15 away


def test_wind_drift_goal_and_single_episode() -> None:
    env = gym.make("Wind-v0")
    obs, info = env.reset(seed=0)
    assert obs.shape == (2,) and np.array_equal(obs, [0.0, 0.0])
    wind = info["task"]
    obs, reward, *_ = env.step(np.array([1.0, -1.0], dtype=np.float32))
    assert np.allclose(obs, np.array([0.1, -0.1]) + wind, atol=1e-6) and reward == 0.0
    core = env.unwrapped
    assert isinstance(core, WindEnv)
    core._pos = np.array([0.0, 1.0]) - wind - np.array([0.0, 0.1]) + np.array([0.02, 0.0])
    assert core.step(np.array([0.0, 0.1]))[1] == 1.0  # 0.02 from the goal
    core._pos = np.array([0.0, 1.0]) - wind - np.array([0.0, 0.1]) + np.array([0.04, 0.0])
    assert core.step(np.array([0.0, 0.1]))[1] == 0.0  # 0.04 from the goal
    oracle = gym.make("WindOracle-v0")
    obs, info = oracle.reset(seed=0)
    assert np.allclose(obs[2:], info["task"]) and obs.shape == (4,)


def test_multi_episode_terminated_inner_episode_starts_the_next() -> None:
    class Dies(gym.Env):
        observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        action_space = gym.spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.kept = bool((options or {}).get("keep_task"))
            return np.zeros(1, np.float32), {}

        def step(self, action):
            return np.ones(1, np.float32), 1.0, bool(action), False, {}

    env = MultiEpisodeTask(Dies(), horizon=5, k=2)
    env.reset(seed=0)
    obs, _, terminated, truncated, info = env.step(1)
    assert info["inner_done"] and not terminated and not truncated and obs.tolist() == [0.0, 1.0]
    assert env.unwrapped.kept and np.array_equal(info["inner_terminal_observation"], [1.0])
    obs, _, terminated, truncated, info = env.step(0)
    assert obs.tolist() == [1.0, 0.0] and not info["inner_done"]
    _, _, terminated, truncated, info = env.step(1)
    assert terminated and not truncated and info["inner_done"]


# -- metrics ----------------------------------------------------------------------------------------
def test_metrics() -> None:
    returns = np.arange(100.0)[::-1]
    assert metrics.robust_metrics(returns) == {"average_return": 49.5, "worst10_return": 4.5}
    assert metrics.worst_fraction_return([3.0, 1.0, 2.0]) == 1.0  # at least one task
    assert metrics.worst_fraction_return(np.arange(20.0), 0.1) == 0.5
    assert metrics.success_rate([True, False, True, True]) == 0.75
    assert metrics.generalization_metrics("R", {"R": 0.9, "E": 0.3}) == {"interpolation": 0.9, "extrapolation": 0.3}
    assert metrics.generalization_metrics("D", {"D": 1.0, "R": 0.8, "E": 0.4}) == {"extrapolation": pytest.approx(0.6)}
    with pytest.raises(ValueError):
        metrics.generalization_metrics("E", {})
    steps = np.arange(1, 11) * 1000
    assert metrics.final_performance(steps, np.arange(10.0)) == 8.0  # steps 8000..10000: values 7, 8, 9
    assert metrics.final_performance(steps, np.arange(10.0), total_steps=12500) == 9.0  # steps >= 10000
    with pytest.raises(ValueError):
        metrics.final_performance(steps, np.arange(10.0), total_steps=20000)
    assert metrics.normalized_return(50.0, 0.0, 200.0) == 0.25
    assert np.allclose(metrics.normalized_return(np.array([0.0, 200.0]), 0.0, 200.0), [0.0, 1.0])
    assert set(metrics.PAPER_RESULTS) <= set(zoo_envs.ENV_IDS)


# -- evaluation loop (recurrent predict contract) -----------------------------------------------------
class FakeRecurrent:
    """Stands in for a recurrent model: checks the state / episode_start protocol and counts wraps."""

    def __init__(self) -> None:
        self.calls: list[tuple[object, bool]] = []
        self.wrapped = 0

    def wrap_history(self, env: gym.Env) -> gym.Env:
        self.wrapped += 1
        return env

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        assert deterministic
        self.calls.append((state, bool(episode_start[0])))
        new_state = 0 if episode_start[0] else state + 1
        return np.zeros(2, np.float32), new_state


def test_evaluate_meta_runs_each_eval_task_with_the_recurrent_contract() -> None:
    model = FakeRecurrent()
    result = evaluate.evaluate(model, "SemiCircle-v0")
    assert result["n_episodes"] == 20 and len(result["returns"]) == 20 and model.wrapped == 1
    starts = [i for i, (_, start) in enumerate(model.calls) if start]
    assert starts == list(range(0, 20 * 120, 120))
    assert all(model.calls[i][0] is None for i in starts)
    assert all(model.calls[i][0] == (i % 120) - 1 for i in range(len(model.calls)) if i not in starts)
    text = evaluate.format_report(result, r_min=0.0, r_max=100.0)
    assert "average_return" in text and "paper: 94.2" in text and "normalized" in text


def test_evaluate_cli_final_performance_from_an_eval_log(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    log = tmp_path / "evaluations.npz"
    np.savez(log, timesteps=np.arange(1, 11) * 1000, results=np.arange(10.0)[:, None] + np.array([[-1.0, 1.0]]))
    assert metrics.final_performance_from_evaluations(str(log)) == 8.0
    result = evaluate.main(["--curve", str(log), "--r-min", "0", "--r-max", "16"])
    assert result == {"final_performance": 8.0}
    out = capsys.readouterr().out
    assert "final_performance" in out and "0.5" in out
    with pytest.raises(SystemExit):
        evaluate.main(["--algo", "td3"])


def test_evaluate_rejects_unknown_ids_and_algos() -> None:
    with pytest.raises(ValueError):
        evaluate.evaluate(FakeRecurrent(), "Pendulum-v1")
    with pytest.raises(ValueError, match="unknown algo 'ppo2'.*rsacd"):
        evaluate.load_model("ppo2", "x.zip")
    from sb3_recurrent_offpolicy import ALGORITHMS  # the package's one registry of algorithm names

    assert all(evaluate.algorithm_class(name) is cls for name, cls in ALGORITHMS.items())
    assert evaluate.algorithm_class("td3").__name__ == "TD3"


# -- docs --------------------------------------------------------------------------------------------
def test_docs_list_every_id() -> None:
    text = (ROOT / "docs" / "environments.md").read_text()
    missing = [env_id for env_id in zoo_envs.ENV_IDS if f"`{env_id}`" not in text]
    assert not missing
