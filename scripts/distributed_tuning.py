"""Distributed tuning: several rl-zoo3 workers run at the same time and share one optuna study.

Each worker is an ordinary ``python -m rl_zoo3.train --algo rtd3 --env PendulumV-v0 -optimize``
process given the same ``--storage`` and ``--study-name`` (and its own ``--seed``, so that the
workers do not propose the same trials); on several machines, start the same command on each,
pointing at one database server. The script starts the workers together, waits for them, then
reads the study back and shows that trials of different workers ran concurrently.

usage::

    python scripts/distributed_tuning.py --storage journal    # a file: optuna's journal storage (study.log)
    python scripts/distributed_tuning.py --storage sqlite     # a file: sqlite:///study.db (locks under heavy load)
    python scripts/distributed_tuning.py --storage postgres   # a PostgreSQL server started here, and stopped at the end
    python scripts/distributed_tuning.py --storage postgresql://user:password@host:5432/optuna   # an existing server

PostgreSQL needs the server binaries (``initdb``, ``pg_ctl``; Debian: ``apt-get install postgresql``)
and a driver: ``pip install "psycopg[binary]"`` (psycopg 3, what SQLAlchemy 2.1+ uses for a plain
``postgresql://`` URL; SQLAlchemy 2.0 uses psycopg2 for it), or ``pip install psycopg2-binary`` with a
``postgresql+psycopg2://`` URL.

By default the trials are tiny (a few hundred steps, small networks, a narrowed ``search_space``)
so that the demonstration takes a minute on a CPU; ``--full-search-space`` searches every factor
and ``--steps`` sets the budget per trial.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

#: narrows the sampler to small, fast networks for the demonstration (see docs/tuning.md)
DEMO_SEARCH_SPACE = (
    "dict(rnn_hidden_size=[16, 32], net_arch=['small'], batch_size=[16], context_length=[5, 16, -1], train_ratio=[0.5])"
)
POSTGRES_USER = "postgres"


def worker_command(args: argparse.Namespace, storage: str, seed: int) -> list[str]:
    """The rl-zoo3 command line of one worker."""
    # learning_starts >= one episode (200 steps on Pendulum): a whole-episode window (context_length -1) needs a finished one
    hyperparams = ["learning_starts:200"] + ([] if args.full_search_space else [f"search_space:{DEMO_SEARCH_SPACE}"])
    return [
        sys.executable, "-m", "rl_zoo3.train", "--algo", args.algo, "--env", args.env, "-optimize",
        "--storage", storage, "--study-name", args.study_name, "--n-trials", str(args.trials_per_worker),
        "--sampler", "tpe", "--pruner", "median", "-n", str(args.steps), "--n-evaluations", "1",
        "--eval-episodes", "1", "--num-threads", "1", "--no-optim-plots", "--seed", str(seed),
        "-f", str(Path(args.out, "logs")), "--hyperparams", *hyperparams,
    ]  # fmt: skip


def run_workers(args: argparse.Namespace, storage: str) -> None:
    """Start the workers at once, wait for all; raise if one failed (its log is printed)."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    workers = []
    for index in range(args.workers):
        log = open(out / f"worker{index}.log", "w")  # noqa: SIM115 (closed below)
        command = worker_command(args, storage, seed=args.seed + index)
        workers.append((subprocess.Popen(command, cwd=out, stdout=log, stderr=subprocess.STDOUT), log))
        print(f"worker {index} started: {' '.join(command)}", flush=True)
    failed = []
    for index, (process, log) in enumerate(workers):
        process.wait()
        log.close()
        if process.returncode != 0:
            failed.append(index)
    for index in failed:
        print((out / f"worker{index}.log").read_text()[-4000:], file=sys.stderr)
    if failed:
        raise SystemExit(f"worker(s) {failed} failed")


def _optuna_storage(storage: str):
    import optuna

    if storage.endswith(".log"):
        return optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(storage))
    return storage


def create_study(storage: str, study_name: str) -> None:
    """Create the study (and an RDB's schema) once, before the workers start.

    Workers that all find an empty database race to create optuna's tables and one of them fails
    (PostgreSQL: duplicate key on ``studydirection``); each worker then loads the study (rl-zoo3
    uses ``load_if_exists=True``). This is ``optuna create-study --storage URL --study-name NAME
    --direction maximize`` on the command line.
    """
    import optuna

    optuna.create_study(storage=_optuna_storage(storage), study_name=study_name, direction="maximize", load_if_exists=True)


def load_study(storage: str, study_name: str):
    import optuna

    return optuna.load_study(study_name=study_name, storage=_optuna_storage(storage))


