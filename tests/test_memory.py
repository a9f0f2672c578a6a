"""Returning the heap's free pages to the OS during training (common/memory.py)."""

from __future__ import annotations

import ctypes

import pytest
from toy_envs import cue_env, tiny

from sb3_recurrent_offpolicy import RecurrentSAC
from sb3_recurrent_offpolicy.common import memory, off_policy_algorithm


def resident_mib() -> float:
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmRSS")) / 1024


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
    freed_but_kept = resident_mib()
    assert memory.release_free_heap()
    assert freed_but_kept - resident_mib() > 48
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
