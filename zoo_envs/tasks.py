"""Task sampling, in one place: parameter ranges (unions of intervals) and fixed train/eval sets.

Meta-RL tasks, robust-RL dynamics and generalization dynamics are all "a hidden parameter vector
drawn from a distribution"; :class:`TaskSource` turns a distribution into what an env samples at
reset: either a fixed list per split (the paper's limited task sets) or a fresh draw each time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

#: a closed interval (low, high); a range is a union of such intervals
Interval = tuple[float, float]
Range = tuple[Interval, ...]


def as_range(value: float | Interval | Sequence[Interval]) -> Range:
    """Normalise a point, an interval or a union of intervals into a :data:`Range`."""
    if np.isscalar(value):
        return ((float(value), float(value)),)  # type: ignore[arg-type]
    seq = list(value)  # type: ignore[arg-type]
    if len(seq) == 2 and all(np.isscalar(v) for v in seq):
        seq = [tuple(seq)]
    out = tuple((float(lo), float(hi)) for lo, hi in seq)
    if not out or any(lo > hi for lo, hi in out):
        raise ValueError(f"invalid range {value!r}")
    return out


def sample_range(rng: np.random.Generator, value: Range) -> float:
    """Uniform draw over a union of intervals (each picked with probability proportional to its length)."""
    lengths = np.array([hi - lo for lo, hi in value], dtype=np.float64)
    if lengths.sum() == 0.0:
        return float(value[int(rng.integers(len(value)))][0])
    lo, hi = value[int(rng.choice(len(value), p=lengths / lengths.sum()))]
    return float(rng.uniform(lo, hi))


def range_bounds(value: Range) -> Interval:
    """Smallest interval holding the whole range (for observation-space bounds)."""
    return min(lo for lo, _ in value), max(hi for _, hi in value)


def range_contains(value: Range, x: float, atol: float = 1e-9) -> bool:
    """Whether ``x`` lies in the union of intervals (up to ``atol``)."""
    return any(lo - atol <= x <= hi + atol for lo, hi in value)


class ParamSpace:
    """Named independent parameters, each uniform over a :data:`Range`; draws are vectors in name order."""

    def __init__(self, ranges: Mapping[str, float | Interval | Sequence[Interval]]) -> None:
        self.names: tuple[str, ...] = tuple(ranges)
        self.ranges: dict[str, Range] = {name: as_range(r) for name, r in ranges.items()}

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` parameter vectors, shape (n, len(names))."""
        rows = [[sample_range(rng, self.ranges[name]) for name in self.names] for _ in range(n)]
        return np.array(rows, dtype=np.float64).reshape(n, len(self.names))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-parameter (low, high) arrays."""
        lows, highs = zip(*(range_bounds(self.ranges[name]) for name in self.names))
        return np.array(lows), np.array(highs)

    def contains(self, vector: np.ndarray) -> bool:
        """Whether every entry of ``vector`` lies in its parameter's range."""
        return all(range_contains(self.ranges[name], float(x)) for name, x in zip(self.names, vector))


#: draw(rng, n) -> (n, dim) task vectors
Draw = Callable[[np.random.Generator, int], np.ndarray]

SPLITS = ("train", "eval")


class TaskSource:
    """Where an env's tasks come from.

    With ``n_train``/``n_eval`` given, ``n_train + n_eval`` tasks are drawn once from a generator
    seeded with ``task_seed`` (so every process sees the same sets); the first ``n_train`` are
    the train tasks, the rest the eval tasks, and each trial picks one of its split uniformly.
    Without them every trial draws a fresh task (the split is then irrelevant).
    """

    def __init__(
        self,
        draw: Draw,
        n_train: int | None = None,
        n_eval: int | None = None,
        split: str = "train",
        task_seed: int = 0,
    ) -> None:
        if split not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
        self._draw = draw
        self.split = split
        self.tasks: np.ndarray | None = None
        if n_train is not None or n_eval is not None:
            if not n_train or not n_eval:
                raise ValueError("a fixed task set needs both n_train > 0 and n_eval > 0")
            every = np.asarray(draw(np.random.default_rng(task_seed), n_train + n_eval), dtype=np.float64)
            self.tasks = every[:n_train] if split == "train" else every[n_train:]

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """One task vector: a member of the fixed split, or a fresh draw."""
        if self.tasks is not None:
            return self.tasks[int(rng.integers(len(self.tasks)))].copy()
        return np.asarray(self._draw(rng, 1), dtype=np.float64)[0]

    def pick(self, rng: np.random.Generator, options: Mapping | None) -> np.ndarray:
        """The task for a new trial, as a read-only array (envs share it without copies).

        ``options["task"]`` or ``options["task_index"]`` choose it if given, else :meth:`sample`.
        """
        options = options or {}
        if options.get("task") is not None:
            task = np.atleast_1d(np.asarray(options["task"], dtype=np.float64)).copy()
        elif options.get("task_index") is not None:
            if self.tasks is None:
                raise ValueError("task_index needs a fixed task set")
            task = self.tasks[int(options["task_index"])].copy()
        else:
            task = self.sample(rng)
        task.setflags(write=False)
        return task


class HasTask:
    """Mixin for the env layer that owns a hidden task: what :class:`~zoo_envs.wrappers.AppendTask`,
    the tests and the evaluation read (through ``get_wrapper_attr``)."""

    _task: np.ndarray
    _task_bounds: tuple[np.ndarray, np.ndarray]

    def _init_task(self, low: np.ndarray, high: np.ndarray) -> None:
        self._task_bounds = (np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64))
        self._task = np.zeros(len(self._task_bounds[0]))
        self._task.setflags(write=False)

    def task_vector(self) -> np.ndarray:
        """The hidden parameters of the current trial / episode (a read-only array)."""
        return self._task

    def task_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-entry (low, high) bounds of :meth:`task_vector`."""
        return self._task_bounds


def keep_task(options: Mapping | None) -> bool:
    """Whether a reset asks to keep the current task (an inner-episode reset of a meta-RL trial)."""
    return bool((options or {}).get("keep_task", False))


#: option keys consumed by the task layer (stripped before options reach a simulator)
TASK_OPTION_KEYS = ("keep_task", "task", "task_index")


def strip_task_options(options: Mapping | None) -> dict | None:
    """``options`` without the task-layer keys (``None`` if nothing is left)."""
    rest = {k: v for k, v in (options or {}).items() if k not in TASK_OPTION_KEYS}
    return rest or None
