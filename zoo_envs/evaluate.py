"""Score a saved model on one of the paper's environments, the way the paper did.

    python -m zoo_envs.evaluate --algo td3 --model model.zip --env HopperRobust-v0 --n-tasks 100
    python -m zoo_envs.evaluate --curve logs/evaluations.npz --r-min 0 --r-max 3000

``--curve`` reads an SB3 ``EvalCallback`` log and prints the final performance (mean of the
evaluation curve over the last 20 % of env steps), normalized too when ``--r-min/--r-max`` are given.

What it runs, by family of ``--env`` (the id the model was trained on):
- pomdp: ``--n-tasks`` episodes; average return.
- meta: the eval split's fixed tasks, each once (``--n-tasks`` trials where tasks are resampled);
  average return per task (summed over its inner episodes).
- robust: ``--n-tasks`` episodes, each with freshly drawn dynamics; average and worst-10 % return.
- generalize: ``--n-tasks`` episodes on each test range of the training range (R: R and E;
  D: D, R and E); success rates and interpolation / extrapolation.
- credit: ``--n-tasks`` episodes; average return (Delayed-Catch: catches per episode) and, for
  Key-to-Door, the door-opening success rate (the last step's ``info["door_opened"]``).
Episodes follow the recurrent predict contract (``state=None`` and ``episode_start=True`` at every
episode start, the returned state fed back), which plain SB3 models accept and ignore.
"""

from __future__ import annotations

import argparse
import importlib
import json
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np

import zoo_envs
from zoo_envs import metrics

#: --algo names of SB3's own algorithms, as "module:Class" (this package's names are sb3_recurrent_offpolicy.ALGORITHMS)
SB3_ALGOS: dict[str, str] = {"td3": "stable_baselines3:TD3", "sac": "stable_baselines3:SAC"}


def algorithm_class(algo: str) -> type:
    """The class of ``--algo``: a name of ``sb3_recurrent_offpolicy.ALGORITHMS`` or :data:`SB3_ALGOS`, or ``module:Class``.

    Imported only when a model is loaded, so that ``--curve`` needs neither torch nor Stable-Baselines3.
    """
    if ":" not in algo and algo not in SB3_ALGOS:
        from sb3_recurrent_offpolicy import ALGORITHMS

        if algo not in ALGORITHMS:
            raise ValueError(f"unknown algo {algo!r}: use one of {sorted([*ALGORITHMS, *SB3_ALGOS])} or 'module:Class'")
        return ALGORITHMS[algo]
    module, name = SB3_ALGOS.get(algo, algo).split(":", 1)
    return getattr(importlib.import_module(module), name)


def load_model(algo: str, path: str) -> Any:
    """``Cls.load(path)`` for the class of :func:`algorithm_class`."""
    return algorithm_class(algo).load(path)


def prepare_env(model: Any, env: gym.Env) -> gym.Env:
    """Give the model the history inputs it reads, if it says how (``model.wrap_history``)."""
    return model.wrap_history(env) if hasattr(model, "wrap_history") else env


def run_episode(
    model: Any, env: gym.Env, seed: int | None = None, options: dict | None = None, deterministic: bool = True
) -> tuple[float, dict]:
    """Play one episode; return its undiscounted return and the last step's info."""
    obs, info = env.reset(seed=seed, options=options)
    state: Any = None
    episode_start = np.ones((1,), dtype=bool)
    total = 0.0
    while True:
        action, state = model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        episode_start = np.zeros((1,), dtype=bool)
        if terminated or truncated:
            return total, info


def run_episodes(
    model: Any,
    make: Callable[[], gym.Env],
    n: int,
    seed: int = 0,
    options: Callable[[int], dict | None] = lambda i: None,
    deterministic: bool = True,
) -> tuple[list[float], list[dict]]:
    """``n`` episodes on one env from ``make``; episode ``i`` is reset with seed ``seed + i``."""
    env = prepare_env(model, make())
    try:
        results = [run_episode(model, env, seed + i, options(i), deterministic) for i in range(n)]
    finally:
        env.close()
    return [r for r, _ in results], [info for _, info in results]


