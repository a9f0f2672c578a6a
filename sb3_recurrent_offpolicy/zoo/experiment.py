"""The changes to rl-zoo3's ``ExperimentManager`` for this package's algorithms (and only for them).

- Hyperparameters: without ``--conf-file`` the manager reads this package's
  ``hyperparams/<algo>.yml`` instead of ``rl_zoo3/hyperparams/<algo>.yml`` (which does not
  exist for ``rtd3``/``rsac``/``rsacd``); ``--conf-file`` still overrides.
- Tuning: the entry's ``search_space`` key (not an algorithm argument) and the training env
  (the columns its ``HistoryWrapper`` appends, its horizon) make the trial's
  :class:`~sb3_recurrent_offpolicy.zoo.samplers.SearchSpace`, current while ``objective`` runs.
- ``--trial-id 0``: rl-zoo3 tests the trial id for truth and silently ignores trial 0; it is
  honoured here.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Mapping
from typing import Any

from sb3_recurrent_offpolicy.common.history import env_history_columns
from sb3_recurrent_offpolicy.zoo import samplers
from sb3_recurrent_offpolicy.zoo.registration import available_algorithms, hyperparams_file
from sb3_recurrent_offpolicy.zoo.samplers import SEARCH_SPACE_KEY

_PATCHED = "_sb3_recurrent_offpolicy_patched"


class TrialIndex(int):
    """A trial index that is true even when 0 (rl-zoo3 checks ``if self.trial_id``)."""

    def __bool__(self) -> bool:
        return True


def _ours(manager: Any) -> bool:
    return manager.algo in available_algorithms()


def _parse_search_space(value: Any) -> Mapping[str, Any]:
    if value is None:
        return {}
    if isinstance(value, str):  # rl-zoo3's convention for dicts in YAML: "dict(context_length=[5, 64])"
        value = eval(value, {"__builtins__": {}, "dict": dict})
    if not isinstance(value, Mapping):
        raise ValueError(f"{SEARCH_SPACE_KEY} must map factors to lists of choices, got {value!r}")
    return dict(value)


def _horizon(env: Any) -> int | None:
    try:
        spec = env.get_attr("spec", [0])[0]
    except (AttributeError, IndexError):
        return None
    return getattr(spec, "max_episode_steps", None)


def _wrap(cls: type, name: str, make: Callable[[Callable], Callable]) -> None:
    original = getattr(cls, name)
    setattr(cls, name, functools.wraps(original)(make(original)))


def patch(cls: type) -> None:
    """Patch ``rl_zoo3.exp_manager.ExperimentManager`` in place (idempotent)."""
    if cls.__dict__.get(_PATCHED, False):
        return
    init_signature = inspect.signature(cls.__init__)

    def make_init(original: Callable) -> Callable:
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            original(self, *args, **kwargs)
            if not _ours(self):
                return
            if init_signature.bind(self, *args, **kwargs).arguments.get("config") is None:
                self.config = str(hyperparams_file(self.algo))
            if self.trial_id == 0:
                self.trial_id = TrialIndex(0)

        return __init__

    def make_preprocess(original: Callable) -> Callable:
        def _preprocess_hyperparams(self, hyperparams: dict[str, Any]) -> Any:
            if _ours(self):
                self._search_overrides = _parse_search_space(hyperparams.pop(SEARCH_SPACE_KEY, None))
            return original(self, hyperparams)

        return _preprocess_hyperparams

    def make_action_noise(original: Callable) -> Callable:
        def _preprocess_action_noise(self, hyperparams: dict[str, Any], saved_hyperparams: dict[str, Any], env: Any) -> Any:
            if _ours(self):
                overrides = getattr(self, "_search_overrides", {})
                self._search_space = samplers.SearchSpace(env_history_columns(env), _horizon(env), overrides)
            return original(self, hyperparams, saved_hyperparams, env)

        return _preprocess_action_noise

    def make_objective(original: Callable) -> Callable:
        def objective(self, trial: Any) -> float:
            space = getattr(self, "_search_space", None) if _ours(self) else None
            if space is None:
                return original(self, trial)
            with samplers.search_space(space):
                return original(self, trial)

        return objective

    _wrap(cls, "__init__", make_init)
    _wrap(cls, "_preprocess_hyperparams", make_preprocess)
    _wrap(cls, "_preprocess_action_noise", make_action_noise)
    _wrap(cls, "objective", make_objective)
    setattr(cls, _PATCHED, True)
