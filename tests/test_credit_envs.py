"""The temporal-credit-assignment envs (``zoo_envs.credit``): Delayed-Catch and Key-to-Door.

Scripted policies read the envs' public state (``env.unwrapped``): the fruit and the paddle, the
agent, the key, the apples and the door.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import zoo_envs
from zoo_envs import evaluate, metrics
from zoo_envs.credit import APPLE, DOOR, KEY, MOVES, PALETTE, SCALE, WALL, DelayedCatchEnv, KeyToDoorEnv

ROOT = Path(__file__).resolve().parents[1]
IDS = ["DelayedCatch-v0", "KeyToDoor-v0"]
WALL_RGB, AGENT_RGB = PALETTE[WALL].tolist(), [255, 255, 255]


def rollout(env: gym.Env, seed: int, steps: int) -> list[Any]:
    """Observations, rewards and infos of ``steps`` seeded random steps (resetting on episode end)."""
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    trace: list[Any] = [obs, info]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace += [obs, reward, terminated, truncated, info]
        if terminated or truncated:
            trace += list(env.reset())
    return trace


def same_trace(a: list[Any], b: list[Any]) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(x, y) if isinstance(x, np.ndarray) else type(x) is type(y) and x == y for x, y in zip(a, b)
    )


# -- both envs -------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_registry_family_and_no_time_limit(env_id: str) -> None:
    spec = gym.spec(env_id)
    assert env_id in zoo_envs.ENV_IDS and zoo_envs.FAMILY_OF[env_id] == "credit"
    assert env_id not in zoo_envs.ORACLE_OF and env_id not in zoo_envs.ORACLE_OF.values()
    assert spec.entry_point.startswith("zoo_envs.credit:") and spec.max_episode_steps is None
    env = gym.make(env_id)
    assert not any(isinstance(w, gym.wrappers.TimeLimit) for w in _wrappers(env))
    assert isinstance(env.action_space, gym.spaces.Discrete)


def _wrappers(env: gym.Env) -> list[gym.Env]:
    out = []
    while isinstance(env, gym.Wrapper):
        out.append(env)
        env = env.env
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_checker_passes_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id).unwrapped)  # render modes included: the checker makes "rgb_array" too
    assert not [str(w.message) for w in caught]


@pytest.mark.parametrize("env_id", IDS)
def test_seeds_reproduce_episodes(env_id: str) -> None:
    steps = 300
    first = rollout(gym.make(env_id), 5, steps)
    assert same_trace(first, rollout(gym.make(env_id), 5, steps))
    reused = gym.make(env_id)
    rollout(reused, 9, 40)
    assert same_trace(first, rollout(reused, 5, steps))  # a used env re-seeded
    assert not same_trace(first, rollout(gym.make(env_id), 6, steps))


@pytest.mark.parametrize("env_id", IDS)
def test_rgb_array_render_and_bad_modes(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] % SCALE == 0 and frame.shape[1] % SCALE == 0
    plain = gym.make(env_id).unwrapped
    plain.reset(seed=0)
    assert plain.render() is None
    cls = type(plain)
    for mode in ("human", "ansi"):  # (gym.make would wrap "human" around "rgb_array" itself)
        with pytest.raises(ValueError):
            cls(render_mode=mode)


# -- Delayed-Catch -----------------------------------------------------------------------------------
def play_catch(env: gym.Env, seed: int, policy: Callable[[DelayedCatchEnv], int]) -> tuple[list[float], list[dict], bool]:
    """One episode: rewards, infos, and whether it ended terminated (not truncated)."""
    core = env.unwrapped
    assert isinstance(core, DelayedCatchEnv)
    obs, _ = env.reset(seed=seed)
    rewards, infos = [], []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(core))
        assert obs.shape == (7, 7, 1) and obs.dtype == np.uint8 and set(np.unique(obs)) <= {0, 255}
        assert obs[6, core.paddle_col, 0] == 255
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            return rewards, infos, terminated and not truncated


def track(core: DelayedCatchEnv) -> int:
    """Move the paddle toward the fruit's column (stay when there is no fruit)."""
    if core.fruit is None or core.fruit[1] == core.paddle_col:
        return 1
    return 2 if core.fruit[1] > core.paddle_col else 0


