"""Sweeps of rl-zoo3 trainings (algorithms x envs x variants x seeds) on Ray, resumable, with one report.

``python -m sb3_recurrent_offpolicy.sweep run ...`` trains the cells, each exactly as
``python -m rl_zoo3.train`` would, on a local Ray or a cluster, checkpointing each cell so that a
rerun resumes it; ``python -m sb3_recurrent_offpolicy.sweep report DIR`` writes the tables and the
learning curves. See docs/sweep.md. Needs the ``[sweep]`` extra (Ray).
"""

from sb3_recurrent_offpolicy.sweep.cells import Cell, cells_from_spec, grid

__all__ = ["Cell", "cells_from_spec", "grid"]
