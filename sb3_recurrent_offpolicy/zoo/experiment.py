"""The changes to rl-zoo3's ``ExperimentManager`` for this package's algorithms (and only for them).

- Hyperparameters: without ``--conf-file`` the manager reads this package's
  ``hyperparams/<algo>.yml`` instead of ``rl_zoo3/hyperparams/<algo>.yml`` (which does not
  exist for ``rtd3``/``rsac``/``rsacd``); ``--conf-file NAME`` with a named setting of this package
  (``cpu``: ``hyperparams/cpu/<algo>.yml``) reads that one; any other ``--conf-file`` still overrides.
- Tuning: the entry's ``search_space`` key (not an algorithm argument) and the training env
  (the columns its ``HistoryWrapper`` appends, its horizon) make the trial's
  :class:`~sb3_recurrent_offpolicy.zoo.samplers.SearchSpace`, current while ``objective`` runs.
  Each trial prints a line when it starts and keeps the study's ``--hyperparams`` (and env kwargs)
  in its user attribute :data:`OVERRIDES_ATTR`.
- ``--trial-id N``: the trial's setting is rebuilt as it ran: the YAML entry, then the study's
  ``--hyperparams`` overrides and env kwargs, then the trial's sampled parameters, then the
  retraining command's own ``--hyperparams``. rl-zoo3 tests the trial id for truth and silently
  ignores trial 0; it is honoured here.

These wrap private methods of rl-zoo3, so the supported versions are pinned
(:data:`SUPPORTED_RL_ZOO3`, the same as the ``zoo`` extra's) and :func:`patch` checks every name
it relies on before it changes anything.
"""

from __future__ import annotations

import ast
import functools
import importlib.metadata
import importlib.util
import inspect
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

from sb3_recurrent_offpolicy.common.history import env_history_columns
from sb3_recurrent_offpolicy.zoo import samplers
from sb3_recurrent_offpolicy.zoo.registration import available_algorithms, hyperparams_file, settings
from sb3_recurrent_offpolicy.zoo.samplers import SEARCH_SPACE_KEY

#: the rl-zoo3 versions whose ExperimentManager this module is written against (pyproject's ``zoo`` extra;
#: 2.9.0 to 2.9.2 checked)
SUPPORTED_RL_ZOO3 = ">=2.9,<2.10"
#: attributes of an ExperimentManager that the wrappers read (set by its ``__init__``)
READ_ATTRIBUTES = ("algo", "config", "trial_id", "custom_hyperparams", "env_kwargs", "verbose", "n_timesteps")
#: trial user attribute holding the study's ``--hyperparams`` and env kwargs (``repr`` of each value)
OVERRIDES_ATTR = "sb3_recurrent_offpolicy_overrides"

_PATCHED = "_sb3_recurrent_offpolicy_patched"


class UnsupportedRlZoo3Error(RuntimeError):
    """The installed rl-zoo3 lacks a method, argument or attribute that the patches rely on."""


def _unsupported(missing: list[str]) -> UnsupportedRlZoo3Error:
    try:
        version = importlib.metadata.version("rl_zoo3")
    except importlib.metadata.PackageNotFoundError:
        version = "(version unknown)"
    return UnsupportedRlZoo3Error(
        f"sb3-recurrent-offpolicy supports rl-zoo3 {SUPPORTED_RL_ZOO3}, but the installed rl-zoo3 {version} has no "
        f"{', '.join(missing)}: install a supported version (pip install 'rl-zoo3{SUPPORTED_RL_ZOO3}')."
    )


def missing_names(cls: type) -> list[str]:
    """The patched methods, and their arguments that the wrappers read, that ``cls`` (rl-zoo3's ExperimentManager) lacks."""
    missing = []
    for method, (_, arguments) in _PATCHES.items():
        function = getattr(cls, method, None)
        if function is None:
            missing.append(f"ExperimentManager.{method}")
            continue
        parameters = inspect.signature(function).parameters
        missing += [f"argument {name!r} of ExperimentManager.{method}" for name in arguments if name not in parameters]
    return missing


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


def study_overrides(manager: Any) -> dict[str, str]:
    """What a study ran with beyond the YAML entry: its ``--hyperparams`` and env kwargs, each as ``repr``."""
    overrides = dict(manager.custom_hyperparams or {})
    if manager.env_kwargs:
        overrides["env_kwargs"] = manager.env_kwargs
    return {key: repr(value) for key, value in overrides.items()}


def restore_overrides(stored: Mapping[str, str]) -> dict[str, Any]:
    """The values of :func:`study_overrides`; one that is not a Python literal is skipped with a warning."""
    restored = {}
    for key, text in stored.items():
        try:
            restored[key] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            warnings.warn(
                f"The study ran with {key}={text}, which cannot be read back (not a Python literal): pass it again "
                "with --hyperparams to train the trial as it ran.",
                UserWarning,
                stacklevel=2,
            )
    return restored


