"""One cell's training: rl-zoo3's own ``train()``, checkpointed, and resumed from its last checkpoint.

The cell runs ``rl_zoo3.train.train()`` with the cell's command line, so its hyperparameters, envs,
wrappers, normalisation, evaluation callback and saved model are exactly rl-zoo3's. Two methods of
rl-zoo3's ``ExperimentManager`` are wrapped while it runs (and restored after):

- ``read_hyperparameters``: a ``policy_kwargs.NAME`` override sets one policy keyword argument and
  keeps the entry's others (rl-zoo3's own ``--hyperparams policy_kwargs:...`` replaces them all);
- ``learn``: a callback writes a checkpoint every ``Cell.every`` env steps and at the end, and
  reports progress; when continuing (rl-zoo3's ``-i``, which also reloads the replay buffer and the
  ``VecNormalize`` statistics) the env-step count, the learning-rate schedule and the evaluation
  history go on from the checkpoint instead of starting again.

A cell folder holds ``cell.json`` (the cell), ``status.json`` (state, attempts, error, wall time, peak
memory),
``evaluations.npz`` (every evaluation so far, in ``EvalCallback``'s format), ``train.log``, rl-zoo3's
log folder ``logs/`` and ``checkpoints/``, of which ``checkpoint.json`` names the newest complete one:
a checkpoint is written into a temporary folder and named there only once complete, so killing a
sweep at any moment loses at most the work since the last checkpoint.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from sb3_recurrent_offpolicy.common.memory import peak_resident_mib
from sb3_recurrent_offpolicy.sweep.cells import CELL_FILE, POLICY_KWARG_PREFIX, Cell

STATUS_FILE = "status.json"
EVALUATIONS_FILE = "evaluations.npz"
CHECKPOINT_FILE = "checkpoint.json"
#: env steps between progress reports of a running cell
PROGRESS_EVERY = 500


class TimeLimitReached(Exception):
    """Raised from inside a training once it checkpointed past the sweep's time limit: the cell stops there, resumable."""


