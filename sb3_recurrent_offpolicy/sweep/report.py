"""The report of a sweep: a markdown table per env and learning curves, from the cells' folders.

Protocol (Ni et al. 2022): a seed's final return is the mean of its evaluation curve over the last
20 % of its budget; a row is one group (algorithm, or algorithm and variant) at one budget, with the
mean and standard deviation over its seeds. The normalised score is
``(R - R_random) / (R_oracle - R_random)``, with ``R_random`` the mean return of uniform random
actions on the env as its cells evaluate it (their evaluation env kwargs) and ``R_oracle`` the
final return of the oracle env's cells trained for the same budget (the best group there, or the
one named). On tasks with a success metric (``is_success``), the success rate is reported beside
the return. Cells of other sweeps can join the tables as a comparison (``compare``): their rows are
labelled with their sweep's folder, so that two sweeps' settings of one algorithm never merge into
one row.
"""

from __future__ import annotations

import ast
import re
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sb3_recurrent_offpolicy.sweep.cells import CELL_FILE, Cell, matches, parse_pairs, read_cell
from sb3_recurrent_offpolicy.sweep.runner import sweep_holder
from sb3_recurrent_offpolicy.sweep.training import CHECKPOINT_FILE, EVALUATIONS_FILE, STATUS_FILE, read_json, write_json

REPORT_FILE = "report.md"
RANDOM_FILE = "random_returns.json"
#: the share of the budget at the end whose evaluations make the final return
FINAL_SHARE = 0.2


@dataclass
class Run:
    """One finished cell: its evaluation curve and costs."""

    cell: Cell
    budget: int
    timesteps: np.ndarray
    returns: np.ndarray  # mean evaluation return per evaluation
    successes: np.ndarray | None
    wall_time: float
    peak_rss_mb: float | None = None  # the training process's peak resident memory (cells run before it was recorded: None)
    source: str = ""  # the compared sweep's folder name ("": the reported sweep's own cell)

    @property
    def group(self) -> str:
        """The row label: the cell's group, with the compared sweep it comes from."""
        return f"{self.cell.group} ({self.source})" if self.source else self.cell.group

    def final(self, curve: np.ndarray | None = None) -> float:
        """Mean of ``curve`` (the returns) over the evaluations in the last 20 % of the budget."""
        curve = self.returns if curve is None else curve
        return float(curve[self.timesteps >= (1 - FINAL_SHARE) * self.budget].mean())

    def first_reaching(self, value: float) -> int | None:
        """The env steps of the first evaluation whose mean return reached ``value`` (``None``: never)."""
        hits = np.flatnonzero(self.returns >= value)
        return int(self.timesteps[hits[0]]) if len(hits) else None


@dataclass
class Row:
    """The seeds of one group at one budget on one env."""

    env: str
    group: str
    budget: int
    runs: list[Run] = field(default_factory=list)

    @property
    def finals(self) -> np.ndarray:
        return np.array([run.final() for run in self.runs])


def _finished(folder: Path, status: dict[str, Any]) -> bool:
    """Whether the cell in ``folder`` (its ``status.json`` read as ``status``) trained to its budget."""
    return status.get("state") == "done" and (folder / EVALUATIONS_FILE).is_file()


def _cell_folders(out: Path) -> list[tuple[Path, Cell]]:
    """The cell folders under ``out`` (sorted) with their cells; other folders are skipped."""
    if not out.is_dir():
        raise ValueError(f"{out} is not a folder: give a sweep's output directory (--out of sweep run) or an exported copy")
    found = ((folder, read_cell(folder)) for folder in sorted(p for p in out.iterdir() if p.is_dir()))
    return [(folder, cell) for folder, cell in found if cell is not None]


def load_runs(out: Path, source: str = "") -> tuple[list[Run], list[str]]:
    """The finished cells under ``out`` (labelled ``source``), and a line per unfinished one."""
    runs, unfinished = [], []
    swept = sweep_holder(out) is not None
    for folder, cell in _cell_folders(out):
        status = read_json(folder / STATUS_FILE)
        if not _finished(folder, status):
            unfinished.append(status_line(folder, cell, status, swept))
            continue
        with np.load(folder / EVALUATIONS_FILE) as data:
            successes = data["successes"].mean(axis=1) if "successes" in data else None
            runs.append(
                Run(
                    cell,
                    int(status["n_timesteps"]),
                    data["timesteps"],
                    data["results"].mean(axis=1),
                    successes,
                    status["wall_time"],
                    status.get("peak_rss_mb"),
                    source,
                )
            )
    return runs, unfinished


