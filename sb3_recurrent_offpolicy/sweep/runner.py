"""Run a sweep's cells as Ray tasks, on a local Ray sized to the machine or on a running Ray cluster.

Each pending cell is one Ray task in a fresh worker process (``max_calls=1``: a cell's torch
threads, seeds and patched rl-zoo3 never meet another cell's), asking for ``cpus_per_run`` CPUs and
``gpus_per_run`` GPUs (fractions pack several trainings onto one GPU, as the paper did). A failing
task is retried by Ray up to ``max_retries`` times, each attempt resuming from the cell's last
checkpoint; then the cell is recorded as failed and the others go on. Finished cells are skipped, so
rerunning the same command after an interruption continues where the sweep stopped. A time limit
(``stop_after``, for a sweep inside a job of limited wall time) stops each running cell at a checkpoint
of its current step and starts no cell after it, so the next run loses nothing.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import signal
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from sb3_recurrent_offpolicy.sweep.cells import Cell
from sb3_recurrent_offpolicy.sweep.training import CellFolder, train_cell

#: seconds between two refreshes of the console progress
REFRESH = 1.0


def check_algorithms(cells: Sequence[Cell]) -> None:
    """Fail early, naming the choices, on an algorithm rl-zoo3 does not know."""
    from rl_zoo3.utils import ALGOS

    import sb3_recurrent_offpolicy.zoo  # noqa: F401

    unknown = sorted({cell.algo for cell in cells} - set(ALGOS))
    if unknown:
        raise ValueError(f"Unknown rl-zoo3 algorithm(s) {unknown}: choose from {sorted(ALGOS)}")


def resolve_budget(cell: Cell) -> int | None:
    """The env steps ``cell`` trains for: its own ``n_timesteps``, else its rl-zoo3 entry's (``None`` if unknown)."""
    if cell.n_timesteps > 0:
        return cell.n_timesteps
    from rl_zoo3.exp_manager import ExperimentManager

    with tempfile.TemporaryDirectory() as logs, contextlib.redirect_stdout(io.StringIO()):
        manager = ExperimentManager(argparse.Namespace(), cell.algo, cell.env, logs, hyperparams=None, config=cell.conf_file)
        try:
            hyperparams, _ = manager.read_hyperparameters()
        except (ValueError, OSError, KeyError):
            return None  # the cell itself will fail with rl-zoo3's own error
    value = cell.params.get("n_timesteps", hyperparams.get("n_timesteps"))
    return int(float(eval(value, {}) if isinstance(value, str) else value)) if value is not None else None


def _pending(folder: CellFolder, budget: int | None) -> bool:
    """Whether the cell still has training to do (a finished cell whose budget grew has)."""
    status = folder.status
    if status.get("state") != "done":
        return True
    return budget is not None and budget > int(status.get("num_timesteps", 0))


def _cell_task(
    cwd: str, out: str, cell_data: dict[str, Any], num_threads: int, tracker: Any, deadline: float | None
) -> dict[str, Any]:
    """A Ray task: train one cell (in its own worker process) until ``deadline``, reporting progress to ``tracker``.

    It runs in the sweep command's working directory ``cwd``, so that relative paths (the output
    directory, hyperparameter files) mean what they meant where the command was typed.
    """
    if not os.path.isdir(cwd):
        raise FileNotFoundError(
            f"The sweep's working directory {cwd} does not exist on {os.uname().nodename}: run the sweep "
            "from a folder every node of the cluster sees (a shared file system)"
        )
    os.chdir(cwd)
    cell = Cell.from_json(cell_data)

    def progress(steps: int) -> None:
        tracker.update.remote(cell.name, steps)

    return train_cell(CellFolder(out, cell), num_threads=num_threads, progress=progress, deadline=deadline)


class _Progress:
    """A Ray actor holding the env steps done per cell, updated by the cells, read by the driver."""

    def __init__(self, steps: dict[str, int]) -> None:
        self.steps = dict(steps)

    def update(self, name: str, steps: int) -> None:
        self.steps[name] = steps

    def snapshot(self) -> dict[str, int]:
        return self.steps


def _start_ray(address: str | None, num_cpus: int | None) -> bool:
    """Connect to ``address`` or start a local Ray; return whether this call started it."""
    import ray

    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    return True


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _stop_on_signals() -> dict[int, Any]:
    """Make SIGTERM (a scheduler's stop, ``kill``) end the sweep as Ctrl-C does: cleanly, with Ray shut down.

    Installed after ``ray.init``, which sets a SIGTERM handler of its own. SIGINT too where it is
    ignored (a background job of a non-interactive shell). Returns the handlers it replaced.
    """
    previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _interrupt)}
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, _interrupt)
    return previous


