"""Shared types of the recurrent off-policy algorithms."""

from typing import NamedTuple

import numpy as np
import torch as th

#: Hidden state of one RNN: ``h`` for a GRU, ``(h, c)`` for an LSTM, each ``(1, batch, hidden)`` as ``nn.LSTM`` takes
#: it, or ``(batch, hidden)`` in the cell layout of the acting path (``HistoryEncoder.step``).
RNNHidden = th.Tensor | tuple[th.Tensor, th.Tensor]

#: What ``predict`` takes and returns as ``state``: the RNN arrays (``(h,)`` or ``(h, c)``, each
#: ``(1, n_envs, hidden)``) followed by the previous action ``(n_envs, action_dim)``.
PolicyState = tuple[np.ndarray, ...]


class SequenceBatch(NamedTuple):
    """A batch of training windows of ``T`` transitions (``T + 1`` observations).

    Alignment (the paper's, Ni et al. 2022; built by ``SequenceReplayBuffer._get_windows``): the RNN input at position ``j`` is
    ``(o_j, a_{j-1}, r_{j-1}, d_{j-1})``; ``prev_actions[:, j]`` is ``a_{j-1}``, zero at an episode's
    first step, and ``prev_actions[:, 1:]`` equals ``actions``. The previous reward and done bit,
    when the history inputs use them, are the trailing columns of ``observations``.
    """

    #: ``(B, T + 1, obs_dim)``: o_0 .. o_T, already normalised if a VecNormalize is given
    observations: th.Tensor
    #: ``(B, T + 1, action_dim)``: a_{-1} .. a_{T-1} (one-hot for a Discrete action space)
    prev_actions: th.Tensor
    #: ``(B, T, action_dim)``: a_0 .. a_{T-1} (a view of ``prev_actions[:, 1:]``); ``(B, T)`` indices for Discrete
    actions: th.Tensor
    #: ``(B, T)``: r_0 .. r_{T-1}
    rewards: th.Tensor
    #: ``(B, T)``: 1.0 where the transition ended in a true termination (a time limit is not one)
    terminated: th.Tensor
    #: ``(B, T)``: 1.0 on the transitions the losses read; 0.0 for padding and for a burn-in's steps
    mask: th.Tensor