def rows_of(runs: Sequence[Run]) -> dict[str, list[Row]]:
    """env -> its rows, ordered by group then budget."""
    rows: dict[tuple[str, str, int], Row] = {}
    for run in runs:
        key = (run.cell.env, run.group, run.budget)
        rows.setdefault(key, Row(*key)).runs.append(run)
    by_env: dict[str, list[Row]] = {}
    for key in sorted(rows):
        by_env.setdefault(key[0], []).append(rows[key])
    return by_env


def random_return(env_id: str, episodes: int, cache: Path, env_kwargs: Mapping[str, Any] | None = None) -> float:
    """Mean return of uniform random actions on ``env_id`` over ``episodes`` seeded episodes (cached in ``cache``).

    ``env_kwargs``: the env's keyword arguments as the cells evaluate it (:func:`evaluation_kwargs`); a meta-RL
    env evaluated on its held-out tasks (``split="eval"``) scores differently at random than on its train tasks.
    """
    import gymnasium as gym

    import zoo_envs  # noqa: F401  (registers the package's env ids)

    env_kwargs = dict(env_kwargs or {})
    known = read_json(cache)
    key = " ".join(filter(None, (env_id, made_as(env_kwargs), f"x{episodes}")))
    if key not in known:
        env = gym.make(env_id, **env_kwargs)
        env.action_space.seed(0)
        total = []
        for episode in range(episodes):
            env.reset(seed=episode)
            done, ret = False, 0.0
            while not done:
                _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
                ret, done = ret + float(reward), terminated or truncated
            total.append(ret)
        env.close()
        known[key] = float(np.mean(total))
        write_json(cache, known)
    return known[key]


def made_as(env_kwargs: Mapping[str, Any]) -> str:
    """``env_kwargs`` as written in the report and its cache: ``split='eval'`` (``""``: none)."""
    return ", ".join(f"{key}={value!r}" for key, value in sorted(env_kwargs.items()))


def evaluation_kwargs(env: str, rows: Sequence[Row]) -> dict[str, Any]:
    """The keyword arguments ``env``'s cells evaluate it with, as Python values.

    rl-zoo3 makes the evaluation env with ``--eval-env-kwargs``, or with ``--env-kwargs`` when there are none
    (an entry's own YAML ``env_kwargs`` are not in the cells and not seen here). The random-action return is
    measured on that env, so all the cells normalised against it must agree.
    """
    made = {tuple(sorted((run.cell.eval_env_kwargs or run.cell.env_kwargs).items())) for row in rows for run in row.runs}
    if len(made) > 1:
        found = "; ".join(", ".join(f"{k}={v}" for k, v in kwargs) or "no kwargs" for kwargs in sorted(made))
        raise ValueError(
            f"The cells of {env} evaluate it with different env kwargs ({found}), so no one random-action return "
            "normalises them: report them from separate sweep folders (or give them the same eval_env_kwargs)"
        )
    return {key: _literal(env, key, value) for key, value in (made.pop() if made else ())}


def _literal(env: str, key: str, expression: str) -> Any:
    """One env kwarg's value (a Python expression, as rl-zoo3 takes it) as the value itself."""
    try:
        return ast.literal_eval(expression)
    except (ValueError, SyntaxError) as error:
        raise ValueError(
            f"The env kwarg {key}={expression} of {env}'s cells is not a Python literal, so the report cannot make "
            "the env to measure its random-action return: give it as a literal (a number, string, list or dict)"
        ) from error


def _oracle_return(rows: Sequence[Row], budget: int, group: str | None) -> tuple[float, str] | None:
    """The oracle env's final return at ``budget``: the named group's, else the best group's (mean over seeds)."""
    candidates = [row for row in rows if row.budget == budget and (group is None or row.group == group)]
    if not candidates:
        return None
    best = max(candidates, key=lambda row: row.finals.mean())
    return float(best.finals.mean()), best.group


def _fmt_return(value: float, like: float | None = None) -> str:
    """One decimal, two for returns under 10 in size (the credit-assignment tasks score 0 to 5).

    ``like``: the value whose size decides the decimals (a standard deviation is written as its mean).
    """
    return f"{value:.2f}" if abs(value if like is None else like) < 10 else f"{value:.1f}"


