"""Optuna samplers of the paper's design factors, for rl-zoo3's ``-optimize`` (``rtd3``, ``rsac``, ``rsacd``).

The sampler suggests, per trial, the factors of :data:`FACTORS`: context length (5 to the whole
episode), encoder (LSTM/GRU), history inputs, RNN and MLP sizes, learning rate, batch size,
discount, training ratio (gradient steps per environment step) and the lambda of the critic
targets (``td_lambda``; trials stored before it was searched convert with 0), and the burn-in
(``burn_in``: 0 unless the search space names other values; 0 with whole-episode windows, which have
nothing before them). It returns complete
constructor keyword arguments, ``policy_kwargs`` included: rl-zoo3 replaces the YAML's
``policy_kwargs`` with the sampled one as a whole, so whatever is not searched takes the
policy's defaults (embedders 32/16/16, two critics, separate encoders).

Which factors and values are searched is a :class:`SearchSpace`. rl-zoo3 calls samplers as
``sampler(trial, n_actions, n_envs, additional_args)``, without the environment, so the patched
experiment manager (:mod:`sb3_recurrent_offpolicy.zoo.experiment`) builds the space from the
training env and the YAML key ``search_space`` and makes it current while a trial samples:

- history inputs: only those the env's ``HistoryWrapper`` provides (``o`` and ``oa`` always;
  ``or``/``oar`` need the wrapper's ``r`` column, ``...d`` its ``d`` column). Put the wrapper with
  the largest input set to search in the YAML (``HistoryWrapper(history_inputs="oar")``): an
  env may carry more columns than the model reads, so one env serves every candidate;
- context lengths: those shorter than the env's horizon, plus ``-1`` (whole episode);
- ``search_space: {factor: [choices...]}`` narrows or replaces the choices of any factor
  (``learning_rate`` takes ``[low, high]``, searched log-uniformly); one choice fixes a factor.

:func:`convert_recurrent_params` turns a trial's ``params`` back into constructor keyword
arguments (rl-zoo3 uses it for ``--trial-id`` and ``--storage ... --study-name ...``).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import optuna

from sb3_recurrent_offpolicy.common.history import HistoryInputs

#: YAML key of an entry's search space (read by the sampler, never passed to the algorithm)
SEARCH_SPACE_KEY = "search_space"
#: MLP head sizes by name (the paper: [256, 256] standard POMDPs, [128, 128, 128] meta-RL, [128, 128] point robots)
NET_ARCHS: dict[str, list[int]] = {"small": [64, 64], "medium": [128, 128], "large": [256, 256], "deep": [128, 128, 128]}
#: policy alias of each encoder
POLICY_OF_RNN = {"lstm": "MlpLstmPolicy", "gru": "MlpGruPolicy"}

#: factor -> default choices (``learning_rate``: log-uniform range). The paper used context lengths
#: 5, 64 and the whole episode (-1), 400 on Cheetah-Vel (its whole episode), training ratios 1, 0.2, 0.02.
FACTORS: dict[str, tuple[Any, ...]] = {
    "context_length": (5, 16, 32, 64, 128, 256, -1),
    "rnn_type": ("lstm", "gru"),
    "history_inputs": ("o", "oa", "or", "od", "oar", "oad", "ord", "oard"),
    "rnn_hidden_size": (32, 64, 128, 256),
    "net_arch": tuple(NET_ARCHS),
    "learning_rate": (1e-4, 3e-3),
    "batch_size": (16, 32, 64, 128),
    "gamma": (0.9, 0.95, 0.98, 0.99, 0.995, 0.999),
    "train_ratio": (0.1, 0.2, 0.5, 1.0, 2.0),
    "td_lambda": (0.0, 0.5, 0.9, 0.95),
    "burn_in": (0,),  # the paper's zero-start windows; search it with search_space: {burn_in: [0, 16, 64]}
}


@dataclass(frozen=True)
class SearchSpace:
    """The choices of each factor for one environment.

    :param history_columns: the columns the env's ``HistoryWrapper`` appends (``""``, ``"r"``, ``"d"``, ``"rd"``)
    :param horizon: the env's ``max_episode_steps`` (context lengths from it on are the whole episode)
    :param overrides: factor -> choices that replace the defaults (the YAML's ``search_space``)
    """

    history_columns: str = ""
    horizon: int | None = None
    overrides: Mapping[str, Sequence[Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = sorted(set(self.overrides) - set(FACTORS))
        if unknown:
            raise ValueError(f"search_space: unknown factor(s) {unknown}; the factors are {sorted(FACTORS)}")
        for factor, choices in self.overrides.items():
            if isinstance(choices, (str, bytes)) or not isinstance(choices, Sequence) or len(choices) == 0:
                raise ValueError(f"search_space: {factor} needs a non-empty list of choices, got {choices!r}")
        if "learning_rate" in self.overrides and len(self.overrides["learning_rate"]) != 2:
            raise ValueError("search_space: learning_rate takes [low, high] (searched log-uniformly)")
        missing = [h for h in self.overrides.get("history_inputs", ()) if not self._provided(h)]
        if missing:
            raise ValueError(
                f"search_space: history_inputs {missing} need the observation columns "
                f"{sorted({c for h in missing for c in HistoryInputs.parse(h).env_columns})} but the env's HistoryWrapper "
                f"appends {self.history_columns!r}: put env_wrapper HistoryWrapper(history_inputs='o' + ...) with the "
                "largest input set in the YAML entry."
            )

    def _provided(self, history_inputs: str) -> bool:
        return set(HistoryInputs.parse(history_inputs).env_columns) <= set(self.history_columns)

    def choices(self, factor: str) -> list[Any]:
        """The values searched for ``factor``."""
        if factor in self.overrides:
            return list(self.overrides[factor])
        if factor == "history_inputs":
            return [h for h in FACTORS[factor] if self._provided(h)]
        if factor == "context_length" and self.horizon:
            return [c for c in FACTORS[factor] if 0 < c < self.horizon or c == -1]
        return list(FACTORS[factor])


_CURRENT: contextvars.ContextVar[SearchSpace] = contextvars.ContextVar("sb3_recurrent_offpolicy_search_space")


@contextlib.contextmanager
def search_space(space: SearchSpace) -> Iterator[SearchSpace]:
    """Make ``space`` the one :func:`sample_recurrent_params` uses (in this thread / context)."""
    token = _CURRENT.set(space)
    try:
        yield space
    finally:
        _CURRENT.reset(token)


def current_search_space() -> SearchSpace:
    """The current search space; outside rl-zoo3 the default one (history inputs ``o``/``oa``)."""
    return _CURRENT.get(SearchSpace())


def sample_recurrent_params(
    trial: optuna.Trial, n_actions: int = 0, n_envs: int = 1, additional_args: dict[str, Any] | None = None
) -> dict[str, Any]:
    """rl-zoo3 sampler of ``rtd3``, ``rsac`` and ``rsacd``: suggest the factors, return constructor kwargs.

    ``additional_args["search_space"]`` (a :class:`SearchSpace`) takes precedence over the current one.
    """
    space = (additional_args or {}).get("search_space") or current_search_space()
    params: dict[str, Any] = {}
    for factor in FACTORS:
        if factor == "learning_rate":
            low, high = space.choices(factor)
            params[factor] = trial.suggest_float(factor, float(low), float(high), log=True)
        else:
            params[factor] = trial.suggest_categorical(factor, space.choices(factor))
    kwargs = convert_recurrent_params(params)
    for key in ("train_freq", "gradient_steps"):
        trial.set_user_attr(key, kwargs[key])
    return kwargs


def train_schedule(ratio: float) -> tuple[int, int]:
    """``(train_freq, gradient_steps)`` giving ``ratio`` gradient steps per environment step."""
    if ratio <= 0:
        raise ValueError(f"train_ratio must be positive, got {ratio}")
    return (1, round(ratio)) if ratio >= 1 else (round(1 / ratio), 1)


def convert_recurrent_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """A trial's ``params`` -> constructor keyword arguments (also rl-zoo3's ``--trial-id`` converter)."""
    train_freq, gradient_steps = train_schedule(float(params["train_ratio"]))
    return {
        "policy": POLICY_OF_RNN[params["rnn_type"]],
        "context_length": int(params["context_length"]),
        "learning_rate": float(params["learning_rate"]),
        "batch_size": int(params["batch_size"]),
        "gamma": float(params["gamma"]),
        "td_lambda": float(params.get("td_lambda", 0.0)),
        "burn_in": 0 if int(params["context_length"]) == -1 else int(params.get("burn_in", 0)),
        "train_freq": train_freq,
        "gradient_steps": gradient_steps,
        "policy_kwargs": {
            "rnn_type": params["rnn_type"],
            "history_inputs": params["history_inputs"],
            "rnn_hidden_size": int(params["rnn_hidden_size"]),
            "net_arch": list(NET_ARCHS[params["net_arch"]]),
        },
    }


def yaml_entry(params: Mapping[str, Any], base: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A hyperparameter-file entry (rl-zoo3's conventions) from a trial's ``params``.

    :param params: ``study.best_trial.params`` (or any trial's)
    :param base: the entry the study ran with (``n_timesteps``, ``env_wrapper``, ``learning_starts``...):
        kept except for the tuned keys and ``search_space``; its ``policy_kwargs`` is replaced, as in the trials
    """
    kwargs = convert_recurrent_params(params)
    policy_kwargs = ", ".join(f"{key}={value!r}" for key, value in kwargs.pop("policy_kwargs").items())
    kept = {key: value for key, value in (base or {}).items() if key != SEARCH_SPACE_KEY}
    return {**kept, **kwargs, "policy_kwargs": f"dict({policy_kwargs})"}
