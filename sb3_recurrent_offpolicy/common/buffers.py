"""Memory-efficient sequence replay buffer.

Storage is flat, one ring of slots per environment column, shape ``(buffer_size // n_envs, n_envs, ...)``.
An episode of ``L`` transitions takes ``L + 1`` consecutive slots of its column: slot ``i`` holds
``o_i, a_i, r_i, terminated_i`` and the extra last slot holds the final observation ``o_L``, so
each observation is stored once, in its own dtype, and nothing padded is ever stored. A small
episode table (start slot and length of each stored episode) tells where episodes begin and end;
training windows are cut from it on the fly, padded and masked when they run past their episode.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import BaseBuffer, ReplayBuffer
from stable_baselines3.common.preprocessing import is_image_space
from stable_baselines3.common.vec_env import VecNormalize

from sb3_recurrent_offpolicy.common.history import check_history_columns, observation_shape, split_history_columns
from sb3_recurrent_offpolicy.common.type_aliases import SequenceBatch
from sb3_recurrent_offpolicy.common.utils import one_hot

#: ``context_length`` value meaning "whole episodes".
FULL_EPISODE = -1


class NoCompleteWindowError(ValueError):
    """Sampling was asked before the buffer holds one complete training window.

    A ``ValueError``, so that tools treating bad hyperparameters as such (rl-zoo3 prunes an optuna
    trial on it) handle a too-small ``learning_starts`` for the ``context_length``.
    """


def check_context_length(context_length: int) -> int:
    """Validate a context length: a positive window length, or ``-1`` for whole episodes."""
    if (
        not isinstance(context_length, (int, np.integer))
        or isinstance(context_length, bool)
        or (context_length < 1 and context_length != FULL_EPISODE)
    ):
        raise ValueError(
            f"context_length={context_length!r} is invalid: use a positive number of steps per training "
            f"window (the paper used 5, 64 or more), or {FULL_EPISODE} for whole episodes."
        )
    return int(context_length)


def check_burn_in(burn_in: int, context_length: int) -> int:
    """Validate a burn-in: a non-negative number of steps, and 0 with whole-episode windows."""
    if not isinstance(burn_in, (int, np.integer)) or isinstance(burn_in, bool) or burn_in < 0:
        raise ValueError(
            f"burn_in={burn_in!r} is invalid: use a non-negative number of steps that only warm up each "
            "window's RNN state before its context_length steps of losses (0: none, the paper's windows)."
        )
    if burn_in and context_length == FULL_EPISODE:
        raise ValueError(
            f"burn_in={burn_in} has nothing to warm up with context_length={FULL_EPISODE}: whole-episode windows "
            "start at the episode's first step. Use burn_in=0, or a positive context_length."
        )
    return int(burn_in)


def n_window_starts(lengths: np.ndarray, closed: np.ndarray, context_length: int) -> np.ndarray:
    """Number of valid window starts of each episode (the reference buffer's rule).

    A finished episode of length ``L`` offers its first ``max(1, L - T + 1)`` steps (one start if
    ``T`` is the whole episode). The episode still being collected offers only complete windows
    of ``T`` steps, and no start at all with whole-episode windows.
    """
    if context_length == FULL_EPISODE:
        return closed.astype(np.int64)
    full_windows = np.maximum(lengths - context_length + 1, 0)
    return np.where(closed, np.maximum(full_windows, 1), full_windows)


class _EpisodeTable:
    """Per-column FIFO rings of ``(start slot, length)`` of the stored episodes, growing on demand."""

    def __init__(self, n_columns: int, capacity: int = 64) -> None:
        self.start = np.zeros((n_columns, capacity), dtype=np.int64)  # absolute slot index
        self.length = np.zeros((n_columns, capacity), dtype=np.int64)  # transitions
        self.first = [0] * n_columns
        self.count = [0] * n_columns

    @property
    def capacity(self) -> int:
        return self.start.shape[1]

    @property
    def nbytes(self) -> int:
        return self.start.nbytes + self.length.nbytes

    def push(self, col: int, start: int) -> None:
        """Open a new (empty) episode starting at absolute slot ``start`` in column ``col``."""
        if self.count[col] == self.capacity:
            self._grow()
        idx = (self.first[col] + self.count[col]) % self.capacity
        self.start[col, idx], self.length[col, idx] = start, 0
        self.count[col] += 1

    def extend_newest(self, col: int) -> None:
        """One more transition in the column's newest episode."""
        self.length[col, (self.first[col] + self.count[col] - 1) % self.capacity] += 1

    def live(self, col: int) -> tuple[np.ndarray, np.ndarray]:
        """Starts and lengths of a column's stored episodes, oldest first."""
        idx = (self.first[col] + np.arange(self.count[col])) % self.capacity
        return self.start[col, idx], self.length[col, idx]

    def evict_before(self, col: int, limit: int) -> None:
        """Drop the column's episodes whose first slot is older than ``limit`` (overwritten by the ring).

        A finished episode goes whole, so no window ever reads an overwritten slot; the newest
        episode (only when it is longer than the ring itself) is cut at the front instead.
        """
        while self.count[col] and self.start[col, self.first[col]] < limit:
            oldest = self.first[col]
            if self.count[col] == 1:
                cut = limit - self.start[col, oldest]
                self.start[col, oldest] += cut
                self.length[col, oldest] -= cut
                return
            self.first[col] = (oldest + 1) % self.capacity
            self.count[col] -= 1

    def _grow(self) -> None:
        n_columns, capacity = self.start.shape
        start = np.zeros((n_columns, 2 * capacity), dtype=np.int64)
        length = np.zeros((n_columns, 2 * capacity), dtype=np.int64)
        for col in range(n_columns):
            starts, lengths = self.live(col)
            start[col, : len(starts)], length[col, : len(lengths)] = starts, lengths
        self.start, self.length = start, length
        self.first = [0] * n_columns


class SequenceReplayBuffer(ReplayBuffer):
    """Replay buffer of episodes that samples windows of ``context_length`` steps.

    A subclass of SB3's :class:`ReplayBuffer` built with the same arguments, so SB3 creates it and
    ``save_replay_buffer`` / ``load_replay_buffer`` work. Storage is allocated on the first
    ``add``, so a model loaded only to act never allocates it.

    Episode boundaries come from ``done`` in :meth:`add`, and also from a reset in the middle of
    an episode: when ``obs`` is not the ``next_obs`` of the previous call, the previous episode is
    kept as truncated (its final observation is already stored) and a new one starts.

    :param buffer_size: maximum number of slots, over all environments (each episode uses one
        slot more than its transitions)
    :param observation_space: observation space (a flat ``Box``)
    :param action_space: action space
    :param device: torch device of the sampled tensors
    :param n_envs: number of parallel environments (one column each)
    :param optimize_memory_usage: accepted for SB3 compatibility; this buffer always stores each
        observation once
    :param handle_timeout_termination: treat ``info["TimeLimit.truncated"]`` as a truncation that
        bootstraps (the default) rather than a termination
    :param context_length: window length ``T`` of :meth:`sample`, or ``-1`` for whole episodes
    :param history_columns: the columns a ``HistoryWrapper`` appends to the observations
        (``""``, ``"r"``, ``"d"`` or ``"rd"``): stripped on storage, rebuilt on sampling
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        context_length: int = 64,
        history_columns: str = "",
    ) -> None:
        # BaseBuffer, not ReplayBuffer.__init__: that one allocates obs and next_obs arrays at once.
        BaseBuffer.__init__(self, buffer_size, observation_space, action_space, device, n_envs=n_envs)
        image = is_image_space(observation_space)
        if not (isinstance(observation_space, spaces.Box) and (len(observation_space.shape) == 1 or image)):
            raise ValueError(
                f"SequenceReplayBuffer supports flat Box observation spaces and uint8 images, got {observation_space}: "
                "flatten the observations (gymnasium.wrappers.FlattenObservation)."
            )
        self.buffer_size = max(buffer_size // n_envs, 2)  # slots per column
        self.optimize_memory_usage = False  # the SB3 flag's purpose is built in; keep SB3's truncation logic off
        self.handle_timeout_termination = handle_timeout_termination
        self.context_length = check_context_length(context_length)
        self.history_columns = check_history_columns(history_columns)
        self.obs_shape = observation_shape(observation_space, history_columns)  # one stored observation
        self.obs_dtype = observation_space.dtype
        self.discrete = isinstance(action_space, spaces.Discrete)
        # a discrete action takes the smallest unsigned integer type that holds it
        self.action_dtype = (
            np.min_scalar_type(action_space.n - 1) if self.discrete else self._maybe_cast_dtype(action_space.dtype)
        )
        self._allocated = False
        self.reset()

    # ----------------------------------------------------------------------------- storage
    def reset(self) -> None:
        """Forget every stored episode (storage stays allocated if it was)."""
        super().reset()
        self._head = [0] * self.n_envs  # per column: absolute index of the next step slot
        self._open = [False] * self.n_envs  # per column: inside an episode
        self._episodes = _EpisodeTable(self.n_envs)

    def _allocate(self) -> None:
        shape = (self.buffer_size, self.n_envs)
        self.observations = np.zeros((*shape, *self.obs_shape), dtype=self.obs_dtype)
        self.actions = np.zeros((*shape, self.action_dim), dtype=self.action_dtype)
        self.rewards = np.zeros(shape, dtype=np.float32)
        self.terminated = np.zeros(shape, dtype=bool)
        # the done bit d_{t-1} read by the 'd' history input, one byte per slot, only when used
        self.done_bits = np.zeros(shape if "d" in self.history_columns else (0, self.n_envs), dtype=np.uint8)
        self._allocated = True

    @property
    def bytes_per_slot(self) -> int:
        """Bytes of storage per slot (observation, action, reward, termination flag, done bit)."""
        per_value = [
            (int(np.prod(self.obs_shape)), np.dtype(self.obs_dtype)),
            (self.action_dim, np.dtype(self.action_dtype)),
            (1, np.dtype(np.float32)),
            (1, np.dtype(bool)),
            (int("d" in self.history_columns), np.dtype(np.uint8)),
        ]
        return sum(n * dtype.itemsize for n, dtype in per_value)

    def bytes_per_transition(self) -> float:
        """Bytes held per stored transition: occupied slots (one extra per episode) plus the episode table."""
        n_transitions = self.size()
        if n_transitions == 0:
            return float("nan")
        n_episodes = sum(self._episodes.count)
        return (self.bytes_per_slot * (n_transitions + n_episodes) + self._episodes.nbytes) / n_transitions

    def size(self) -> int:
        """Number of stored transitions, over all environments."""
        return int(sum(self._episodes.live(col)[1].sum() for col in range(self.n_envs)))

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store one transition per environment (``next_obs`` holds the terminal observation on ``done``)."""
        if not self._allocated:
            self._allocate()
        n_extra = len(self.history_columns)
        stored_shape = (self.n_envs, *self.obs_shape[:-1], self.obs_shape[-1] + n_extra)
        obs, extra = split_history_columns(np.asarray(obs, dtype=self.obs_dtype).reshape(stored_shape), n_extra)
        next_obs, next_extra = split_history_columns(np.asarray(next_obs, dtype=self.obs_dtype).reshape(stored_shape), n_extra)
        action = np.asarray(action).reshape(self.n_envs, self.action_dim)
        reward = np.asarray(reward, dtype=np.float32).reshape(self.n_envs)
        done = np.asarray(done, dtype=bool).reshape(self.n_envs)
        terminated = done & ~self._timeouts(infos, done)
        for col in range(self.n_envs):
            self._add_to_column(
                col,
                obs[col],
                next_obs[col],
                action[col],
                reward[col],
                bool(done[col]),
                terminated[col],
                extra[col],
                next_extra[col],
            )
        self.full = self.full or max(self._head) >= self.buffer_size
        self.pos = self._head[0] % self.buffer_size

    def _add_to_column(
        self,
        col: int,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.float32,
        done: bool,
        terminated: bool,
        extra: np.ndarray,
        next_extra: np.ndarray,
    ) -> None:
        size, head = self.buffer_size, self._head[col]
        # Continue the open episode only if obs is the next_obs stored at the previous call;
        # otherwise (a reset mid-episode) keep that one as truncated and start a new one.
        if self._open[col] and not (self.observations[head % size, col] == obs).all():
            head += 1
            self._open[col] = False
        if not self._open[col]:
            self._episodes.push(col, head)
        if "r" in self.history_columns:
            self._check_reward_column(col, extra[self.history_columns.index("r")], head)

        slot, next_slot = head % size, (head + 1) % size
        self.observations[slot, col] = obs
        self.observations[next_slot, col] = next_obs  # the final observation if this step ends the episode
        self.actions[slot, col] = action
        self.rewards[slot, col] = reward
        self.terminated[slot, col] = terminated
        if "d" in self.history_columns:
            d_index = self.history_columns.index("d")
            self.done_bits[slot, col], self.done_bits[next_slot, col] = extra[d_index], next_extra[d_index]
        self._episodes.extend_newest(col)

        self._head[col] = head + 1 + done  # a finished episode keeps its final-observation slot
        self._open[col] = not done
        self._episodes.evict_before(col, head + 2 - size)  # next_slot overwrote everything older

    def _timeouts(self, infos: list[dict[str, Any]], done: np.ndarray) -> np.ndarray:
        if not self.handle_timeout_termination:
            return np.zeros(self.n_envs, dtype=bool)
        return np.array([bool(info.get("TimeLimit.truncated", False)) for info in infos], dtype=bool) & done

    def _check_reward_column(self, col: int, reward_column: float, head: int) -> None:
        """The appended r_{t-1} must be the reward stored for t-1 (0 at an episode start)."""
        previous = self.rewards[(head - 1) % self.buffer_size, col] if self._open[col] else 0.0
        if abs(float(reward_column) - float(previous)) > 1e-6 + 1e-5 * abs(float(previous)):
            raise ValueError(
                "The previous reward appended to the observation by HistoryWrapper "
                f"({reward_column}) differs from the reward stored for the previous step ({previous}): "
                "put HistoryWrapper outside every wrapper that changes rewards, so the agent reads the "
                "reward it is trained on."
            )

    # ----------------------------------------------------------------------------- sampling
    def _window_starts(self, context_length: int) -> tuple[np.ndarray, ...]:
        """Every stored episode as (start slot, length, column, number of valid window starts)."""
        starts, lengths, columns, closed = [], [], [], []
        for col in range(self.n_envs):
            col_starts, col_lengths = self._episodes.live(col)
            is_closed = np.ones(len(col_starts), dtype=bool)
            if len(is_closed) and self._open[col]:
                is_closed[-1] = False
            starts.append(col_starts)
            lengths.append(col_lengths)
            columns.append(np.full(len(col_starts), col))
            closed.append(is_closed)
        lengths_ = np.concatenate(lengths)
        return (
            np.concatenate(starts),
            lengths_,
            np.concatenate(columns),
            n_window_starts(lengths_, np.concatenate(closed), context_length),
        )

    def sample(  # type: ignore[override]
        self, batch_size: int, env: VecNormalize | None = None, context_length: int | None = None, burn_in: int = 0
    ) -> SequenceBatch:
        """Sample ``batch_size`` windows uniformly over the valid window starts of all environments.

        With a burn-in, each window reaches back up to ``burn_in`` steps before its start (as far as
        its episode goes): the RNN runs over them from a zero state, so the window's first steps are
        seen with a warmed-up state (R2D2's remedy for zero-start windows), and the mask leaves
        them out of every loss. The windows, and the steps the losses read, are those sampled
        without it; only the RNN's start moves.

        :param batch_size: number of windows
        :param env: VecNormalize to normalise observations and rewards with, as SB3 does
        :param context_length: window length (default: the buffer's), ``-1`` for whole episodes
        :param burn_in: steps before each window that only warm up the RNN state
        """
        context_length = self.context_length if context_length is None else check_context_length(context_length)
        burn_in = check_burn_in(burn_in, context_length)
        starts, lengths, columns, n_starts = self._window_starts(context_length)
        total = int(n_starts.sum())
        if total == 0:
            raise NoCompleteWindowError(
                f"No complete training window yet: the buffer holds {self.size()} transitions, but a window "
                f"needs context_length={context_length} steps of one episode or a finished episode. Collect "
                "more steps before training (raise learning_starts) or shorten context_length."
            )
        draws = np.random.randint(total, size=batch_size)
        ends = np.cumsum(n_starts)
        episode = np.searchsorted(ends, draws, side="right")
        offset = draws - (ends[episode] - n_starts[episode])
        return self._get_windows(
            starts[episode] + offset, columns[episode], lengths[episode] - offset, offset, context_length, env, burn_in
        )

    def _get_windows(
        self,
        start: np.ndarray,
        column: np.ndarray,
        remaining: np.ndarray,
        offset: np.ndarray,
        context_length: int,
        env: VecNormalize | None,
        burn_in: int = 0,
    ) -> SequenceBatch:
        """Gather windows beginning at absolute slot ``start``, step ``offset`` of their episode, with
        ``remaining`` steps left in it.

        With a burn-in each row begins ``warm = min(offset, burn_in)`` steps earlier (never before its
        episode): those steps only warm up the RNN, and the mask is 1.0 on the ``context_length``
        steps after them, as far as the episode goes.
        """
        warm = np.minimum(offset, burn_in)
        start, remaining, at_episode_start = start - warm, remaining + warm, offset == warm
        steps = int(remaining.max()) if context_length == FULL_EPISODE else context_length + burn_in
        index = start[:, None] + np.arange(steps + 1)  # o_0 .. o_T
        slots, prev_slots, col = index % self.buffer_size, (index - 1) % self.buffer_size, column[:, None]

        observations = self.observations[slots, col]
        prev_actions = self.actions[prev_slots, col]
        if self.discrete:  # the encoders read one-hot actions; the losses take indices
            indices = prev_actions[..., 0].astype(np.int64)
            actions = th.as_tensor(indices[:, 1:], device=self.device)
            prev_actions = one_hot(indices, self.action_space.n)
        prev_rewards = self.rewards[prev_slots, col]
        prev_actions[at_episode_start, 0] = 0.0  # nothing came before an episode's first step
        prev_rewards[at_episode_start, 0] = 0.0
        rewards = prev_rewards[:, 1:].copy()
        terminated = self.terminated[slots[:, :-1], col]
        end = remaining if context_length == FULL_EPISODE else np.minimum(remaining, warm + context_length)
        step = np.arange(steps)[None, :]
        mask = (step >= warm[:, None]) & (step < end[:, None])

        history = {"r": prev_rewards, "d": self.done_bits[slots, col] if "d" in self.history_columns else None}
        if self.history_columns:
            observations = np.concatenate(
                [observations] + [history[c][..., None].astype(observations.dtype) for c in self.history_columns],
                axis=-1,
            )
        observations = self._normalize_obs(observations, env)
        rewards = self._normalize_reward(rewards, env)

        prev_actions_t = th.as_tensor(prev_actions, dtype=th.float32, device=self.device)
        return SequenceBatch(
            observations=th.as_tensor(observations, dtype=th.float32, device=self.device),
            prev_actions=prev_actions_t,
            actions=actions if self.discrete else prev_actions_t[:, 1:],
            rewards=th.as_tensor(rewards, dtype=th.float32, device=self.device),
            terminated=th.as_tensor(terminated, dtype=th.float32, device=self.device),
            mask=th.as_tensor(mask, dtype=th.float32, device=self.device),
        )

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None) -> SequenceBatch:  # type: ignore[override]
        raise NotImplementedError("SequenceReplayBuffer samples windows of episodes: call sample()")