def _trial_overrides(storage: str, study_name: str, trial_id: int | None) -> dict[str, Any]:
    import optuna

    if storage.endswith(".log"):  # as rl-zoo3 reads a journal file
        storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(storage))  # type: ignore[assignment]
    study = optuna.load_study(storage=storage, study_name=study_name)
    trial = study.best_trial if trial_id is None else study.trials[trial_id]
    return restore_overrides(trial.user_attrs.get(OVERRIDES_ATTR, {}))


def _wrap(cls: type, name: str, make: Callable[[Callable], Callable]) -> None:
    original = getattr(cls, name)
    setattr(cls, name, functools.wraps(original)(make(original)))


def _make_init(original: Callable) -> Callable:
    signature = inspect.signature(original)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        original(self, *args, **kwargs)
        if not _ours(self):
            return
        missing = [f"ExperimentManager attribute {name!r}" for name in READ_ATTRIBUTES if not hasattr(self, name)]
        if missing:
            raise _unsupported(missing)
        self.config = _resolve_config(self.algo, signature.bind(self, *args, **kwargs).arguments.get("config"))
        if self.trial_id == 0:
            self.trial_id = TrialIndex(0)

    return __init__


def _resolve_config(algo: str, config: str | None) -> str:
    """The hyperparameter file of ``--conf-file``: this package's own without one, a named setting
    (``--conf-file cpu``) when no file or module of that name is given, else ``config`` as given."""
    if config is None:
        return str(hyperparams_file(algo))
    named = settings()
    if config not in named or Path(config).exists() or importlib.util.find_spec(config) is not None:
        return config
    if algo not in named[config]:
        raise ValueError(
            f"--conf-file {config}: the {config!r} setting has entries for {', '.join(named[config])} only, not for "
            f"{algo!r}: use one of those algorithms, or give {algo} a hyperparameter file of your own."
        )
    return str(hyperparams_file(algo, config))


def _make_preprocess(original: Callable) -> Callable:
    def _preprocess_hyperparams(self, hyperparams: dict[str, Any]) -> Any:
        if _ours(self):
            self._search_overrides = _parse_search_space(hyperparams.pop(SEARCH_SPACE_KEY, None))
        return original(self, hyperparams)

    return _preprocess_hyperparams


def _make_action_noise(original: Callable) -> Callable:
    def _preprocess_action_noise(self, hyperparams: dict[str, Any], saved_hyperparams: dict[str, Any], env: Any) -> Any:
        if _ours(self):
            overrides = getattr(self, "_search_overrides", {})
            self._search_space = samplers.SearchSpace(env_history_columns(env), _horizon(env), overrides)
        return original(self, hyperparams, saved_hyperparams, env)

    return _preprocess_action_noise


def _make_objective(original: Callable) -> Callable:
    def objective(self, trial: Any) -> float:
        space = getattr(self, "_search_space", None) if _ours(self) else None
        if space is None:
            return original(self, trial)
        trial.set_user_attr(OVERRIDES_ATTR, study_overrides(self))
        if self.verbose > 0:
            print(f"Trial {trial.number} started: {self.n_timesteps} env steps", flush=True)
        with samplers.search_space(space):
            return original(self, trial)

    return objective


def _make_load_trial(original: Callable) -> Callable:
    def load_trial(self, storage: str, study_name: str, trial_id: int | None = None, convert: bool = True) -> dict[str, Any]:
        params = original(self, storage, study_name, trial_id, convert)
        if not (_ours(self) and convert):
            return params
        # YAML < the study's overrides < the trial's parameters (rl-zoo3 then applies this run's --hyperparams)
        return {**_trial_overrides(storage, study_name, trial_id), **params}

    return load_trial


#: ExperimentManager method -> (the wrapper's maker, the method's arguments that the wrapper reads)
_PATCHES: dict[str, tuple[Callable[[Callable], Callable], tuple[str, ...]]] = {
    "__init__": (_make_init, ("config", "trial_id")),
    "_preprocess_hyperparams": (_make_preprocess, ("hyperparams",)),
    "_preprocess_action_noise": (_make_action_noise, ("hyperparams", "saved_hyperparams", "env")),
    "objective": (_make_objective, ("trial",)),
    "load_trial": (_make_load_trial, ("storage", "study_name", "trial_id", "convert")),
}


def patch(cls: type) -> None:
    """Patch ``rl_zoo3.exp_manager.ExperimentManager`` in place (idempotent).

    Raises :class:`UnsupportedRlZoo3Error`, naming the rl-zoo3 version and what is missing, before
    changing anything if ``cls`` lacks a patched method or an argument of it (:func:`missing_names`).
    """
    if cls.__dict__.get(_PATCHED, False):
        return
    missing = missing_names(cls)
    if missing:
        raise _unsupported(missing)
    for name, (make, _) in _PATCHES.items():
        _wrap(cls, name, make)
    setattr(cls, _PATCHED, True)


def patch_experiment_manager(exp_manager: ModuleType) -> None:
    """Start-up hook of ``rl_zoo3.exp_manager``: patch its ExperimentManager."""
    patch(exp_manager.ExperimentManager)
