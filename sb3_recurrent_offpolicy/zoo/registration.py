"""What the start-up hook adds to rl-zoo3: algorithms, samplers, and the experiment manager's defaults.

Every function here is idempotent: the hook may run more than once (explicit registration after
the automatic hook, a reload of an rl-zoo3 module).
"""

from __future__ import annotations

import functools
import importlib
import warnings
from pathlib import Path
from types import ModuleType

#: rl-zoo3 algorithm name -> (module, class). ``rsacd`` is registered only once its module exists.
ALGORITHMS: dict[str, tuple[str, str]] = {
    "rtd3": ("sb3_recurrent_offpolicy.rtd3", "RecurrentTD3"),
    "rsac": ("sb3_recurrent_offpolicy.rsac", "RecurrentSAC"),
    "rsacd": ("sb3_recurrent_offpolicy.rsacd", "RecurrentSACD"),
}
#: algorithms skipped silently while their module does not exist yet
OPTIONAL = frozenset({"rsacd"})


@functools.cache
def available_algorithms() -> dict[str, type]:
    """The algorithm classes this package provides, by rl-zoo3 name.

    An optional algorithm whose module does not exist is skipped silently; one whose module fails
    to import is skipped with a warning, so that it never takes the others down with it.
    """
    found = {}
    for name, (module_name, class_name) in ALGORITHMS.items():
        try:
            found[name] = getattr(importlib.import_module(module_name), class_name)
        except (ImportError, AttributeError) as error:
            if name not in OPTIONAL:
                raise
            if not (isinstance(error, ModuleNotFoundError) and error.name == module_name):
                warnings.warn(
                    f"rl-zoo3 algorithm {name!r} not registered: {module_name}.{class_name}: {error!r}",
                    RuntimeWarning,
                    stacklevel=2,
                )
    return found


def hyperparams_dir() -> Path:
    """The folder of this package's ``<algo>.yml`` files.

    A built wheel carries them inside the package (``zoo/hyperparams``, copied at build time); a
    source checkout or an editable install reads them from the repository's ``hyperparams/``.
    """
    packaged = Path(__file__).with_name("hyperparams")
    return packaged if packaged.is_dir() else Path(__file__).resolve().parents[2] / "hyperparams"


def hyperparams_file(algo: str) -> Path:
    """This package's hyperparameter file of ``algo`` (``rtd3``, ``rsac``, ``rsacd``)."""
    return hyperparams_dir() / f"{algo}.yml"


def add_algorithms(utils: ModuleType) -> None:
    """Add the algorithms to ``rl_zoo3.utils.ALGOS`` (the dict train, enjoy and record_video read)."""
    utils.ALGOS.update(available_algorithms())


def add_samplers(hyperparams_opt: ModuleType) -> None:
    """Add the optuna samplers and their ``--trial-id`` converters to rl-zoo3's tables."""
    from sb3_recurrent_offpolicy.zoo import samplers

    for name in available_algorithms():
        hyperparams_opt.HYPERPARAMS_SAMPLER[name] = samplers.sample_recurrent_params
        hyperparams_opt.HYPERPARAMS_CONVERTER[name] = samplers.convert_recurrent_params


def patch_experiment_manager(exp_manager: ModuleType) -> None:
    """Make rl-zoo3's ExperimentManager read this package's YAML files and feed the samplers."""
    from sb3_recurrent_offpolicy.zoo import experiment

    experiment.patch(exp_manager.ExperimentManager)
