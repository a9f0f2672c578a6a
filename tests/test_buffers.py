"""SequenceReplayBuffer against a naive reference: stored episodes, valid starts, window contents."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer, n_window_starts


@dataclass
class RefEpisode:
    """An episode as plain lists: observations o_0..o_L (o_L once known), actions, rewards, terminations."""

    obs: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    terminated: list[bool] = field(default_factory=list)
    closed: bool = False


class NaiveReference:
    """What the buffer should hold: every episode of every column, oldest first, trimmed to the ring size."""

    def __init__(self, n_envs: int, slots: int) -> None:
        self.columns: list[list[RefEpisode]] = [[] for _ in range(n_envs)]
        self.slots = slots

    def add(self, col: int, obs, next_obs, action, reward, terminated: bool, done: bool, reset: bool) -> None:
        episodes = self.columns[col]
        if episodes and not episodes[-1].closed and reset:
            episodes[-1].closed = True
        if not episodes or episodes[-1].closed:
            episodes.append(RefEpisode(obs=[obs]))
        ep = episodes[-1]
        ep.obs = ep.obs[: len(ep.actions)] + [obs, next_obs]
        ep.actions.append(action)
        ep.rewards.append(reward)
        ep.terminated.append(terminated)
        ep.closed = done

    def stored(self, col: int) -> list[RefEpisode]:
        """Episodes whose L + 1 slots all fit among the newest ``slots`` slots; the newest one cut at the front."""
        kept, used = [], 0
        for ep in reversed(self.columns[col]):
            need = len(ep.actions) + 1
            if used + need > self.slots:
                if not kept:  # the newest episode alone is longer than the ring: keep its tail
                    cut = need - self.slots
                    kept.append(RefEpisode(ep.obs[cut:], ep.actions[cut:], ep.rewards[cut:], ep.terminated[cut:], ep.closed))
                break
            kept.append(ep)
            used += need
        return kept[::-1]

    def windows(self, context_length: int) -> dict[float, dict]:
        """Every valid window, keyed by the id of its first observation."""
        out = {}
        for col in range(len(self.columns)):
            for ep in self.stored(col):
                length = len(ep.actions)
                n_starts = int(n_window_starts(np.array([length]), np.array([ep.closed]), context_length)[0])
                for start in range(n_starts):
                    steps = min(length - start, context_length) if context_length > 0 else length
                    prev_action = ep.actions[start - 1] if start > 0 else np.zeros_like(ep.actions[0])
                    out[float(ep.obs[start][0])] = dict(
                        obs=np.stack(ep.obs[start : start + steps + 1]),
                        prev_actions=np.stack([prev_action] + ep.actions[start : start + steps]),
                        prev_rewards=np.array(
                            [ep.rewards[start - 1] if start > 0 else 0.0] + ep.rewards[start : start + steps]
                        ),
                        terminated=np.array(ep.terminated[start : start + steps], dtype=np.float32),
                        steps=steps,
                    )
        return out


def fill(ops, n_envs: int, slots: int, context_length: int, history_columns: str = ""):
    """Drive a buffer and the reference with the same steps; observation 0 is a unique id."""
    obs_space = spaces.Box(-np.inf, np.inf, (2 + len(history_columns),), np.float32)
    act_space = spaces.Box(-1, 1, (2,), np.float32)
    buf = SequenceReplayBuffer(
        slots * n_envs, obs_space, act_space, "cpu", n_envs, context_length=context_length, history_columns=history_columns
    )
    ref = NaiveReference(n_envs, slots)
    counter = iter(range(1, 10**9))
    current = np.array([[next(counter), col] for col in range(n_envs)], dtype=np.float32)
    for done_flags, trunc_flags, reset_flags in ops:
        obs = current.copy()
        reset = np.array(reset_flags[:n_envs])
        obs[reset, 0] = [next(counter) for _ in range(reset.sum())]  # a reset mid-episode: a fresh observation
        next_obs = np.array([[next(counter), col] for col in range(n_envs)], dtype=np.float32)
        actions = np.random.uniform(-1, 1, (n_envs, 2)).astype(np.float32)
        rewards = np.random.randn(n_envs).astype(np.float32)
        dones = np.array(done_flags[:n_envs])
        truncs = np.array(trunc_flags[:n_envs]) & dones
        infos = [{"TimeLimit.truncated": bool(t)} for t in truncs]
        buf.add(obs, next_obs, actions, rewards, dones, infos)
        for col in range(n_envs):
            ref.add(
                col,
                obs[col],
                next_obs[col],
                actions[col],
                float(rewards[col]),
                bool(dones[col] and not truncs[col]),
                bool(dones[col]),
                bool(reset[col]),
            )
        current = next_obs.copy()
        current[dones, 0] = [next(counter) for _ in range(dones.sum())]  # the next episode's first observation
    return buf, ref


def all_windows(buf: SequenceReplayBuffer, context_length: int):
    """Every valid window of the buffer, through the same gather code as ``sample``."""
    starts, lengths, columns, n_starts = buf._window_starts(context_length)
    episode = np.repeat(np.arange(len(starts)), n_starts)
    offset = np.concatenate([np.arange(n) for n in n_starts]) if len(n_starts) else np.zeros(0, dtype=np.int64)
    if len(episode) == 0:
        return None
    return buf._get_windows(
        starts[episode] + offset, columns[episode], lengths[episode] - offset, offset == 0, context_length, None
    )


def check_against_reference(batch, ref_windows: dict, history_columns: str = "") -> None:
    obs = batch.observations.numpy()
    assert sorted(obs[:, 0, 0].tolist()) == sorted(ref_windows), "valid window starts differ"
    for i in range(obs.shape[0]):
        ref = ref_windows[float(obs[i, 0, 0])]
        steps = ref["steps"]
        np.testing.assert_array_equal(batch.mask[i].numpy(), (np.arange(batch.mask.shape[1]) < steps).astype(np.float32))
        np.testing.assert_array_equal(obs[i, : steps + 1, :2], ref["obs"])
        np.testing.assert_array_equal(batch.prev_actions[i, : steps + 1].numpy(), ref["prev_actions"])
        np.testing.assert_array_equal(batch.actions[i, :steps].numpy(), ref["prev_actions"][1:])
        np.testing.assert_allclose(batch.rewards[i, :steps].numpy(), ref["prev_rewards"][1:])
        np.testing.assert_array_equal(batch.terminated[i, :steps].numpy(), ref["terminated"])
        if "r" in history_columns:
            np.testing.assert_allclose(obs[i, : steps + 1, 2 + history_columns.index("r")], ref["prev_rewards"])


step_ops = st.lists(
    st.tuples(
        st.lists(st.sampled_from([False, False, False, True]), min_size=3, max_size=3),  # done
        st.lists(st.booleans(), min_size=3, max_size=3),  # truncated (if done)
        st.lists(st.sampled_from([False] * 9 + [True]), min_size=3, max_size=3),  # reset mid-episode
    ),
    min_size=1,
    max_size=120,
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ops=step_ops, n_envs=st.integers(1, 3), slots=st.integers(2, 40), context_length=st.sampled_from([1, 2, 3, 5, 8, -1]))
def test_windows_match_naive_reference(ops, n_envs, slots, context_length):
    """Random episode lengths, truncations, resets mid-episode, ring wraparound and several columns."""
    buf, ref = fill(ops, n_envs, slots, context_length)
    ref_windows = ref.windows(context_length)
    batch = all_windows(buf, context_length)
    if batch is None:
        assert not ref_windows
        with pytest.raises(ValueError, match="No complete training window"):
            buf.sample(4)
        return
    check_against_reference(batch, ref_windows)
    assert buf.size() == sum(len(ep.actions) for col in range(n_envs) for ep in ref.stored(col))
    # sample() draws among exactly these windows, with the same contents
    sampled = buf.sample(16)
    assert set(sampled.observations[:, 0, 0].tolist()) <= set(ref_windows)


def test_sampling_is_uniform_over_valid_starts():
    np.random.seed(0)
    # episodes of lengths 3, 10 and 6 (open) in one column, windows of 4 steps
    ops = [([False] * 3, [False] * 3, [False] * 3)] * 2 + [([True] * 3, [False] * 3, [False] * 3)]
    ops += [([False] * 3, [False] * 3, [False] * 3)] * 9 + [([True] * 3, [True] * 3, [False] * 3)]
    ops += [([False] * 3, [False] * 3, [False] * 3)] * 6
    buf, ref = fill(ops, 1, 100, 4)
    starts = ref.windows(4)
    assert len(starts) == 1 + 7 + 3  # max(1, 3-4+1) + (10-4+1) + complete windows of the open episode (6-4+1)
    draws = buf.sample(22_000).observations[:, 0, 0].numpy()
    counts = np.array([np.sum(draws == s) for s in starts])
    assert counts.min() > 0.85 * 2000 and counts.max() < 1.15 * 2000


def test_reward_and_done_bit_columns_are_rebuilt():
    """The HistoryWrapper columns are stripped on storage and rebuilt, aligned, on sampling."""
    obs_space = spaces.Box(-np.inf, np.inf, (4,), np.float32)  # 2 obs + r + d
    buf = SequenceReplayBuffer(
        100, obs_space, spaces.Box(-1, 1, (1,), np.float32), "cpu", 1, context_length=-1, history_columns="rd"
    )
    rewards = [0.5, -1.0, 2.0, 3.0]
    inner_done = [False, True, False, False]  # d_t reported by step t
    observations = [np.array([1.0, 0.0, 0.0, 0.0], np.float32)]
    for t, r in enumerate(rewards):
        observations.append(np.array([t + 2.0, 0.0, r, float(inner_done[t])], np.float32))
    for t in range(len(rewards)):
        buf.add(
            observations[t][None],
            observations[t + 1][None],
            np.zeros((1, 1)),
            np.array([rewards[t]]),
            np.array([t == 3]),
            [{}],
        )
    batch = buf.sample(1)
    np.testing.assert_array_equal(batch.observations[0].numpy(), np.stack(observations))
    assert buf.observations.shape[-1] == 2 and buf.done_bits.dtype == np.uint8  # nothing stored twice


def test_reward_column_mismatch_is_an_error():
    obs_space = spaces.Box(-np.inf, np.inf, (2,), np.float32)
    buf = SequenceReplayBuffer(100, obs_space, spaces.Box(-1, 1, (1,), np.float32), "cpu", 1, history_columns="r")
    buf.add(np.array([[1.0, 0.0]]), np.array([[2.0, 5.0]]), np.zeros((1, 1)), np.array([5.0]), np.array([False]), [{}])
    with pytest.raises(ValueError, match="outside every wrapper that changes rewards"):
        buf.add(np.array([[2.0, 5.0]]), np.array([[3.0, 1.0]]), np.zeros((1, 1)), np.array([10.0]), np.array([False]), [{}])
        buf.add(np.array([[3.0, 1.0]]), np.array([[4.0, 10.0]]), np.zeros((1, 1)), np.array([1.0]), np.array([False]), [{}])


def test_episodes_of_length_one():
    ops = [([True] * 3, [False] * 3, [False] * 3)] * 7
    for context_length in (1, 4, -1):
        buf, ref = fill(ops, 2, 10, context_length)
        check_against_reference(all_windows(buf, context_length), ref.windows(context_length))
        assert buf.sample(5).mask.shape == (5, context_length if context_length > 0 else 1)


def test_storage_is_lazy_and_compact():
    space = spaces.Box(-1, 1, (6,), np.float32)
    buf = SequenceReplayBuffer(10**6, space, spaces.Box(-1, 1, (3,), np.float32), "cpu", 1)
    assert not hasattr(buf, "observations")  # nothing allocated before the first add
    assert buf.bytes_per_slot == 6 * 4 + 3 * 4 + 4 + 1


def test_bad_arguments():
    space = spaces.Box(-1, 1, (3,), np.float32)
    for bad in (0, -2, 1.5, "64"):
        with pytest.raises(ValueError, match="context_length"):
            SequenceReplayBuffer(100, space, space, context_length=bad)
    with pytest.raises(ValueError, match="flat Box"):
        SequenceReplayBuffer(100, spaces.Box(0.0, 1.0, (3, 8, 8), np.float32), space)
    with pytest.raises(ValueError, match="image observations"):
        SequenceReplayBuffer(100, spaces.Box(0, 255, (3, 8, 8), np.uint8), space, history_columns="r")


def test_sampling_normalises_with_vecnormalize():
    class FakeVecNormalize:
        def normalize_obs(self, obs):
            return obs * 0 + 7.0

        def normalize_reward(self, reward):
            return reward * 0 - 3.0

    buf, _ = fill([([False] * 3, [False] * 3, [False] * 3)] * 5, 1, 20, 2)
    batch = buf.sample(3, env=FakeVecNormalize())
    assert th.all(batch.observations == 7.0) and th.all(batch.rewards == -3.0)
