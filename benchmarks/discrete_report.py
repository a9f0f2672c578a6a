"""Summarise the discrete-action learning runs (CartPole, the credit-assignment tasks): a table and a PNG.

Per (agent, env): the final performance (mean of each run's evaluation curve over the last 20 % of
the budget, the paper's protocol; the budget is the shortest run's, so seeds run for different
lengths are compared at the same one) and, per seed, the env steps at which the mean evaluation
return (door success on Key-to-Door) first reached the task's bar, over the whole run.

usage: python benchmarks/discrete_report.py --results benchmarks/results/zoo benchmarks/results/credit
                                            [--plot docs/learning_discrete.png]
"""

from __future__ import annotations

import argparse
import glob
import os
import re

import numpy as np

#: env label (run-folder name) -> (bar on the mean eval return, what it means)
BARS = {
    "CartPoleV-v0": (200.0, "return 200 (the horizon)"),
    "DelayedCatch-v0-runs1": (0.9, "return >= 0.9 of 1"),
    "DelayedCatch-v0-runs5": (4.5, "return >= 4.5 of 5"),
    "KeyToDoor-v0-short": (0.9, "door success >= 0.9"),
}


def bar_of(env: str) -> tuple[float, str]:
    """The bar of a run-folder env label: its own, or that of the task it is a variant of (``-runs5-lambda``)."""
    keys = [key for key in BARS if env == key or env.startswith(key + "-")]
    return BARS[max(keys, key=len)] if keys else (np.inf, "")


LABEL = {"rsacd": "RecurrentSACD (LSTM)", "dqn": "SB3 DQN (MLP, Markovian)"}


def load_runs(results: list[str]) -> dict[tuple[str, str], list[dict[str, np.ndarray]]]:
    """(algo, env label) -> finished runs (those with time.txt), each the arrays of its evaluations.npz."""
    runs: dict[tuple[str, str], list] = {}
    for folder in results:
        for path in sorted(glob.glob(os.path.join(folder, "*", "evaluations.npz"))):
            run_dir = os.path.dirname(path)
            match = re.match(r"(\w+?)_(.+)_s(\d+)$", os.path.basename(run_dir))
            if match is None or match.group(1) not in LABEL or not os.path.exists(os.path.join(run_dir, "time.txt")):
                continue
            data = dict(np.load(path))
            data["seconds"] = float(open(os.path.join(run_dir, "time.txt")).read())
            runs.setdefault((match.group(1), match.group(2)), []).append(data)
    return runs


def curve(run: dict[str, np.ndarray], env: str) -> np.ndarray:
    """The metric per evaluation: door success for Key-to-Door, else the mean return."""
    if env.startswith("KeyToDoor") and "successes" in run:
        return run["successes"].mean(axis=1)
    return run["results"].mean(axis=1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--results", nargs="+", default=["benchmarks/results/zoo", "benchmarks/results/credit"])
    parser.add_argument("--plot", default="docs/learning_discrete.png")
    args = parser.parse_args()
    runs = load_runs(args.results)
    print("| env | agent | seeds | env steps | final (mean ± std) | steps to the bar (per seed) | wall s (mean) |")
    print("|---|---|---|---|---|---|---|")
    for (algo, env), env_runs in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        bar = bar_of(env)[0]
        budget = int(min(run["timesteps"].max() for run in env_runs))
        finals, reached = [], []
        for run in env_runs:
            steps, values = run["timesteps"], curve(run, env)
            finals.append(values[(steps >= 0.8 * budget) & (steps <= budget)].mean())
            hit = np.flatnonzero(values >= bar)
            reached.append(str(int(steps[hit[0]])) if len(hit) else "not reached")
        seconds = np.mean([run["seconds"] for run in env_runs])
        print(
            f"| {env} | {LABEL[algo]} | {len(env_runs)} | {budget} | {np.mean(finals):.2f} ± {np.std(finals):.2f} "
            f"| {', '.join(reached)} | {seconds:.0f} |"
        )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    envs = sorted({env for _, env in runs})
    cols = min(max(len(envs), 1), 3)
    rows = -(-max(len(envs), 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 4 * rows), squeeze=False)
    for ax in axes.flat[len(envs) :]:
        ax.set_visible(False)
    for ax, env in zip(axes.flat, envs):
        for algo in LABEL:
            for i, run in enumerate(runs.get((algo, env), [])):
                ax.plot(run["timesteps"], curve(run, env), color="C0" if algo == "rsacd" else "C1", alpha=0.8,
                        label=f"{LABEL[algo]}" if i == 0 else None)  # fmt: skip
        if np.isfinite(bar_of(env)[0]):
            ax.axhline(bar_of(env)[0], color="grey", ls=":", label=f"bar: {bar_of(env)[1]}")
        ax.set_title(env)
        ax.set_xlabel("env steps")
        ax.xaxis.set_major_formatter(lambda x, _: f"{x / 1000:g}k")  # 200000 -> 200k: long ticks overlap
        ax.set_ylabel("door success" if env.startswith("KeyToDoor") else "deterministic eval return")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)
    print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
