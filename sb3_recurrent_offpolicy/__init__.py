"""Recurrent (LSTM/GRU) off-policy RL for Stable-Baselines3: RecurrentTD3, RecurrentSAC and RecurrentSACD."""

import os

from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer
from sb3_recurrent_offpolicy.common.history import HistoryWrapper
from sb3_recurrent_offpolicy.rsac import RecurrentSAC
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD
from sb3_recurrent_offpolicy.rtd3 import RecurrentTD3

#: The algorithms by short name: rl-zoo3's ``--algo`` (see ``sb3_recurrent_offpolicy.zoo``) and ``zoo_envs.evaluate``'s.
ALGORITHMS: dict[str, type] = {"rtd3": RecurrentTD3, "rsac": RecurrentSAC, "rsacd": RecurrentSACD}

with open(os.path.join(os.path.dirname(__file__), "version.txt")) as file_handler:
    __version__ = file_handler.read().strip()

__all__ = [
    "ALGORITHMS",
    "HistoryWrapper",
    "RecurrentSAC",
    "RecurrentSACD",
    "RecurrentTD3",
    "SequenceReplayBuffer",
    "__version__",
]