def past(deadline: float | None) -> bool:
    """Whether the sweep's time limit ``deadline`` (seconds since the epoch; ``None``: none) has passed."""
    return deadline is not None and time.time() >= deadline


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` to ``path`` atomically (a reader sees the old or the new file, never half of one)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def read_json(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text()) if path.is_file() else {}


class CellFolder:
    """The files of one cell under the sweep's output directory."""

    def __init__(self, root: Path | str, cell: Cell) -> None:
        self.cell = cell
        self.path = Path(root) / cell.name

    @property
    def status(self) -> dict[str, Any]:
        return read_json(self.path / STATUS_FILE)

    def update_status(self, **fields: Any) -> dict[str, Any]:
        status = {**self.status, **fields}
        write_json(self.path / STATUS_FILE, status)
        return status

    def mark_interrupted_if_running(self) -> None:
        """Record as ``interrupted`` a cell left ``running`` by a worker that was stopped before it could say so.

        Only for where no worker can still be training the cell (under the sweep's lock, before or after its run).
        """
        if self.status.get("state") == "running":
            self.update_status(state="interrupted")

    def claim(self) -> None:
        """Create the folder for ``cell``, or check that an existing one holds the same training."""
        recorded = self.path / CELL_FILE
        if recorded.is_file():
            before = Cell.from_json(json.loads(recorded.read_text()))
            if not before.same_training(self.cell):
                now, was = self.cell.to_json(), before.to_json()
                diff = ", ".join(f"{key}: {was[key]!r} -> {now[key]!r}" for key in was if now[key] != was[key])
                raise ValueError(
                    f"{self.path} holds a run of another setting ({diff}): give this setting its own variant name, "
                    "or use another output directory."
                )
        self.path.mkdir(parents=True, exist_ok=True)
        write_json(recorded, self.cell.to_json())

    # ------------------------------------------------------------------ checkpoints
    @property
    def checkpoint(self) -> dict[str, Any]:
        """The newest complete checkpoint's record (``{}`` if none): its folder, ``num_timesteps``, ``n_timesteps``, ..."""
        return read_json(self.path / CHECKPOINT_FILE)

    def checkpoint_model(self) -> Path | None:
        record = self.checkpoint
        return self.path / record["folder"] / "model.zip" if record else None

    def save_checkpoint(self, model: Any, env_name: str, evaluations: dict[str, np.ndarray], state: dict[str, Any]) -> None:
        """Write model, replay buffer, ``VecNormalize`` statistics and evaluations, then make them the newest checkpoint.

        The layout is the one rl-zoo3's ``-i FOLDER/model.zip`` reads back: ``replay_buffer.pkl``
        beside the model, ``<env>/vecnormalize.pkl`` under it.
        """
        step = int(model.num_timesteps)
        folder = Path("checkpoints") / f"{step:012d}"
        tmp = self.path / "checkpoints" / f".{step:012d}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        model.save(tmp / "model.zip")
        if hasattr(model, "save_replay_buffer") and getattr(model, "replay_buffer", None) is not None:
            model.save_replay_buffer(tmp / "replay_buffer.pkl")
        vec_normalize = model.get_vec_normalize_env()
        if vec_normalize is not None:
            (tmp / env_name).mkdir()
            vec_normalize.save(str(tmp / env_name / "vecnormalize.pkl"))
        np.savez(tmp / EVALUATIONS_FILE, **evaluations)
        shutil.rmtree(self.path / folder, ignore_errors=True)
        os.replace(tmp, self.path / folder)
        write_json(self.path / CHECKPOINT_FILE, {"folder": str(folder), "num_timesteps": step, **state})
        shutil.copyfile(self.path / folder / EVALUATIONS_FILE, self.path / f".{EVALUATIONS_FILE}.tmp")
        os.replace(self.path / f".{EVALUATIONS_FILE}.tmp", self.path / EVALUATIONS_FILE)
        for old in (self.path / "checkpoints").iterdir():  # older checkpoints and leftovers of killed writes
            if old.name != folder.name:
                shutil.rmtree(old, ignore_errors=True)

    def evaluations(self) -> dict[str, np.ndarray]:
        """The evaluations of the newest checkpoint (``{}`` if none)."""
        record = self.checkpoint
        if not record:
            return {}
        with np.load(self.path / record["folder"] / EVALUATIONS_FILE) as data:
            return dict(data)


# ---------------------------------------------------------------------- the callback
def _eval_history(eval_callback: Any) -> dict[str, np.ndarray]:
    """An ``EvalCallback``'s evaluations so far, in the format of its ``evaluations.npz``."""
    history = {
        "timesteps": np.asarray(eval_callback.evaluations_timesteps, dtype=np.int64),
        "results": np.asarray(eval_callback.evaluations_results, dtype=np.float64),
        "ep_lengths": np.asarray(eval_callback.evaluations_length, dtype=np.int64),
    }
    if eval_callback.evaluations_successes:
        history["successes"] = np.asarray(eval_callback.evaluations_successes, dtype=np.float64)
    return history


def _restore_eval_history(eval_callback: Any, history: dict[str, np.ndarray]) -> None:
    eval_callback.evaluations_timesteps = [int(t) for t in history.get("timesteps", [])]
    eval_callback.evaluations_results = [list(r) for r in history.get("results", [])]
    eval_callback.evaluations_length = [list(n) for n in history.get("ep_lengths", [])]
    eval_callback.evaluations_successes = [list(s) for s in history.get("successes", [])]
    means = [float(np.mean(r)) for r in eval_callback.evaluations_results]
    eval_callback.best_mean_reward = max(means, default=-np.inf)
    eval_callback.last_mean_reward = means[-1] if means else -np.inf


def _make_callback(
    folder: CellFolder,
    manager: Any,
    eval_callback: Any,
    before: dict[str, Any],
    total: int,
    progress: Any,
    deadline: float | None,
):
    from stable_baselines3.common.callbacks import BaseCallback

    class SweepCallback(BaseCallback):
        """Checkpoints every ``Cell.every`` env steps (once the step is stored), at the end and, past the sweep's time
        limit, at once before stopping the training; reports the env steps done."""

        def __init__(self) -> None:
            super().__init__()
            self.started = time.time()
            self.saved_at = -1
            self.due = False
            # the env steps and wall time of the previous checkpoint, for the rate since it
            self.previous = (int(before.get("num_timesteps", 0)), float(before.get("wall_time", 0.0)))

        def _save(self) -> None:
            if self.saved_at == self.num_timesteps:
                return
            wall = float(before.get("wall_time", 0.0)) + time.time() - self.started
            # the largest over the attempts: a resumed attempt's process starts afresh
            peaks = [peak for peak in (before.get("peak_rss_mb"), peak_resident_mib()) if peak is not None]
            state = {
                "n_timesteps": total,
                "wall_time": wall,
                "peak_rss_mb": round(max(peaks), 1) if peaks else None,
                # the stretch since the previous checkpoint: its rate is today's, where the whole run's includes the
                # warm-up before learning_starts and every earlier attempt's machine load
                "recent_env_steps": self.num_timesteps - self.previous[0],
                "recent_seconds": wall - self.previous[1],
            }
            folder.save_checkpoint(self.model, str(manager.env_name), _eval_history(eval_callback), state)
            self.saved_at = self.num_timesteps
            self.previous = (self.num_timesteps, wall)

        def _on_step(self) -> bool:
            # SB3 calls on_step before it stores the step's transition: the checkpoint waits for the rollout's end
            self.due = self.due or self.n_calls % max(folder.cell.every // self.model.n_envs, 1) == 0
            if progress is not None and self.n_calls % max(PROGRESS_EVERY // self.model.n_envs, 1) == 0:
                progress(self.num_timesteps)
            return True

        def _on_rollout_end(self) -> None:
            if self.due:
                self._save()
                self.due = False
            if past(deadline):  # stop here, at a checkpoint of this very step: nothing trained so far is lost
                self._save()
                raise TimeLimitReached(f"{folder.cell.name}: the sweep's time limit, at {self.num_timesteps} env steps")

        def _on_training_end(self) -> None:
            self._save()
            if progress is not None:
                progress(self.num_timesteps)

    return SweepCallback()


def _continue_count(model: Any) -> None:
    """Make the model's next ``learn`` go on counting env steps (SB3's ``reset_num_timesteps=False``).

    rl-zoo3's ``learn`` calls ``model.learn(n)``, which restarts the count; the one-shot wrapper
    removes itself before training starts, so nothing of it is saved with the model.
    """
    setup = model._setup_learn

    def setup_once(total_timesteps, callback=None, reset_num_timesteps=True, tb_log_name="run", progress_bar=False):
        del model._setup_learn
        return setup(total_timesteps, callback, False, tb_log_name, progress_bar)

    model._setup_learn = setup_once


@contextlib.contextmanager
def _replaced(owner: type, name: str, make: Callable[[Callable], Callable]) -> Iterator[None]:
    original = owner.__dict__[name]
    setattr(owner, name, make(original))
    try:
        yield
    finally:
        setattr(owner, name, original)


@contextlib.contextmanager
def zoo_hooks(
    folder: CellFolder, progress: Callable[[int], None] | None = None, deadline: float | None = None
) -> Iterator[dict[str, Any]]:
    """Wrap rl-zoo3's ExperimentManager for ``folder``'s cell while the block runs; yields what the run reported.

    Past ``deadline`` (seconds since the epoch) the training checkpoints and raises :class:`TimeLimitReached`.
    """
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3.common.callbacks import EvalCallback

    cell = folder.cell
    report: dict[str, Any] = {}
    own_policy_kwargs = {k[len(POLICY_KWARG_PREFIX) :]: v for k, v in cell.params.items() if k.startswith(POLICY_KWARG_PREFIX)}

    def make_read(original: Callable) -> Callable:
        def read_hyperparameters(self):
            hyperparams, saved = original(self)
            if own_policy_kwargs:
                for key in own_policy_kwargs:
                    hyperparams.pop(POLICY_KWARG_PREFIX + key, None)
                    saved.pop(POLICY_KWARG_PREFIX + key, None)
                base = hyperparams.get("policy_kwargs", "dict()")
                base = base if isinstance(base, str) else repr(dict(base))
                merged = ", ".join(f"{key}={value}" for key, value in own_policy_kwargs.items())
                hyperparams["policy_kwargs"] = saved["policy_kwargs"] = f"dict({base}, {merged})"
            return hyperparams, saved

        return read_hyperparameters

    def make_learn(original: Callable) -> Callable:
        def learn(self, model):
            total = report["n_timesteps"] = int(self.n_timesteps)
            folder.update_status(n_timesteps=total)  # the budget, for `sweep status` before the first checkpoint
            evals = [c for c in self.callbacks if isinstance(c, EvalCallback)]
            if not evals:
                raise RuntimeError("rl-zoo3 made no EvalCallback for this cell: a sweep cell needs --eval-freq > 0")
            before: dict[str, Any] = {}  # the earlier attempts' record: their wall time and peak memory
            if self.continue_training:
                _restore_eval_history(evals[0], folder.evaluations())
                before = folder.checkpoint
                if model.num_timesteps >= total:
                    return None
                self.n_timesteps = total - model.num_timesteps
                _continue_count(model)
            callback = _make_callback(folder, self, evals[0], before, total, progress, deadline)
            self.callbacks.append(callback)
            for counted in (evals[0], callback):  # evaluations and checkpoints stay on the grid of env steps
                counted.n_calls = model.num_timesteps // model.n_envs
            return original(self, model)

        return learn

    with _replaced(ExperimentManager, "read_hyperparameters", make_read), _replaced(ExperimentManager, "learn", make_learn):
        yield report


@contextlib.contextmanager
def _output_to(path: Path) -> Iterator[None]:
    """Send this process's stdout and stderr (Python's and the C libraries') to the end of ``path``."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(path, "ab", buffering=0) as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def train_cell(
    folder: CellFolder,
    num_threads: int = 1,
    progress: Callable[[int], None] | None = None,
    log_output: bool = True,
    deadline: float | None = None,
) -> dict[str, Any]:
    """Train ``folder``'s cell to its budget, from its last checkpoint if it has one; return its status.

    Raises what the training raised, after recording it in ``status.json``.

    :param num_threads: torch threads (rl-zoo3's ``--num-threads``)
    :param progress: called with the env steps done, every few hundred steps
    :param log_output: send stdout/stderr to the cell's ``train.log`` (a whole process's output: for a
        worker process that runs one cell)
    :param deadline: the sweep's time limit, in seconds since the epoch: past it the training checkpoints at
        the end of its current step and stops, recorded as ``stopped`` (resumable as an interrupted cell); a
        cell whose turn comes after it does not start, and its folder is left as it was
    """
    import rl_zoo3.train

    import sb3_recurrent_offpolicy.zoo  # noqa: F401  (registers the algorithms without the start-up hook)

    if past(deadline):
        return folder.status
    attempts = int(folder.status.get("attempts", 0)) + 1
    folder.update_status(state="running", attempts=attempts, error=None, host=os.uname().nodename, started=time.time())
    model = folder.checkpoint_model()
    argv = ["rl_zoo3.train", *folder.cell.train_args(folder.path / "logs", num_threads, model)]
    saved_argv = sys.argv
    try:
        with contextlib.ExitStack() as stack:
            if log_output:
                stack.enter_context(_output_to(folder.path / "train.log"))
                print(f"==== attempt {attempts}: python -m {' '.join(argv)}", flush=True)
            report = stack.enter_context(zoo_hooks(folder, progress, deadline))
            sys.argv = argv
            rl_zoo3.train.train()
    except TimeLimitReached:
        return folder.update_status(state="stopped")
    except (KeyboardInterrupt, SystemExit):  # the sweep was stopped (Ray ends its workers with SIGTERM)
        folder.update_status(state="interrupted")
        raise
    except Exception as error:
        folder.update_status(state="failed", error="".join(traceback.format_exception(error)[-12:]))
        raise
    finally:
        sys.argv = saved_argv
    record = folder.checkpoint
    done = bool(record) and record["num_timesteps"] >= report.get("n_timesteps", np.inf)
    if not done:
        error = f"the training stopped at {record.get('num_timesteps', 0)} of {report.get('n_timesteps')} env steps"
        folder.update_status(state="failed", error=error)
        raise RuntimeError(f"{folder.cell.name}: {error}")
    return folder.update_status(
        state="done",
        num_timesteps=record["num_timesteps"],
        n_timesteps=record["n_timesteps"],
        wall_time=record["wall_time"],
        peak_rss_mb=record.get("peak_rss_mb"),
        error=None,
    )