@pytest.mark.parametrize("runs", [1, 5, 40, 45])
def test_catch_length_and_reward_only_at_the_last_step(runs: int) -> None:
    env = gym.make("DelayedCatch-v0", runs=runs)
    assert env.unwrapped.runs == runs and env.unwrapped.episode_steps == 7 * runs
    for seed in range(2):
        rewards, infos, terminated = play_catch(env, seed, lambda core: int(core.np_random.integers(3)))
        assert terminated and len(rewards) == 7 * runs  # 45 runs: past the default length, never truncated
        assert all(r == 0.0 for r in rewards[:-1]) and rewards[-1] == infos[-1]["catches"] == env.unwrapped.catches
        catches = [info["catches"] for info in infos]
        changes = [t + 1 for t in range(len(catches)) if catches[t] != (catches[t - 1] if t else 0)]
        assert all(step % 7 == 6 for step in changes)  # a catch counts when the fruit lands (step 6 of a run)
        assert np.all(np.diff(catches) >= 0) and np.all(np.diff(catches) <= 1)


def test_catch_tracking_policy_gets_the_optimum_and_always_left_fewer() -> None:
    env = gym.make("DelayedCatch-v0", runs=5)
    left_total = 0
    for seed in range(6):
        rewards, _, _ = play_catch(env, seed, track)
        assert rewards[-1] == 5.0
        rewards, _, _ = play_catch(env, seed, lambda core: 0)
        assert env.unwrapped.paddle_col == 0
        assert rewards[-1] == float(np.sum(env.unwrapped.fruit_columns == 0))  # only fruits in column 0 are caught
        left_total += rewards[-1]
    assert left_total < 6 * 5
    rewards, _, _ = play_catch(gym.make("DelayedCatch-v0"), 0, track)
    assert len(rewards) == 280 and rewards[-1] == 40.0


def test_catch_fruit_falls_one_row_a_step_and_reappears_on_row_zero() -> None:
    env = gym.make("DelayedCatch-v0", runs=3)
    obs, info = env.reset(seed=3)
    core = env.unwrapped
    columns = core.fruit_columns.tolist()
    assert info == {"catches": 0} and obs[0, columns[0], 0] == 255 and int(obs.sum()) == 2 * 255
    assert core.paddle_col == 3 and obs[6, 3, 0] == 255
    for t in range(1, 22):
        obs, *_ = env.step(1)
        run, phase = divmod(t, 7)
        if phase == 0:
            expected = (0, columns[run]) if run < 3 else None
        else:
            expected = (phase, columns[run])
        assert core.fruit == expected, t
        if expected is not None:
            assert obs[expected[0], expected[1], 0] == 255
        assert int(obs.sum()) == 255 * (1 + (expected is not None and expected != (6, 3)))


def test_catch_paddle_stays_inside_and_bad_actions_are_refused() -> None:
    env = DelayedCatchEnv(runs=2)
    env.reset(seed=0)
    for action, end in ((2, 6), (0, 0)):
        for _ in range(6):  # enough to cross the grid, and more from the middle
            env.step(action)
        assert env.paddle_col == end
    env.step(np.array([1]))  # a size-1 array is an action too
    with pytest.raises(ValueError):
        env.step(3)
    for _ in range(env.episode_steps - env.t):
        env.step(1)
    with pytest.raises(RuntimeError):
        env.step(1)
    with pytest.raises(ValueError):
        DelayedCatchEnv(runs=0)


# -- Key-to-Door -------------------------------------------------------------------------------------
def target(core: KeyToDoorEnv, action: int) -> tuple[int, int]:
    dr, dc = MOVES[action]
    return core.agent[0] + dr, core.agent[1] + dc


def avoid_key(core: KeyToDoorEnv) -> int:
    """An action that does not step on the key."""
    return next(a for a in range(4) if target(core, a) != core.key)


def key_policy(take_key: bool, eat: bool = False) -> Callable[[KeyToDoorEnv], int]:
    """Phase 1: fetch the key (or avoid it); phase 2: the nearest apple (or avoid apples); phase 3: the door."""

    def act(core: KeyToDoorEnv) -> int:
        if core.phase == 1:
            return core.action_toward(core.key) if take_key and core.key is not None else avoid_key(core)
        if core.phase == 2:
            if eat and core.apples:
                nearest = min(sorted(core.apples), key=lambda c: abs(c[0] - core.agent[0]) + abs(c[1] - core.agent[1]))
                return core.action_toward(nearest)
            return next((a for a in range(4) if target(core, a) not in core.apples), 0)  # 0: boxed in by apples
        return core.action_toward(core.door)

    return act


