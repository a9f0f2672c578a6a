"""The process's memory: handing the heap's free pages back to the OS during a training (glibc's
``malloc_trim``), and reading the resident memory that the sweep records and the benchmarks measure.

Why: where the env's simulator allocates in C (Box2D's LunarLander), its small allocations and the
updates' large temporary tensors interleave on glibc's heap. glibc raises its mmap threshold once the
first large blocks are freed, so later tensors come from the heap too, and the free space between the
simulator's blocks is never returned: a RecurrentSACD training on LunarLanderNoVel-v3 grows by 1.5 to
2.5 KiB of resident memory per env step over a 40k-step probe, and one full run reached 2.4 GiB by
450k steps, while its live objects do not grow.
``malloc_trim(0)`` returns every free page of the heap, wherever it lies; called every 100 updates it
keeps such a training's memory nearly flat at no measurable cost (docs/benchmarks.md, "Memory of a
long training").
"""

from __future__ import annotations

import ctypes
import sys
from collections.abc import Callable
from pathlib import Path


def _find_malloc_trim() -> Callable[[int], int] | None:
    """glibc's ``int malloc_trim(size_t pad)``, or ``None`` where the C library has none (macOS, Windows, musl)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        malloc_trim = ctypes.CDLL(None).malloc_trim
    except (OSError, AttributeError):
        return None
    malloc_trim.argtypes = [ctypes.c_size_t]
    malloc_trim.restype = ctypes.c_int
    return malloc_trim


_MALLOC_TRIM = _find_malloc_trim()


def release_free_heap() -> bool:
    """Return the heap's free pages to the OS; whether any memory was released (``False`` without glibc).

    Only memory already freed is released: nothing live is touched, so this is safe at any time. A
    released page that is used again costs one page fault.
    """
    return _MALLOC_TRIM is not None and bool(_MALLOC_TRIM(0))


def resident_mib() -> float | None:
    """This process's resident memory now, in MiB; ``None`` where the OS has no ``/proc`` (macOS, Windows)."""
    status = Path("/proc/self/status")
    if not status.is_file():
        return None
    with status.open() as lines:
        return next((int(line.split()[1]) / 1024 for line in lines if line.startswith("VmRSS:")), None)


def peak_resident_mib() -> float | None:
    """This process's peak resident memory so far, in MiB; ``None`` where the OS does not say (Windows).

    A sweep runs each cell in a fresh worker process, so this is the cell's peak.
    """
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux, bytes on macOS
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10
