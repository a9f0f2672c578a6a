"""Shared fixtures: every test runs in its own temporary directory (MuJoCo and SB3 write files there)."""

import numpy as np
import pytest
import torch as th


@pytest.fixture(autouse=True)
def _in_tmp_dir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    th.set_num_threads(1)
    np.random.seed(0)
    yield