def evaluate(
    model: Any,
    env_id: str,
    n_tasks: int = 100,
    seed: int = 0,
    deterministic: bool = True,
    env_kwargs: dict | None = None,
) -> dict[str, Any]:
    """The paper's figures for ``model`` trained on ``env_id`` (see the module docstring)."""
    family = zoo_envs.FAMILY_OF.get(env_id)
    if family is None:
        raise ValueError(f"{env_id!r} is not a zoo_envs id")
    kwargs = dict(env_kwargs or {})
    out: dict[str, Any] = {"env": env_id, "family": family}
    if family == "generalize":
        train_range = gym.spec(env_id).kwargs["param_range"]
        tests = ("D", "R", "E") if train_range == "D" else ("R", "E")
        rates = {}
        for test in tests:
            make = partial(gym.make, env_id, **dict(kwargs, param_range=test))
            _, infos = run_episodes(model, make, n_tasks, seed, deterministic=deterministic)
            rates[test] = metrics.success_rate([bool(info.get("is_success", False)) for info in infos])
        out.update({f"success_{t}": r for t, r in rates.items()}, n_episodes=n_tasks)
        if train_range in metrics.EXTRAPOLATION_TESTS:
            out.update(metrics.generalization_metrics(train_range, rates))
        return out
    options: Callable[[int], dict | None] = lambda i: None  # noqa: E731
    n = n_tasks
    if family == "meta":
        kwargs.setdefault("split", "eval")
        probe = gym.make(env_id, **kwargs)
        fixed = probe.get_wrapper_attr("tasks").tasks
        probe.close()
        if fixed is not None:
            n = len(fixed)
            options = lambda i: {"task_index": i}  # noqa: E731
    returns, infos = run_episodes(model, partial(gym.make, env_id, **kwargs), n, seed, options, deterministic)
    out.update(n_episodes=n, average_return=metrics.average_return(returns), returns=returns)
    if family == "robust":
        out.update(metrics.robust_metrics(returns))
    elif family == "credit":
        out.update(metrics.credit_metrics(returns, infos))
    return out


def format_report(result: dict[str, Any], r_min: float | None = None, r_max: float | None = None) -> str:
    """Human-readable lines: each figure, the paper's number beside it, normalized return if asked."""
    paper = metrics.PAPER_RESULTS.get(result.get("env", ""), {})
    lines = []
    if "env" in result:
        lines.append(f"{result['env']} ({result['family']}), {result['n_episodes']} episodes per setting")
    for key, value in result.items():
        if key in ("env", "family", "n_episodes", "returns"):
            continue
        ref = f"   (paper: {paper[key]:g})" if key in paper else ""
        lines.append(f"  {key:18s} {value:10.4g}{ref}")
    score = result.get("average_return", result.get("final_performance"))
    if r_min is not None and r_max is not None and score is not None:
        lines.append(f"  {'normalized':18s} {metrics.normalized_return(score, r_min, r_max):10.4g}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", default=None, help="a name of sb3_recurrent_offpolicy.ALGORITHMS, td3, sac or module:Class")
    parser.add_argument("--model", default=None, help="path of the saved model (.zip)")
    parser.add_argument("--env", default=None, help="zoo_envs id the model was trained on")
    parser.add_argument("--n-tasks", type=int, default=100, help="episodes (tasks) per setting")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--stochastic", action="store_true", help="sample actions instead of the deterministic ones")
    parser.add_argument("--env-kwargs", type=json.loads, default=None, help="JSON dict passed to gym.make")
    parser.add_argument("--curve", default=None, help="SB3 EvalCallback evaluations.npz: print its final performance")
    parser.add_argument("--r-min", type=float, default=None, help="reference return for normalization (e.g. random)")
    parser.add_argument("--r-max", type=float, default=None, help="reference return for normalization (e.g. oracle)")
    parser.add_argument("--json", default=None, help="also write the figures to this file")
    args = parser.parse_args(argv)
    if args.curve is None and None in (args.algo, args.model, args.env):
        parser.error("give --algo, --model and --env (and/or --curve)")
    result: dict[str, Any] = {}
    if args.model is not None:
        model = load_model(args.algo, args.model)
        result = evaluate(model, args.env, args.n_tasks, args.seed, not args.stochastic, args.env_kwargs)
    if args.curve is not None:
        result["final_performance"] = metrics.final_performance_from_evaluations(args.curve)
    print(format_report(result, args.r_min, args.r_max))
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(result, handle, indent=2)
    return result


if __name__ == "__main__":
    main()
