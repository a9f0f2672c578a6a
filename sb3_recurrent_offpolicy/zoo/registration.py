"""What the start-up hook adds to rl-zoo3: the algorithms and the samplers; where the YAML files are.

The experiment manager's changes are in :mod:`sb3_recurrent_offpolicy.zoo.experiment`. Every
function here is idempotent: the hook may run more than once (explicit registration after the
automatic hook, a reload of an rl-zoo3 module).
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType


def available_algorithms() -> dict[str, type]:
    """The algorithm classes this package provides, by rl-zoo3 name (:data:`sb3_recurrent_offpolicy.ALGORITHMS`)."""
    from sb3_recurrent_offpolicy import ALGORITHMS

    return dict(ALGORITHMS)


def hyperparams_dir() -> Path:
    """The folder of this package's ``<algo>.yml`` files.

    A built wheel carries them inside the package (``zoo/hyperparams``, copied at build time); a
    source checkout or an editable install reads them from the repository's ``hyperparams/``.
    """
    packaged = Path(__file__).with_name("hyperparams")
    return packaged if packaged.is_dir() else Path(__file__).resolve().parents[2] / "hyperparams"


def hyperparams_file(algo: str, setting: str | None = None) -> Path:
    """This package's hyperparameter file of ``algo`` (``rtd3``, ``rsac``, ``rsacd``).

    :param setting: a named setting (:func:`settings`, e.g. ``"cpu"``), selected in rl-zoo3 with
        ``--conf-file NAME``; ``None``: the default entries (the paper's sizes)
    """
    return hyperparams_dir() / f"{algo}.yml" if setting is None else hyperparams_dir() / setting / f"{algo}.yml"


def settings() -> dict[str, list[str]]:
    """The named settings (sub-folders of :func:`hyperparams_dir`) -> the algorithms each has a file for."""
    return {
        folder.name: sorted(path.stem for path in folder.glob("*.yml"))
        for folder in sorted(hyperparams_dir().iterdir())
        if folder.is_dir() and any(folder.glob("*.yml"))
    }


def add_algorithms(utils: ModuleType) -> None:
    """Add the algorithms to ``rl_zoo3.utils.ALGOS`` (the dict train, enjoy and record_video read)."""
    utils.ALGOS.update(available_algorithms())


def add_samplers(hyperparams_opt: ModuleType) -> None:
    """Add the optuna samplers and their ``--trial-id`` converters to rl-zoo3's tables."""
    from sb3_recurrent_offpolicy.zoo import samplers

    for name in available_algorithms():
        hyperparams_opt.HYPERPARAMS_SAMPLER[name] = samplers.sample_recurrent_params
        hyperparams_opt.HYPERPARAMS_CONVERTER[name] = samplers.convert_recurrent_params