def _fmt_steps(steps: float) -> str:
    if not steps:
        return "0"
    return f"{steps / 1e6:.3g}M" if steps >= 1e6 else f"{steps / 1e3:.3g}k"


def _fmt_time(seconds: float) -> str:
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def _fmt_memory(mib: float) -> str:
    return f"{mib / 1024:.1f} GiB" if mib >= 1024 else f"{mib:.0f} MiB"


def env_table(env: str, rows: Sequence[Row], oracle: tuple[list[Row], str | None, float] | None, target: float | None) -> str:
    """The markdown table of one env."""
    head = ["agent", "seeds", "env steps", "final return", "per seed"]
    if any(run.successes is not None for row in rows for run in row.runs):
        head.append("final success")
    if oracle is not None:
        head += ["normalised", "per seed (normalised)", "oracle"]
    if target is not None:
        head.append(f"env steps to {target:g} (per seed)")
    head += ["wall time per run", "env steps/s"]
    if any(run.peak_rss_mb is not None for row in rows for run in row.runs):
        head.append("peak memory")
    lines = [f"| {' | '.join(head)} |", f"|{'---|' * len(head)}"]
    for row in rows:
        finals = row.finals
        cells = [
            row.group,
            str(len(row.runs)),
            _fmt_steps(row.budget),
            f"{_fmt_return(finals.mean())} ± {_fmt_return(finals.std(), finals.mean())}",
        ]
        cells.append(", ".join(_fmt_return(value) for value in finals))
        if "final success" in head:
            rates = [run.final(run.successes) for run in row.runs if run.successes is not None]
            cells.append(f"{np.mean(rates):.2f} ± {np.std(rates):.2f}" if rates else "")
        if oracle is not None:
            oracle_rows, oracle_group, r_random = oracle
            found = _oracle_return(oracle_rows, row.budget, oracle_group)
            if found is None:
                cells += ["", "", "no oracle at this budget"]
            else:
                r_oracle, name = found
                norm = (finals - r_random) / (r_oracle - r_random)
                cells += [
                    f"{norm.mean():.2f} ± {norm.std():.2f}",
                    ", ".join(f"{n:.2f}" for n in norm),
                    f"{name} {_fmt_return(r_oracle)}",
                ]
        if target is not None:
            reached = [run.first_reaching(target) for run in row.runs]
            cells.append(", ".join("never" if r is None else _fmt_steps(r) for r in reached))
        walls = np.array([run.wall_time for run in row.runs])
        cells += [_fmt_time(walls.mean()), f"{np.mean([row.budget / w for w in walls]):.0f}"]
        if "peak memory" in head:
            peaks = [run.peak_rss_mb for run in row.runs if run.peak_rss_mb is not None]
            cells.append(_fmt_memory(max(peaks)) if peaks else "")
        lines.append(f"| {' | '.join(cells)} |")
    return "\n".join(lines)


def plot_env(env: str, rows: Sequence[Row], path: Path, r_random: float | None) -> None:
    """Learning curves of one env: per row the mean over seeds and a band of one standard deviation."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for row in rows:
        length = min(len(run.returns) for run in row.runs)
        steps = row.runs[0].timesteps[:length]
        curves = np.stack([run.returns[:length] for run in row.runs])
        mean, std = curves.mean(axis=0), curves.std(axis=0)
        seeds = f"{len(row.runs)} seed" + ("s" if len(row.runs) > 1 else "")
        ax.plot(steps, mean, label=f"{row.group}, {_fmt_steps(row.budget)} ({seeds})")
        ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
    if r_random is not None:
        ax.axhline(r_random, color="grey", ls=":", label="random actions")
    episodes = rows[0].runs[0].cell.eval_episodes
    ax.set(title=env, xlabel="env steps", ylabel=f"deterministic evaluation return ({episodes} episodes)")
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda steps, _: _fmt_steps(steps)))
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _file_name(env: str) -> str:
    return "curves_" + re.sub(r"[^A-Za-z0-9_.-]", "_", env) + ".png"


def _compared_runs(out: Path, compare: Sequence[str | Path]) -> list[Run]:
    """The finished cells of the sweeps in ``compare``, each labelled with its folder's name."""
    runs: list[Run] = []
    seen = [out]
    for folder in map(Path, compare):
        for other in seen:
            if folder.resolve() == other.resolve() or folder.name == other.name:
                raise ValueError(
                    f"compare: {folder} and {other} would label their rows alike ({folder.name!r}); compare a folder "
                    "once, and copy one of two same-named sweeps to a folder of another name"
                )
        seen.append(folder)
        runs += load_runs(folder, source=folder.name)[0]
    return runs


