"""The paper's evaluation protocol as plain functions (numpy only), plus the paper's numbers.

- Robust RL: average return and worst-10 % return (mean of the worst tenth of the tasks) over
  100 evaluation tasks (MRPO's protocol).
- Generalization: success rates; interpolation = train R / test R, extrapolation = train R /
  test E, or train D / test R and E (averaged), following SunBlaze.
- Temporal credit assignment: average return for Delayed-Catch (the return is the number of
  catches), door-opening success rate (the last step's ``info["door_opened"]``) for Key-to-Door.
- Final performance = mean of an evaluation curve over the last 20 % of the env steps;
  normalized return = (R - R_min) / (R_max - R_min).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

#: train range -> the test ranges its extrapolation score averages over
EXTRAPOLATION_TESTS: dict[str, tuple[str, ...]] = {"D": ("R", "E"), "R": ("E",)}
#: train range -> the test range of its interpolation score (only R has one)
INTERPOLATION_TEST: dict[str, str] = {"R": "R"}


def average_return(returns: Sequence[float]) -> float:
    """Mean return over episodes (or tasks)."""
    values = np.asarray(returns, dtype=np.float64)
    if values.size == 0:
        raise ValueError("no returns")
    return float(values.mean())


def worst_fraction_return(returns: Sequence[float], fraction: float = 0.1) -> float:
    """Mean of the worst ``fraction`` of the returns (at least one): the robust-RL "worst return"."""
    values = np.sort(np.asarray(returns, dtype=np.float64))
    if values.size == 0:
        raise ValueError("no returns")
    if not 0.0 < fraction <= 1.0:
        raise ValueError("fraction must be in (0, 1]")
    count = max(1, math.ceil(fraction * values.size - 1e-9))
    return float(values[:count].mean())


def robust_metrics(returns: Sequence[float]) -> dict[str, float]:
    """Average and worst-10 % return of one return per evaluation task."""
    return {"average_return": average_return(returns), "worst10_return": worst_fraction_return(returns, 0.1)}


def success_rate(successes: Sequence[bool]) -> float:
    """Fraction of episodes that succeeded."""
    values = np.asarray(successes, dtype=np.float64)
    if values.size == 0:
        raise ValueError("no episodes")
    return float(values.mean())


def generalization_metrics(train_range: str, success_by_test_range: Mapping[str, float]) -> dict[str, float]:
    """Interpolation / extrapolation success rates of a policy trained on ``train_range`` (D or R).

    ``success_by_test_range`` maps test ranges ("D", "R", "E") to success rates; the scores whose
    test ranges are all present are returned.
    """
    if train_range not in EXTRAPOLATION_TESTS:
        raise ValueError(f"the paper trains on D or R, got {train_range!r}")
    out: dict[str, float] = {}
    interp = INTERPOLATION_TEST.get(train_range)
    if interp is not None and interp in success_by_test_range:
        out["interpolation"] = float(success_by_test_range[interp])
    tests = EXTRAPOLATION_TESTS[train_range]
    if all(t in success_by_test_range for t in tests):
        out["extrapolation"] = float(np.mean([success_by_test_range[t] for t in tests]))
    return out


def door_success_rate(final_infos: Sequence[Mapping[str, Any]]) -> float:
    """Key-to-Door success rate: the fraction of episodes whose last info says the door was opened."""
    return success_rate([bool(info.get("door_opened", False)) for info in final_infos])


def credit_metrics(returns: Sequence[float], final_infos: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Average return and, for Key-to-Door episodes (infos with ``door_opened``), the door-opening success rate."""
    out = {"average_return": average_return(returns)}
    if any("door_opened" in info for info in final_infos):
        out["success_rate"] = door_success_rate(final_infos)
    return out


def final_performance(
    steps: Sequence[float], values: Sequence[float], fraction: float = 0.2, total_steps: float | None = None
) -> float:
    """Mean of the evaluation curve over its last ``fraction`` of env steps.

    Points with ``step >= (1 - fraction) * total_steps`` count; ``total_steps`` defaults to the
    last evaluation step.
    """
    x = np.asarray(steps, dtype=np.float64)
    y = np.asarray(values, dtype=np.float64)
    if x.shape != y.shape or x.size == 0:
        raise ValueError("steps and values must be non-empty and of equal length")
    total = float(x.max()) if total_steps is None else float(total_steps)
    mask = x >= (1.0 - fraction) * total
    if not mask.any():
        raise ValueError("no evaluation point in the last fraction of the run")
    return float(y[mask].mean())


def final_performance_from_evaluations(path: str, fraction: float = 0.2) -> float:
    """:func:`final_performance` of an SB3 ``EvalCallback`` log (``evaluations.npz``: timesteps, results)."""
    with np.load(path) as data:
        return final_performance(data["timesteps"], np.asarray(data["results"]).mean(axis=1), fraction)


def normalized_return(value: float | np.ndarray, r_min: float, r_max: float) -> float | np.ndarray:
    """(R - R_min) / (R_max - R_min), e.g. with a random policy's and the oracle's returns."""
    if r_max == r_min:
        raise ValueError("r_max and r_min must differ")
    out = (np.asarray(value, dtype=np.float64) - r_min) / (r_max - r_min)
    return float(out) if out.ndim == 0 else out


#: the paper's final performance of its best single variant (Table in the appendix; mean over 4 seeds)
PAPER_RESULTS: dict[str, dict[str, float]] = {
    "AntP-v0": {"average_return": 348.0},
    "AntV-v0": {"average_return": 1113.0},
    "CheetahP-v0": {"average_return": 2693.0},
    "CheetahV-v0": {"average_return": 1980.0},
    "HopperP-v0": {"average_return": 2133.0},
    "HopperV-v0": {"average_return": 1495.0},
    "WalkerP-v0": {"average_return": 982.0},
    "WalkerV-v0": {"average_return": 121.0},
    "SemiCircle-v0": {"average_return": 94.2},
    "Wind-v0": {"average_return": 62.8},
    "CheetahVel-v0": {"average_return": -84.7},
    "AntDir-v0": {"average_return": 1886.0},
    "CheetahDir-v0": {"average_return": 4189.0},
    "HumanoidDir-v0": {"average_return": 1322.0},
    "CheetahRobust-v0": {"average_return": 2278.0, "worst10_return": 1587.0},
    "HopperRobust-v0": {"average_return": 2392.0, "worst10_return": 1169.0},
    "WalkerRobust-v0": {"average_return": 1807.0, "worst10_return": 766.0},
    "CheetahGeneralizeR-v0": {"interpolation": 0.989, "extrapolation": 0.656},
    "HopperGeneralizeR-v0": {"interpolation": 0.757, "extrapolation": 0.299},
    "DelayedCatch-v0": {"average_return": 39.8},
    "KeyToDoor-v0": {"success_rate": 0.996},
}