def play_keys(env: gym.Env, seed: int, policy: Callable[[KeyToDoorEnv], int]) -> list[tuple]:
    """One episode as (obs, reward, terminated, truncated, info, agent cell before the step, its target)."""
    core = env.unwrapped
    assert isinstance(core, KeyToDoorEnv)
    env.reset(seed=seed)
    steps = []
    while True:
        action = policy(core)
        before, aim = core.agent, target(core, action)
        obs, reward, terminated, truncated, info = env.step(action)
        assert obs.shape == (5, 5, 3) and obs.dtype == np.uint8 and env.observation_space.contains(obs)
        assert obs[2, 2].tolist() == AGENT_RGB
        assert set(info) == {"phase", "has_key", "door_opened", "is_success", "apples"}
        assert info["is_success"] == info["door_opened"]
        steps.append((obs, reward, terminated, truncated, info, before, aim))
        if terminated or truncated:
            return steps


@pytest.mark.parametrize("sizes", [(15, 60, 10), (4, 7, 3), (2, 0, 5), (30, 100, 20)])
def test_door_phase_lengths_and_locked_door(sizes: tuple[int, int, int]) -> None:
    key_steps, distractor_steps, door_steps = sizes
    env = gym.make("KeyToDoor-v0", key_steps=key_steps, distractor_steps=distractor_steps, door_steps=door_steps)
    for seed in range(3):
        steps = play_keys(env, seed, key_policy(take_key=False))
        phases = [s[4]["phase"] for s in steps]
        assert phases == [1] * key_steps + [2] * distractor_steps + [3] * door_steps
        assert [s[2] for s in steps] == [False] * (len(steps) - 1) + [True] and not any(s[3] for s in steps)
        assert all(s[1] == 0.0 for s in steps if s[4]["phase"] != 2)  # no key: only apples could pay
        assert sum(s[1] for s in steps) == steps[-1][4]["apples"]
        last = steps[-1][4]
        assert not last["has_key"] and not last["door_opened"] and not last["is_success"]
        core = env.unwrapped
        assert core.agent == (1, 2)  # stuck below the locked door
        assert sum(s[6] == core.door for s in steps) >= door_steps - 3  # at most 3 steps away: then it bumps


def test_door_pays_five_only_with_the_key() -> None:
    env = gym.make("KeyToDoor-v0")
    core = env.unwrapped
    for seed in range(5):
        steps = play_keys(env, seed, key_policy(take_key=True))
        info = steps[-1][4]
        assert info["has_key"] and info["door_opened"] and info["is_success"] and steps[-1][2]
        assert steps[-1][1] == 5.0 and core.agent == core.door == (0, 2)
        assert len(steps) < 85 and steps[-1][4]["phase"] == 3
        picked = next(t for t, s in enumerate(steps) if s[4]["has_key"])
        assert steps[picked][4]["phase"] == 1 and all(s[4]["has_key"] for s in steps[picked:])
        assert all(s[1] in (0.0, 1.0) for s in steps[:-1])  # apples (if boxed in) pay 1, nothing else pays
        assert sum(s[1] for s in steps) == 5.0 + info["apples"]
        without = play_keys(env, seed, key_policy(take_key=False))
        assert len(without) == 85 and sum(s[1] for s in without) == without[-1][4]["apples"]


def test_apples_pay_one_each_when_eaten() -> None:
    for respawn in (False, True):
        env = gym.make("KeyToDoor-v0", respawn_apples=respawn)
        core = env.unwrapped
        for seed in range(3):
            env.reset(seed=seed)
            apples = set(core.apples)
            assert len(apples) == 10 and (3, 3) not in apples
            steps = play_keys(env, seed, key_policy(take_key=True, eat=True))
            paid = [s for s in steps if s[1] == 1.0]
            eaten = steps[-1][4]["apples"]
            assert len(paid) == eaten > 0 and all(s[4]["phase"] == 2 for s in paid)
            assert sum(s[1] for s in steps) == eaten + 5.0
            if respawn:
                assert len(core.apples) == 10 and eaten > 10  # a new apple for every one eaten
            else:
                assert eaten == 10 and not core.apples  # 60 steps are enough to eat all ten