def _check_resources(cpus_per_run: float, gpus_per_run: float) -> None:
    import ray

    resources = ray.cluster_resources()
    for name, need in (("CPU", cpus_per_run), ("GPU", gpus_per_run)):
        have = resources.get(name, 0)
        if need > have:
            raise ValueError(
                f"Each cell asks for {need} {name}s but the Ray cluster has {have}: lower --{name.lower()}s-per-run "
                "or add machines with `ray start --address=...`."
            )


def run_sweep(
    cells: Sequence[Cell],
    out: str | Path,
    cpus_per_run: float = 1,
    gpus_per_run: float = 0,
    address: str | None = None,
    num_cpus: int | None = None,
    max_retries: int = 2,
    show_progress: bool = True,
    stop_after: float | None = None,
) -> dict[str, dict[str, Any]]:
    """Train every unfinished cell of ``cells`` under ``out``; return each cell's status by name.

    :param cells: the sweep's cells
    :param out: the output directory, one folder per cell (on a cluster: a folder every node sees)
    :param cpus_per_run: CPUs per cell (also its torch threads, at least 1)
    :param gpus_per_run: GPUs per cell (0.125: eight cells share one GPU)
    :param address: a running Ray cluster's address; ``None`` starts a local Ray
    :param num_cpus: CPUs of the local Ray (``None``: all of the machine's)
    :param max_retries: attempts after the first, per cell, each resuming from its last checkpoint
    :param show_progress: a progress bar (cells done / running / failed / pending, env steps, ETA)
    :param stop_after: a time limit in seconds from now (``None``: none): past it each running cell checkpoints
        at the end of its current env step and stops (state ``stopped``), and no other cell starts; rerunning
        resumes them
    """
    if stop_after is not None and stop_after <= 0:
        raise ValueError(f"stop_after must be a positive number of seconds, not {stop_after}")
    deadline = time.time() + stop_after if stop_after is not None else None
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    check_algorithms(cells)
    with _sweep_lock(out):
        folders = [CellFolder(out, cell) for cell in cells]
        for folder in folders:
            folder.claim()
            folder.mark_interrupted_if_running()  # no other sweep runs here: an earlier one was stopped hard
        budgets = {folder.cell.name: resolve_budget(folder.cell) for folder in folders}
        todo = [folder for folder in folders if _pending(folder, budgets[folder.cell.name])]
        statuses = {folder.cell.name: folder.status for folder in folders}
        print(f"sweep {out}: {len(cells)} cells, {len(cells) - len(todo)} finished, {len(todo)} to train")
        if not todo:
            return statuses

        try:
            import ray
        except ImportError as error:
            raise ImportError('The sweep runner needs Ray: pip install "sb3-recurrent-offpolicy[sweep]"') from error

        started = _start_ray(address, num_cpus)
        previous = _stop_on_signals()
        try:
            _check_resources(cpus_per_run, gpus_per_run)
            done_steps = {f.cell.name: int(f.checkpoint.get("num_timesteps", 0)) for f in folders}
            tracker = ray.remote(num_cpus=0)(_Progress).remote(done_steps)
            task = ray.remote(max_calls=1)(_cell_task)
            refs = {
                task.options(
                    num_cpus=cpus_per_run,
                    num_gpus=gpus_per_run,
                    max_retries=max_retries,
                    retry_exceptions=True,
                    name=folder.cell.name,
                ).remote(os.getcwd(), str(out), folder.cell.to_json(), max(1, int(cpus_per_run)), tracker, deadline): folder
                for folder in todo
            }
            total = sum(budgets[f.cell.name] or 0 for f in folders)
            _wait(refs, tracker, statuses, done_steps, total, show_progress)
        except KeyboardInterrupt:
            print(f"\ninterrupted: rerun the same command to resume each cell from its last checkpoint (under {out})")
            raise
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
            if started:
                ray.shutdown()
            for folder in todo:  # the workers are gone: `sweep status` must not say running
                folder.mark_interrupted_if_running()
        left = [name for name, status in statuses.items() if status.get("state") != "done"]
        failed = [name for name in left if statuses[name].get("state") == "failed"]
        stopped = [name for name in left if name not in failed]
        print(
            f"sweep {out}: {len(cells) - len(left)} of {len(cells)} cells finished"
            + (f"; failed: {failed}" if failed else "")
            + (f"; stopped or not started at the time limit (rerun the same command to resume): {stopped}" if stopped else "")
        )
        return statuses


