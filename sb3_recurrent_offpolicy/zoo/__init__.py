"""rl-zoo3 integration: ``rtd3``, ``rsac`` and ``rsacd``, their YAML files and optuna samplers.

Installed with pip, the package's start-up hook (:mod:`sb3_recurrent_offpolicy.zoo.startup`)
registers everything when gymnasium or rl-zoo3 is imported, so ``python -m rl_zoo3.train --algo
rtd3 --env HopperV-v0`` works as typed. Importing this module registers everything explicitly,
with or without the hook (e.g. with ``SB3_RECURRENT_OFFPOLICY_NO_HOOK=1``)::

    import sb3_recurrent_offpolicy.zoo  # noqa: F401
    from rl_zoo3 import ALGOS           # now has "rtd3", "rsac", "rsacd"

``python -m sb3_recurrent_offpolicy.zoo train --algo rtd3 --env HopperV-v0`` runs an rl-zoo3
script after that explicit registration. See ``docs/rl_zoo.md``.
"""

from sb3_recurrent_offpolicy.zoo.registration import available_algorithms, hyperparams_dir, hyperparams_file
from sb3_recurrent_offpolicy.zoo.startup import install as _install_hook


def register() -> None:
    """Register the algorithms, samplers, YAML files (with rl-zoo3) and env ids (with gymnasium); idempotent.

    rl-zoo3 modules imported later are registered as they load; those already imported, now.
    """
    _install_hook(force=True)


register()

__all__ = ["available_algorithms", "hyperparams_dir", "hyperparams_file", "register"]