def test_door_views_and_room_changes() -> None:
    env = KeyToDoorEnv(key_steps=3, distractor_steps=2, door_steps=2)
    obs, info = env.reset(seed=4)
    assert info == {"phase": 1, "has_key": False, "door_opened": False, "is_success": False, "apples": 0}
    key_rgb = PALETTE[KEY].tolist()
    assert sum(obs[r, c].tolist() == key_rgb for r in range(5) for c in range(5)) == 1  # the whole 3x3 room is in view
    env.agent = (1, 1)  # top-left corner: the view's top row and left column lie outside the room
    view = env._obs()
    assert all(view[0, c].tolist() == WALL_RGB for c in range(5)) and all(view[r, 0].tolist() == WALL_RGB for r in range(5))
    assert all(view[1, c].tolist() == WALL_RGB for c in range(1, 5))  # the room's own top wall
    for _ in range(3):
        obs, *_, info = env.step(avoid_key(env))
    assert info["phase"] == 1 and env.phase == 2 and env.agent == (3, 3)
    apple_rgb = PALETTE[APPLE].tolist()
    expected = [[PALETTE[env.grid[r, c]].tolist() for c in range(1, 6)] for r in range(1, 6)]
    expected[2][2] = AGENT_RGB
    assert obs.tolist() == expected and sum(row.count(apple_rgb) for row in expected) == 10  # the whole interior
    obs, *_ = env.step(key_policy(False)(env))
    obs, *_, info = env.step(key_policy(False)(env))
    assert info["phase"] == 2 and env.phase == 3 and env.grid[0, 2] == DOOR
    r, c = env.agent
    assert obs[2 - r, 2 - c + 2].tolist() == PALETTE[DOOR].tolist()  # the door's cell (0, 2) in the view
    frame = KeyToDoorEnv(render_mode="rgb_array")
    frame.reset(seed=0)
    assert frame.render().shape == (5 * SCALE, 5 * SCALE, 3)


def test_door_action_toward_and_bad_arguments() -> None:
    env = KeyToDoorEnv()
    env.reset(seed=0)
    env.phase, env.agent = 3, (3, 1)
    assert [env.action_toward((0, 2)), env.action_toward((3, 1))] == [3, 0]
    env.agent = (3, 2)
    assert env.action_toward((0, 2)) == 0 and env.action_toward((3, 3)) == 3 and env.action_toward((3, 1)) == 2
    with pytest.raises(ValueError):
        env.step(4)
    for kwargs in ({"key_steps": 0}, {"door_steps": 0}, {"distractor_steps": -1}, {"n_apples": 25}):
        with pytest.raises(ValueError):
            KeyToDoorEnv(**kwargs)
    env = KeyToDoorEnv(key_steps=1, distractor_steps=0, door_steps=1)
    env.reset(seed=0)
    env.step(0)
    assert env.phase == 3
    env.step(0)
    with pytest.raises(RuntimeError):
        env.step(0)


# -- metrics and evaluation ------------------------------------------------------------------------------
def test_credit_metrics() -> None:
    infos = [{"door_opened": True}, {"door_opened": False}, {"door_opened": True}, {"door_opened": True}]
    assert metrics.door_success_rate(infos) == 0.75
    assert metrics.credit_metrics([5.0, 1.0, 6.0, 8.0], infos) == {"average_return": 5.0, "success_rate": 0.75}
    assert metrics.credit_metrics([3.0, 5.0], [{"catches": 3}, {"catches": 5}]) == {"average_return": 4.0}
    assert metrics.PAPER_RESULTS["DelayedCatch-v0"] == {"average_return": 39.8}
    assert metrics.PAPER_RESULTS["KeyToDoor-v0"] == {"success_rate": 0.996}


class Scripted:
    """A stand-in model that plays a scripted policy on the env it is handed (``wrap_history``)."""

    def __init__(self, policy: Callable[[Any], int]) -> None:
        self.policy = policy
        self.core: Any = None

    def wrap_history(self, env: gym.Env) -> gym.Env:
        self.core = env.unwrapped
        return env

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        return np.array(self.policy(self.core)), state


def test_evaluate_reports_the_credit_figures() -> None:
    result = evaluate.evaluate(Scripted(track), "DelayedCatch-v0", n_tasks=3, env_kwargs={"runs": 5})
    assert result["family"] == "credit" and result["average_return"] == 5.0 and "success_rate" not in result
    assert "paper: 39.8" in evaluate.format_report(result)
    no_apples = {"n_apples": 0}
    result = evaluate.evaluate(Scripted(key_policy(take_key=True)), "KeyToDoor-v0", n_tasks=4, env_kwargs=no_apples)
    assert result["success_rate"] == 1.0 and result["average_return"] == 5.0 and result["n_episodes"] == 4
    text = evaluate.format_report(result)
    assert "success_rate" in text and "paper: 0.996" in text
    result = evaluate.evaluate(Scripted(key_policy(take_key=False)), "KeyToDoor-v0", n_tasks=2)
    assert result["success_rate"] == 0.0
    assert evaluate.algorithm_class("rsacd").__name__ == "RecurrentSACD"  # the discrete algorithm