def report(storage: str, study_name: str) -> int:
    """Print the study's trials; return how many pairs of trials ran at overlapping times (concurrently)."""
    study = load_study(storage, study_name)
    trials = [t for t in study.trials if t.datetime_start is not None and t.datetime_complete is not None]
    print(f"study {study_name!r}: {len(study.trials)} trials, {len(trials)} finished")
    for trial in trials:
        print(
            f"  trial {trial.number}: {trial.state.name:8s} value={trial.value} start={trial.datetime_start:%H:%M:%S.%f} "
            f"end={trial.datetime_complete:%H:%M:%S.%f} context_length={trial.params.get('context_length')} "
            f"history_inputs={trial.params.get('history_inputs')}"
        )
    overlaps = sum(
        a.datetime_start < b.datetime_complete and b.datetime_start < a.datetime_complete
        for i, a in enumerate(trials)
        for b in trials[i + 1 :]
    )
    # one worker runs its trials one after the other: overlapping trials come from different workers
    print(f"concurrent trial pairs (ran by different workers at the same time): {overlaps}")
    if study.best_trial is not None:
        print(f"best trial {study.best_trial.number}: value {study.best_value} params {study.best_trial.params}")
    return overlaps


def postgres_scheme() -> str:
    """The URL scheme for the installed driver: plain ``postgresql`` where SQLAlchemy's default driver is there."""
    import importlib.util

    import sqlalchemy

    plain_is_psycopg3 = tuple(int(p) for p in sqlalchemy.__version__.split(".")[:2]) >= (2, 1)
    for module, driver in (("psycopg", "psycopg"), ("psycopg2", "psycopg2")):
        if importlib.util.find_spec(module) is not None:
            return "postgresql" if plain_is_psycopg3 == (driver == "psycopg") else f"postgresql+{driver}"
    raise SystemExit('no PostgreSQL driver: pip install "psycopg[binary]" (or psycopg2-binary)')


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _as_server_user(command: list[str]) -> list[str]:
    """PostgreSQL refuses to run as root: run its commands as the ``postgres`` system user then."""
    return ["runuser", "-u", POSTGRES_USER, "--", *command] if os.geteuid() == 0 else command


def _check(command: list[str], cwd: Path) -> None:
    result = subprocess.run(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({result.returncode}):\n{result.stdout}")


@contextlib.contextmanager
def local_postgres(database: str = "optuna") -> Iterator[str]:
    """A throwaway PostgreSQL server on 127.0.0.1 (data in a temporary folder); yields its URL; stops it at exit."""
    for binary in ("initdb", "pg_ctl"):
        if shutil.which(binary) is None:
            raise SystemExit(f"{binary} not found: install the PostgreSQL server (Debian: apt-get install postgresql)")
    root = Path(tempfile.mkdtemp(prefix="optuna-postgres-"))
    data, port = root / "data", _free_port()
    if os.geteuid() == 0:
        shutil.chown(root, POSTGRES_USER)
    started = False
    try:
        _check(_as_server_user(["initdb", "-D", str(data), "-U", POSTGRES_USER, "-A", "trust", "-E", "UTF8"]), root)
        options = f"-p {port} -k {root} -c listen_addresses=127.0.0.1"
        _check(
            _as_server_user(["pg_ctl", "-D", str(data), "-l", str(root / "server.log"), "-o", options, "-w", "start"]), root
        )
        started = True
        print(f"PostgreSQL started on 127.0.0.1:{port} (data {data})", flush=True)
        _check(["createdb", "-h", "127.0.0.1", "-p", str(port), "-U", POSTGRES_USER, database], root)
        yield f"{postgres_scheme()}://{POSTGRES_USER}@127.0.0.1:{port}/{database}"
    finally:
        if started:
            _check(_as_server_user(["pg_ctl", "-D", str(data), "-m", "fast", "-w", "stop"]), root)
            print("PostgreSQL stopped", flush=True)
        shutil.rmtree(root, ignore_errors=True)


@contextlib.contextmanager
def open_storage(kind: str, out: Path) -> Iterator[str]:
    """The ``--storage`` value all workers get."""
    if kind == "postgres":
        with local_postgres() as url:
            yield url
    elif kind == "journal":
        yield str(out.resolve() / "study.log")
    elif kind == "sqlite":
        yield f"sqlite:///{out.resolve() / 'study.db'}"
    else:
        yield kind  # an RDB URL (postgresql://..., mysql://...) or a path ending in .log


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--storage", default="journal", help="journal, sqlite, postgres, or an optuna storage URL / .log path")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trials-per-worker", type=int, default=2)
    parser.add_argument("--algo", default="rtd3")
    parser.add_argument("--env", default="PendulumV-v0")
    parser.add_argument("--steps", type=int, default=400, help="env steps per trial")
    parser.add_argument("--study-name", default="distributed-demo")
    parser.add_argument("--seed", type=int, default=0, help="worker i gets seed + i")
    parser.add_argument("--full-search-space", action="store_true", help="search every factor (slow trials)")
    parser.add_argument("--out", default="distributed_tuning", help="folder of the logs and file storages")
    args = parser.parse_args(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    start = time.time()
    with open_storage(args.storage, Path(args.out)) as storage:
        create_study(storage, args.study_name)
        run_workers(args, storage)
        overlaps = report(storage, args.study_name)
    print(f"done in {time.time() - start:.0f}s")
    return 0 if overlaps > 0 or args.workers < 2 else 1


if __name__ == "__main__":
    sys.exit(main())
