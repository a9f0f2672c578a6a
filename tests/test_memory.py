"""The process's memory (common/memory.py): returning the heap's free pages to the OS during
training, and the resident-memory readings of the sweep and the benchmarks."""

from __future__ import annotations

import ctypes
import sys

import numpy as np
import pytest
from toy_envs import cue_env, tiny

from sb3_recurrent_offpolicy import RecurrentSAC
from sb3_recurrent_offpolicy.common import memory, off_policy_algorithm

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")


@linux_only
def test_resident_mib_follows_touched_memory_and_the_peak_keeps_it():
    before = memory.resident_mib()
    block = np.ones(64 * 2**20, dtype=np.uint8)  # 64 MiB, every page touched
    during = memory.resident_mib()
    assert 56 < during - before < 80
    assert memory.peak_resident_mib() > before + 56  # the kernel's peak lags the current reading by a few pages
    del block
    assert memory.resident_mib() < during - 48  # numpy maps a block this large on its own: freeing unmaps it
    assert memory.peak_resident_mib() > before + 56


@pytest.mark.skipif(memory._MALLOC_TRIM is None, reason="needs glibc's malloc_trim")
def test_release_free_heap_returns_free_pages_between_live_blocks():
    libc = ctypes.CDLL(None)
    libc.malloc.restype, libc.malloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    block, n_blocks = 32 * 1024, 2048  # 64 MiB of heap blocks (below glibc's mmap threshold)
    blocks = [libc.malloc(block) for _ in range(n_blocks)]
    pin = libc.malloc(block)  # a live block above them: free() alone cannot shrink the heap past it
    for address in blocks:
        ctypes.memset(address, 1, block)
    for address in blocks:
        libc.free(address)
    freed_but_kept = memory.resident_mib()
    assert memory.release_free_heap()
    assert freed_but_kept - memory.resident_mib() > 48
    libc.free(pin)


@pytest.mark.parametrize("every, calls", [(5, 4), (0, 0)])
def test_training_releases_the_heap_every_release_heap_every_updates(monkeypatch, every, calls):
    released = []
    monkeypatch.setattr(off_policy_algorithm, "release_free_heap", lambda: released.append(True))
    model = RecurrentSAC("MlpLstmPolicy", cue_env(RecurrentSAC), **tiny())
    model.release_heap_every = every
    model.learn(30 + 23)  # 23 updates after the 30 warm-up steps
    assert model._n_updates == 23
    assert len(released) == calls