def write_report(
    out: str | Path,
    oracles: Sequence[str] = (),
    targets: Sequence[str] = (),
    random_episodes: int = 10,
    compare: Sequence[str | Path] = (),
) -> str:
    """Write ``report.md`` and one ``curves_<env>.png`` per env into ``out``; return the markdown.

    :param oracles: ``ENV=ORACLE_ENV`` or ``ENV=ORACLE_ENV:GROUP`` (normalise ENV against ORACLE_ENV's cells)
    :param targets: ``ENV=VALUE`` (report the env steps at which each seed first reached VALUE)
    :param random_episodes: episodes of random actions that estimate ``R_random``
    :param compare: other sweeps' folders whose finished cells join the tables of the envs ``out`` has
        and can be the oracle, labelled ``<group> (<folder name>)`` (e.g. the baselines a variant sweep is
        measured against); their other envs get no table
    """
    out = Path(out)
    runs, unfinished = load_runs(out)
    if not runs:
        raise ValueError(
            f"No finished cell under {out}: run the sweep first (python -m sb3_recurrent_offpolicy.sweep run ...)"
        )
    own_envs = {run.cell.env for run in runs}
    by_env = rows_of(runs + _compared_runs(out, compare))
    oracle_of = {
        env: value.partition(":") for env, value in parse_pairs(oracles, "=", "ENV=ORACLE_ENV[:GROUP] (--oracle)").items()
    }
    target_of = {env: float(value) for env, value in parse_pairs(targets, "=", "ENV=VALUE (--target)").items()}
    sections = [f"# Sweep {out.name}", ""]
    sections.append(
        f"Final return: mean of each seed's evaluation curve over the last {FINAL_SHARE:.0%} of its budget; "
        "mean ± std over seeds. Wall time and env steps/s: per run, of the training up to its last checkpoint."
        + (
            " Peak memory: the largest resident memory of a training process over the row's runs."
            if any(run.peak_rss_mb is not None for run in runs)
            else ""
        )
    )
    if compare:
        names = ", ".join(Path(folder).name for folder in compare)
        sections += ["", f"Compared: the finished cells of {names}, labelled with their folder's name."]
    for env, rows in by_env.items():
        if env not in own_envs:
            continue
        oracle = None
        r_random = None
        if env in oracle_of:
            oracle_env, _, group = oracle_of[env]
            made_with = evaluation_kwargs(env, rows)
            r_random = random_return(env, random_episodes, out / RANDOM_FILE, made_with)
            oracle = (by_env.get(oracle_env, []), group or None, r_random)
            episodes = f"{random_episodes} episodes" + (f" of {env}({made_as(made_with)})" if made_with else "")
            sections += ["", f"## {env} (oracle: {oracle_env}, R_random = {r_random:.1f} over {episodes})"]
        else:
            sections += ["", f"## {env}"]
        sections += ["", env_table(env, rows, oracle, target_of.get(env)), "", f"![{env}]({_file_name(env)})"]
        plot_env(env, rows, out / _file_name(env), r_random)
    if unfinished:
        sections += ["", "## Not finished", ""] + [f"- {line}" for line in unfinished]
    text = "\n".join(sections) + "\n"
    (out / REPORT_FILE).write_text(text)
    print(text)
    return text


def status_lines(out: str | Path, expected: Sequence[Cell] = (), only: Sequence[str] | None = None) -> list[str]:
    """A line per cell folder under ``out``, finished or not: what ``sweep status`` prints (see :func:`status_line`).

    Only the cells' small files are read, so it answers at once while the sweep runs, from any node
    that sees the output directory. Cells the runner has not reached have no folder yet: those of
    ``expected`` (a sweep file's cells) are listed after the others as ``pending``. ``only``: the
    cells whose name matches one of these shell-style patterns (as ``sweep run --only``).
    """
    found = _cell_folders(Path(out))
    names = {cell.name for _, cell in found}
    swept = sweep_holder(out) is not None
    lines = [(cell.name, status_line(folder, cell, read_json(folder / STATUS_FILE), swept)) for folder, cell in found]
    lines += [(cell.name, f"{cell.name} | pending") for cell in expected if cell.name not in names]
    return [line for name, line in lines if matches(name, only)]