LOCK_FILE = ".sweep.lock"


@contextlib.contextmanager
def _sweep_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.sweep.lock`` while a sweep runs there: two sweeps training the same cells would spoil them."""
    lock, me = out / LOCK_FILE, {"host": os.uname().nodename, "pid": os.getpid(), **_process_identity(os.getpid())}
    holder = sweep_holder(out)
    if holder is not None:
        raise RuntimeError(
            f"Another sweep runs in {out} (pid {holder.get('pid')} on {holder.get('host')}): wait for it or stop it. "
            f"If it is gone (it ran on another machine, since shut down), delete {lock}."
        )
    lock.write_text(json.dumps(me))
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)


def sweep_holder(out: str | Path) -> dict[str, Any] | None:
    """The sweep that holds ``out``'s lock (its ``host`` and ``pid``), or ``None`` where no sweep can be running there.

    A lock left by a process of this machine that is gone (killed, the machine restarted) holds nothing, even where
    its pid now belongs to another process (pids are reused, soonest after a restart): the lock records the boot and
    the process's start time where Linux's /proc has them. One taken on another machine is assumed held, since its
    process cannot be checked from here.
    """
    lock = Path(out) / LOCK_FILE
    if not lock.is_file():
        return None
    holder = json.loads(lock.read_text() or "{}")
    if holder.get("host") != os.uname().nodename:
        return holder
    pid = int(holder.get("pid", -1))
    now = _process_identity(pid) if _pid_alive(pid) else None
    if now is None or any(key in holder and key in now and holder[key] != now[key] for key in ("boot", "started")):
        return None
    return holder


def _process_identity(pid: int) -> dict[str, str]:
    """What tells process ``pid`` apart from a later one given the same pid: this boot's id and the process's start
    time (clock ticks after boot), from /proc; empty where /proc lacks them (not Linux)."""
    identity = {}
    with contextlib.suppress(OSError):
        identity["boot"] = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    with contextlib.suppress(OSError, IndexError):  # field 22 of stat, counted after the parenthesised command name
        identity["started"] = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    return identity


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return pid > 0


def _wait(
    refs: dict[Any, CellFolder],
    tracker: Any,
    statuses: dict[str, dict[str, Any]],
    done_steps: dict[str, int],
    total: int,
    show_progress: bool,
) -> None:
    """Collect the tasks as they end, recording failures, while a progress bar shows the sweep."""
    import ray
    from tqdm.auto import tqdm

    initial = sum(done_steps.values())
    interactive = sys.stderr.isatty()  # a log file gets a line every 30 s, a terminal a refreshed bar
    bar = tqdm(
        total=total or None,
        initial=initial,
        unit="step",
        disable=not show_progress,
        dynamic_ncols=True,
        mininterval=REFRESH if interactive else 30.0,
    )
    n_done = len(statuses) - len(refs)
    n_failed, waiting = 0, dict(refs)
    while waiting:
        ready, _ = ray.wait(list(waiting), num_returns=1, timeout=REFRESH)
        for ref in ready:
            folder = waiting.pop(ref)
            name = folder.cell.name
            try:
                statuses[name] = ray.get(ref)
                state = statuses[name].get("state")
                if state == "done":
                    n_done += 1
                    steps, wall = statuses[name]["num_timesteps"], statuses[name]["wall_time"]
                    bar.write(f"done    {name}: {steps} env steps, {wall:.0f} s")
                elif state == "stopped":
                    steps = folder.checkpoint.get("num_timesteps", 0)
                    bar.write(f"stopped {name} at the time limit: checkpoint at {steps} env steps")
                else:  # its turn came after the time limit
                    bar.write(f"not started {name}: the time limit had passed")
            except ray.exceptions.RayError as error:
                cause = getattr(error, "cause", None) or error
                # the worker recorded its traceback; a crashed worker (killed, out of memory) could not
                error_text = folder.status.get("error") or f"{type(cause).__name__}: {cause}"
                statuses[name] = folder.update_status(state="failed", error=error_text)
                n_failed += 1
                bar.write(
                    f"FAILED  {name} after {statuses[name].get('attempts', '?')} attempt(s): {type(cause).__name__}: {cause}"
                )
        steps = ray.get(tracker.snapshot.remote())
        running = sum(steps.get(f.cell.name, 0) > done_steps.get(f.cell.name, 0) for f in waiting.values())
        bar.set_postfix_str(f"cells done {n_done} running {running} failed {n_failed} pending {len(waiting) - running}", False)
        bar.update(sum(steps.values()) - bar.n)  # redraws at most every mininterval
    bar.close()
