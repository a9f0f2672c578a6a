"""SequenceReplayBuffer against a naive reference: stored episodes, valid starts, window contents."""

from __future__ import annotations

from dataclasses import dataclass, field
from unittest import mock

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer, _EpisodeTable, n_window_starts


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

    def windows(self, context_length: int, burn_in: int = 0) -> dict[float, dict]:
        """Every valid window, keyed by the id of its first observation (the first the losses read).

        With a burn-in the window's rows begin ``warm = min(start, burn_in)`` steps earlier.
        """
        out = {}
        for col in range(len(self.columns)):
            for ep in self.stored(col):
                length = len(ep.actions)
                n_starts = int(n_window_starts(np.array([length]), np.array([ep.closed]), context_length)[0])
                for start in range(n_starts):
                    steps = min(length - start, context_length) if context_length > 0 else length
                    warm = min(start, burn_in)
                    first, end = start - warm, start + steps
                    prev_action = ep.actions[first - 1] if first > 0 else np.zeros_like(ep.actions[0])
                    out[float(ep.obs[start][0])] = dict(
                        obs=np.stack(ep.obs[first : end + 1]),
                        prev_actions=np.stack([prev_action] + ep.actions[first:end]),
                        prev_rewards=np.array([ep.rewards[first - 1] if first > 0 else 0.0] + ep.rewards[first:end]),
                        terminated=np.array(ep.terminated[first:end], dtype=np.float32),
                        steps=steps,
                        warm=warm,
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


def all_windows(buf: SequenceReplayBuffer, context_length: int, burn_in: int = 0):
    """Every valid window of the buffer, through the same gather code as ``sample`` (and its burn-in rule)."""
    starts, lengths, columns, n_starts = buf._window_starts(context_length)
    episode = np.repeat(np.arange(len(starts)), n_starts)
    offset = np.concatenate([np.arange(n) for n in n_starts]) if len(n_starts) else np.zeros(0, dtype=np.int64)
    if len(episode) == 0:
        return None
    return buf._get_windows(
        starts[episode] + offset, columns[episode], lengths[episode] - offset, offset, context_length, None, burn_in
    )


def first_loss_step(batch) -> np.ndarray:
    """Per window, the index of its first masked-in step (0 without a burn-in)."""
    return batch.mask.numpy().argmax(axis=1)


def check_against_reference(batch, ref_windows: dict, history_columns: str = "", every_window: bool = True) -> None:
    """The batch's windows are the reference's (all of them, once each, if ``every_window``), with the same contents."""
    obs = batch.observations.numpy()
    warm = first_loss_step(batch)
    keys = obs[np.arange(len(obs)), warm, 0]
    if every_window:
        assert sorted(keys.tolist()) == sorted(ref_windows), "valid window starts differ"
    else:
        assert set(keys.tolist()) <= set(ref_windows), "a sampled window is not a valid one"
    for i in range(obs.shape[0]):
        ref = ref_windows[float(keys[i])]
        assert warm[i] == ref["warm"]
        n = ref["warm"] + ref["steps"]  # the steps of the row the reference defines: burn-in, then the window
        steps = np.arange(batch.mask.shape[1])
        np.testing.assert_array_equal(batch.mask[i].numpy(), ((steps >= warm[i]) & (steps < n)).astype(np.float32))
        np.testing.assert_array_equal(obs[i, : n + 1, :2], ref["obs"])
        np.testing.assert_array_equal(batch.prev_actions[i, : n + 1].numpy(), ref["prev_actions"])
        np.testing.assert_array_equal(batch.actions[i, :n].numpy(), ref["prev_actions"][1:])
        np.testing.assert_allclose(batch.rewards[i, :n].numpy(), ref["prev_rewards"][1:])
        np.testing.assert_array_equal(batch.terminated[i, :n].numpy(), ref["terminated"])
        if "r" in history_columns:
            np.testing.assert_allclose(obs[i, : n + 1, 2 + history_columns.index("r")], ref["prev_rewards"])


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
@given(
    ops=step_ops,
    n_envs=st.integers(1, 3),
    slots=st.integers(2, 40),
    context_length=st.sampled_from([1, 2, 3, 5, 8, -1]),
    burn_in=st.sampled_from([0, 0, 1, 3, 6]),
)
def test_windows_match_naive_reference(ops, n_envs, slots, context_length, burn_in):
    """Random episode lengths, truncations, resets mid-episode, ring wraparound, several columns, burn-ins."""
    burn_in = burn_in if context_length > 0 else 0  # whole episodes have nothing before them
    buf, ref = fill(ops, n_envs, slots, context_length)
    ref_windows = ref.windows(context_length, burn_in)
    batch = all_windows(buf, context_length, burn_in)
    if batch is None:
        assert not ref_windows
        with pytest.raises(ValueError, match="No complete training window"):
            buf.sample(4, burn_in=burn_in)
        return
    check_against_reference(batch, ref_windows)
    assert buf.size() == sum(len(ep.actions) for col in range(n_envs) for ep in ref.stored(col))
    # sample() draws among exactly these windows, with the same contents
    sampled = buf.sample(16, burn_in=burn_in)
    if context_length > 0:
        assert sampled.mask.shape == (16, context_length + burn_in)
    check_against_reference(sampled, ref_windows, every_window=False)


def test_burn_in_moves_only_the_rnn_start():
    """The same draws with and without a burn-in: the same windows, the loss steps unchanged, only earlier rows."""
    ops = [([False] * 3, [False] * 3, [False] * 3)] * 29 + [([True] * 3, [False] * 3, [False] * 3)]
    buf, _ = fill(ops * 3, 2, 200, 8)
    np.random.seed(1)
    plain = buf.sample(64)
    np.random.seed(1)
    warmed = buf.sample(64, burn_in=5)
    warm = first_loss_step(warmed)
    assert set(warm.tolist()) == {0, 1, 2, 3, 4, 5}  # windows near an episode's start reach back less
    rows = np.arange(64)[:, None]
    band = warm[:, None] + np.arange(8)[None, :]
    np.testing.assert_array_equal(warmed.observations.numpy()[rows, band], plain.observations.numpy()[:, :8])
    np.testing.assert_array_equal(warmed.rewards.numpy()[rows, band], plain.rewards.numpy())
    np.testing.assert_array_equal(warmed.mask.numpy()[rows, band], plain.mask.numpy())
    assert warmed.mask.sum() == plain.mask.sum()
    # a window that reaches back to its episode's first step sees nothing before it
    at_start = warm < 5
    assert np.all(warmed.prev_actions.numpy()[at_start, 0] == 0.0)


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


def test_episode_table_grows_past_its_first_capacity():
    """Long episodes until the ring wraps (evicting, so the table's oldest entry leaves index 0), then
    hundreds of short ones per column: the episode table doubles from there, and every window still
    matches the reference."""
    rng = np.random.default_rng(0)
    ops = [(list(rng.random(3) < p), list(rng.random(3) < 0.3), [False] * 3) for p in [0.05] * 500 + [0.8] * 400]
    grown_at = []
    grow = _EpisodeTable._grow
    with mock.patch.object(_EpisodeTable, "_grow", lambda table: (grown_at.append(list(table.first)), grow(table))):
        buf, ref = fill(ops, 2, 400, 2)
    assert grown_at and all(min(first) > 0 for first in grown_at)  # grew, each time from a wrapped ring
    for context_length, burn_in in ((2, 0), (2, 3), (-1, 0)):
        windows = all_windows(buf, context_length, burn_in)
        check_against_reference(windows, ref.windows(context_length, burn_in))
    assert buf.size() == sum(len(ep.actions) for col in range(2) for ep in ref.stored(col))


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
    buf, _ = fill([([True] * 3, [False] * 3, [False] * 3)] * 4, 1, 20, 1)
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="burn_in"):
            buf.sample(2, burn_in=bad)
    with pytest.raises(ValueError, match="whole-episode windows"):
        buf.sample(2, context_length=-1, burn_in=4)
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