def status_line(folder: Path, cell: Cell, status: dict[str, Any], swept: bool) -> str:
    """Where the cell in ``folder`` (its ``status.json`` read as ``status``) stands: state, env steps done (at
    the newest checkpoint while unfinished) of the budget, attempts, the latest and the best evaluation, wall
    time and env steps/s so far (with the time the rest of an unfinished budget takes at the rate since the
    checkpoint before the newest: the whole run's includes the fast warm-up before ``learning_starts``), and a
    failed cell's last error line.

    ``swept``: whether a sweep holds the output directory's lock. Without one, a cell recorded as running
    was left so by a sweep stopped too hard to say (killed, its machine shut down): it is shown as
    ``interrupted``, as the next ``sweep run`` records it before resuming it.
    """
    state = status.get("state", "not started")
    if state == "running" and not swept:
        state = "interrupted"
    progress = status if state == "done" else read_json(folder / CHECKPOINT_FILE)
    # a finished cell trained its budget (status files before num_timesteps was recorded have only that)
    steps = int(progress.get("num_timesteps", progress.get("n_timesteps", 0) if state == "done" else 0))
    # the status's budget is the newest (written as training starts: a longer -n shows before the next checkpoint)
    budget = status.get("n_timesteps") or progress.get("n_timesteps") or (cell.n_timesteps if cell.n_timesteps > 0 else None)
    parts = [cell.name, state, f"{_fmt_steps(steps)} of {_fmt_steps(budget) if budget else '?'} env steps"]
    if status.get("attempts"):
        parts.append(f"attempts {status['attempts']}")
    if (folder / EVALUATIONS_FILE).is_file():
        with np.load(folder / EVALUATIONS_FILE) as data:
            timesteps, returns = data["timesteps"], data["results"].mean(axis=1)
        if len(returns):
            best = int(np.argmax(returns))
            parts.append(
                f"last {_fmt_return(returns[-1])} @ {_fmt_steps(timesteps[-1])}, "
                f"best {_fmt_return(returns[best])} @ {_fmt_steps(timesteps[best])}"
            )
    if progress.get("wall_time"):
        rate = steps / progress["wall_time"]
        timing = f"{_fmt_time(progress['wall_time'])}, {rate:.0f} env steps/s"
        if state != "done" and budget and rate > 0 and budget > steps:
            recent, seconds = progress.get("recent_env_steps", 0), progress.get("recent_seconds", 0)
            which = "that rate"  # checkpoints written before the recent stretch was recorded
            if recent > 0 and seconds > 0:
                rate = recent / seconds
                which = f"the last {_fmt_steps(recent)}'s {rate:.0f} env steps/s"
            timing += f", {_fmt_time((budget - steps) / rate)} to go at {which}"
        parts.append(timing)
    if state == "failed" and status.get("error"):
        parts.append(f"error: {status['error'].strip().splitlines()[-1]}")
    return " | ".join(parts)


def export(out: str | Path, dest: str | Path) -> tuple[list[str], list[str]]:
    """Copy the small files of every finished cell under ``out`` (cell, status, evaluations) to ``dest``.

    ``report`` reads a copy as it reads the sweep itself: this is the part of a sweep worth keeping
    in a repository, without the checkpoints, replay buffers and logs. Unfinished cells are left out
    (their evaluations are partial; rerunning the sweep finishes them, and a later export adds them).
    Returns the names of the cells copied and of those left out.
    """
    out, dest = Path(out), Path(dest)
    copied, left_out = [], []
    for folder, _ in _cell_folders(out):
        if not _finished(folder, read_json(folder / STATUS_FILE)):
            left_out.append(folder.name)
            continue
        target = dest / folder.name
        target.mkdir(parents=True, exist_ok=True)
        for name in (CELL_FILE, STATUS_FILE, EVALUATIONS_FILE):
            shutil.copyfile(folder / name, target / name)
        copied.append(folder.name)
    return copied, left_out
