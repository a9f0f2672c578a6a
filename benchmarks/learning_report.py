"""Summarise the Pendulum learning runs: curves (a PNG) and normalised scores (a markdown table).

Final performance = mean of the evaluation curve over the last 20 % of env steps (the paper's
protocol), per seed. Normalised score = (R - R_random) / (R_oracle - R_random), with R_random the
mean return of uniformly random actions and R_oracle the final performance of SB3's agent of the
same family (TD3 for rtd3/td3, SAC for rsac/sac) on the full-state PendulumOracle-v0.

usage: python benchmarks/learning_report.py [--results DIR [DIR ...]] [--plot docs/learning_pendulum.png]
(default: benchmarks/results/pendulum, benchmarks/learning.py's runs, and benchmarks/results/zoo, the
rl-zoo3 runs of benchmarks/zoo_run.sh; only Pendulum runs are read)
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import re

import gymnasium as gym
import numpy as np

import zoo_envs  # noqa: F401

FAMILY = {"rtd3": "td3", "td3": "td3", "rsac": "sac", "sac": "sac"}
LABEL = {"rtd3": "RecurrentTD3 (LSTM)", "rsac": "RecurrentSAC (LSTM)", "td3": "SB3 TD3 (MLP)", "sac": "SB3 SAC (MLP)"}


def load_runs(results: list[str]) -> dict[tuple[str, str, int], list[tuple[np.ndarray, np.ndarray]]]:
    """(algo, env, budget) -> the finished runs' (eval timesteps, mean eval returns); budget in env steps."""
    runs: dict[tuple[str, str, int], list] = {}
    paths = [p for folder in results for p in sorted(glob.glob(os.path.join(folder, "*", "evaluations.npz")))]
    for path in paths:
        if not os.path.exists(os.path.join(os.path.dirname(path), "time.txt")):
            continue  # a run still going
        algo, env, _ = re.match(r"(\w+?)_(.+)_s(\d+)$", os.path.basename(os.path.dirname(path))).groups()
        if algo not in FAMILY or not env.startswith("Pendulum"):
            continue
        data = np.load(path)
        budget = int(math.ceil(data["timesteps"].max() / 5000) * 5000)  # evaluations every 2000 steps
        runs.setdefault((algo, env, budget), []).append((data["timesteps"], data["results"].mean(axis=1)))
    return runs


def final_performance(timesteps: np.ndarray, returns: np.ndarray, budget: int) -> float:
    return float(returns[timesteps >= 0.8 * budget].mean())


def random_return(env_id: str, episodes: int = 20) -> float:
    env = gym.make(env_id)
    env.action_space.seed(0)
    total = []
    for ep in range(episodes):
        env.reset(seed=ep)
        done, ret = False, 0.0
        while not done:
            _, r, terminated, truncated, _ = env.step(env.action_space.sample())
            ret += float(r)
            done = terminated or truncated
        total.append(ret)
    return float(np.mean(total))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--results",
        nargs="+",
        default=["benchmarks/results/pendulum", "benchmarks/results/pendulum_long", "benchmarks/results/zoo"],
    )
    parser.add_argument("--plot", default="docs/learning_pendulum.png")
    args = parser.parse_args()
    runs = load_runs(args.results)
    r_random = random_return("PendulumOracle-v0")
    oracle = {  # (family, budget) -> R_oracle
        (algo, budget): np.mean([final_performance(t, r, budget) for t, r in curves])
        for (algo, env, budget), curves in runs.items()
        if env == "PendulumOracle-v0"
    }
    oracles = ", ".join(f"{fam} {budget // 1000}k {value:.1f}" for (fam, budget), value in sorted(oracle.items()))
    print(f"R_random = {r_random:.1f} (uniform random actions, 20 episodes); R_oracle = {oracles}")
    print("| env | agent | seeds | env steps | final return (mean ± std) | normalised score (mean ± std) | per seed |")
    print("|---|---|---|---|---|---|---|")
    for (algo, env, budget), curves in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2])):
        finals = np.array([final_performance(t, r, budget) for t, r in curves])
        line = f"| {env} | {LABEL[algo]} | {len(curves)} | {budget // 1000}k | {finals.mean():.0f} ± {finals.std():.0f} |"
        budgets = [b for fam, b in oracle if fam == FAMILY[algo]]
        if budgets:  # the oracle trained for the same budget, else the nearest one
            reference = min(budgets, key=lambda b: (abs(b - budget), -b))
            norm = (finals - r_random) / (oracle[(FAMILY[algo], reference)] - r_random)
            seeds = ", ".join(f"{n:.2f}" for n in norm)
            line += f" {norm.mean():.2f} ± {norm.std():.2f} (oracle {reference // 1000}k) | {seeds} |"
        print(line)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    envs = sorted({env for _, env, _ in runs})
    fig, axes = plt.subplots(1, len(envs), figsize=(5 * len(envs), 4), squeeze=False)
    for ax, env in zip(axes[0], envs):
        for algo, budget in sorted({(a, b) for a, e, b in runs if e == env}, key=lambda ab: (list(LABEL).index(ab[0]), ab[1])):
            curves = runs[(algo, env, budget)]
            steps = curves[0][0]
            length = min(len(r) for _, r in curves)
            stacked = np.stack([r[:length] for _, r in curves])
            mean, std = stacked.mean(0), stacked.std(0)
            ax.plot(steps[:length], mean, label=f"{LABEL[algo]}, {budget // 1000}k ({len(curves)} seeds)")
            ax.fill_between(steps[:length], mean - std, mean + std, alpha=0.2)
        ax.axhline(r_random, color="grey", ls=":", label="random")
        ax.set_title(env)
        ax.set_xlabel("env steps")
        ax.set_ylabel("deterministic eval return (5 episodes)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)
    print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
