"""``python -m sb3_recurrent_offpolicy.sweep {run,status,report,export}``: the sweep runner's command line (docs/sweep.md)."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence

from sb3_recurrent_offpolicy.sweep.cells import (
    REPORT_KEYS,
    cells_from_spec,
    grid,
    override,
    parse_params,
    report_settings,
    select,
)


def _run_parser(commands: argparse._SubParsersAction) -> None:
    run = commands.add_parser(
        "run",
        help="train the cells algos x envs x variants x seeds (each as `python -m rl_zoo3.train` does), resumably",
        description="Train every unfinished cell; rerun the same command to resume after an interruption.",
    )
    run.add_argument(
        "--spec",
        help="sweep file (YAML): algos, envs, seeds, common settings and variants (options given here replace the file's)",
    )
    run.add_argument("--algos", nargs="+", help="rl-zoo3 algorithm names (rtd3 rsac rsacd td3 sac dqn ...)")
    run.add_argument("--envs", nargs="+", help="env ids")
    run.add_argument("--seeds", nargs="+", type=int, help="seeds")
    run.add_argument("-n", "--n-timesteps", type=int, help="env steps per cell (default: the YAML entry's)")
    run.add_argument("--conf-file", help="rl-zoo3 hyperparameter file (default: the algorithm's own)")
    run.add_argument(
        "--params",
        nargs="+",
        metavar="KEY:VALUE",
        help="overrides as rl-zoo3's --hyperparams (Python values); policy_kwargs.NAME:VALUE sets one policy kwarg",
    )
    run.add_argument("--env-kwargs", nargs="+", metavar="KEY:VALUE", help="env constructor kwargs, as rl-zoo3's --env-kwargs")
    run.add_argument(
        "--eval-env-kwargs",
        nargs="+",
        metavar="KEY:VALUE",
        help="the evaluation env's kwargs, as rl-zoo3's --eval-env-kwargs (split:\"'eval'\": meta-RL held-out tasks)",
    )
    run.add_argument("--variant", default="", help="a name for this setting (part of the cell folders' names)")
    run.add_argument("--eval-freq", type=int, help="env steps between evaluations (default 10000)")
    run.add_argument("--eval-episodes", type=int, help="deterministic episodes per evaluation (default 10)")
    run.add_argument(
        "--checkpoint-freq",
        type=int,
        help="env steps between checkpoints, a multiple of --eval-freq (0: each eval)",
    )
    run.add_argument(
        "--only",
        nargs="+",
        metavar="GLOB",
        help="train only the cells whose folder name (<algo>_<env>[_<variant>]_s<seed>) matches one of these patterns",
    )
    run.add_argument("--out", required=True, help="output directory, one folder per cell (shared by all nodes on a cluster)")
    run.add_argument("--cpus-per-run", type=float, default=1, help="CPUs per cell, also its torch threads (default 1)")
    run.add_argument("--gpus-per-run", type=float, default=0, help="GPUs per cell, e.g. 0.125 for 8 cells per GPU (default 0)")
    run.add_argument("--address", help="join this running Ray cluster (HOST:PORT or auto) instead of starting a local Ray")
    run.add_argument("--num-cpus", type=int, help="CPUs of the local Ray (default: all of the machine's)")
    run.add_argument("--max-retries", type=int, default=2, help="retries of a failing cell, each from its last checkpoint")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument(
        "--stop-after",
        type=parse_duration,
        metavar="DURATION",
        help="a time limit (2h30m, 45m, 90s or seconds): each running cell then checkpoints and stops, no other starts; "
        f"exit status {EXIT_STOPPED}; rerun the same command to resume",
    )


#: ``run``'s exit status when the time limit (``--stop-after``) left cells to train and none failed (sysexits' EX_TEMPFAIL)
EXIT_STOPPED = 75
_DURATION = re.compile(r"(?:(?P<h>\d+(?:\.\d+)?)h)?(?:(?P<m>\d+(?:\.\d+)?)m)?(?:(?P<s>\d+(?:\.\d+)?)s?)?")


def parse_duration(text: str) -> float:
    """Seconds in a duration such as ``2h30m``, ``1.5h``, ``45m``, ``90s`` or ``600`` (seconds)."""
    found = _DURATION.fullmatch(text.strip())
    seconds = sum(float(found[unit] or 0) * scale for unit, scale in (("h", 3600), ("m", 60), ("s", 1))) if found else 0.0
    if seconds <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive duration: give e.g. 2h30m, 45m, 90s or 600 (seconds)")
    return seconds


def _status_parser(commands: argparse._SubParsersAction) -> None:
    status = commands.add_parser(
        "status",
        help="a line per cell of a sweep's output directory: state, env steps, evaluations, time (while it runs, too)",
    )
    status.add_argument("out", help="the sweep's output directory")
    status.add_argument("--spec", help="the sweep file: its cells without a folder yet are listed as pending")
    status.add_argument("--only", nargs="+", metavar="GLOB", help="only the cells whose folder name matches (as run's --only)")


def _report_parser(commands: argparse._SubParsersAction) -> None:
    report = commands.add_parser(
        "report", help="write the tables (report.md) and learning curves (PNG) of a sweep's finished cells into its folder"
    )
    report.add_argument("out", help="the sweep's output directory")
    report.add_argument(
        "--spec",
        help="the sweep file: its `report:` settings (oracle, target, compare, random_episodes) are the defaults",
    )
    report.add_argument(
        "--oracle",
        nargs="+",
        metavar="ENV=ORACLE_ENV[:GROUP]",
        help="normalise ENV's returns against the same-budget cells of ORACLE_ENV (the best group, or GROUP)",
    )
    report.add_argument(
        "--target",
        nargs="+",
        metavar="ENV=VALUE",
        help="also report the env steps at which each seed's evaluation first reached VALUE on ENV",
    )
    report.add_argument("--random-episodes", type=int, help="episodes of uniform random actions for R_random (default 10)")
    report.add_argument(
        "--compare",
        nargs="+",
        metavar="DIR",
        help="other sweeps' folders whose finished cells join the tables of out's envs (and can be the oracle), "
        "labelled '<group> (<folder name>)'",
    )
    export = commands.add_parser(
        "export", help="copy each cell's small files (cell, status, evaluations) to DEST, which `report DEST` reads"
    )
    export.add_argument("out", help="the sweep's output directory")
    export.add_argument("dest", help="where to copy the summaries (e.g. a folder of the repository)")


def _read_spec(path: str) -> dict:
    import yaml

    try:
        with open(path) as file:
            spec = yaml.safe_load(file) or {}
    except FileNotFoundError:
        raise ValueError(f"no sweep file {path} (--spec)") from None
    if not isinstance(spec, dict):
        raise ValueError(f"the sweep file {path} must be a YAML mapping (algos, envs, seeds, ...)")
    return spec


#: a ``report:`` setting (a flag's name) -> the argument of ``write_report`` it is; what neither gives keeps that default
_WRITE_REPORT_ARGS = {"oracle": "oracles", "target": "targets", "compare": "compare", "random_episodes": "random_episodes"}


def _report_settings(args: argparse.Namespace) -> dict:
    """The report's settings: the sweep file's ``report:`` (``--spec``), each replaced by its flag where given."""
    settings = report_settings(_read_spec(args.spec)) if args.spec else {}
    for key in REPORT_KEYS:
        if getattr(args, key) is not None:
            settings[key] = getattr(args, key)
    return settings


#: the ``run`` options that set a Cell field of the same name (``None``: not given)
_CELL_OPTIONS = ("n_timesteps", "conf_file", "eval_freq", "eval_episodes", "checkpoint_freq")
#: the ``run`` options of KEY:VALUE pairs, each a Cell mapping of the same name
_PAIR_OPTIONS = ("params", "env_kwargs", "eval_env_kwargs")
#: the ``run`` options that span the grid
_GRID_OPTIONS = ("algos", "envs", "seeds")


def cells_to_run(args: argparse.Namespace) -> list:
    """The cells ``run`` trains: the command line's grid, or the sweep file's with the options given replacing its own."""
    given = {key: getattr(args, key) for key in _CELL_OPTIONS if getattr(args, key) is not None}
    given |= {key: parse_params(getattr(args, key)) for key in _PAIR_OPTIONS if getattr(args, key)}
    spans = {key: getattr(args, key) for key in _GRID_OPTIONS if getattr(args, key)}
    if args.spec:
        spec = _read_spec(args.spec)
        if args.variant:
            raise ValueError(f"--variant names a command-line grid's setting; the sweep file {args.spec} names its own")
        fixed = sorted({key for sub in spec.get("grids") or [] if isinstance(sub, dict) for key in spans if key in sub})
        if fixed:
            raise ValueError(f"the grids of {args.spec} set their own {', '.join(fixed)}: pick cells with --only instead")
        return override(cells_from_spec({**spec, **spans}), given)
    missing = [f"--{key}" for key in _GRID_OPTIONS if key not in spans]
    if missing:
        raise SystemExit(f"sweep run: give {', '.join(missing)} (or a sweep file with --spec)")
    variants = {args.variant: {}} if args.variant else None
    return grid(args.algos, args.envs, args.seeds, variants, **given)


def parser() -> argparse.ArgumentParser:
    """The command line's parser: ``run``, ``status``, ``report`` and ``export``."""
    top = argparse.ArgumentParser(prog="python -m sb3_recurrent_offpolicy.sweep", description=__doc__)
    commands = top.add_subparsers(dest="command", required=True)
    _run_parser(commands)
    _status_parser(commands)
    _report_parser(commands)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.command == "run":
        from sb3_recurrent_offpolicy.sweep.runner import run_sweep

        try:
            cells = select(cells_to_run(args), args.only)
        except ValueError as error:
            raise SystemExit(f"sweep run: {error}") from None
        try:
            statuses = run_sweep(
                cells,
                args.out,
                cpus_per_run=args.cpus_per_run,
                gpus_per_run=args.gpus_per_run,
                address=args.address,
                num_cpus=args.num_cpus,
                max_retries=args.max_retries,
                show_progress=not args.no_progress,
                stop_after=args.stop_after,
            )
        except KeyboardInterrupt:
            return 130
        states = [status.get("state") for status in statuses.values()]
        if all(state == "done" for state in states):
            return 0
        return 1 if "failed" in states else EXIT_STOPPED
    from sb3_recurrent_offpolicy.sweep.report import export, status_lines, write_report

    try:
        if args.command == "status":
            lines = status_lines(args.out, cells_from_spec(_read_spec(args.spec)) if args.spec else [], args.only)
            print("\n".join(lines) if lines else f"no cell folders under {args.out} yet")
            return 0
        if args.command == "export":
            copied, left_out = export(args.out, args.dest)
            print(f"exported {len(copied)} finished cells to {args.dest}")
            if left_out:
                print(f"left out {len(left_out)} unfinished: {', '.join(left_out)}")
            return 0
        write_report(args.out, **{_WRITE_REPORT_ARGS[key]: value for key, value in _report_settings(args).items()})
    except ValueError as error:
        raise SystemExit(f"sweep {args.command}: {error}") from None
    return 0


if __name__ == "__main__":
    sys.exit(main())
