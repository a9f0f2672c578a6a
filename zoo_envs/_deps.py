"""Lazy imports of the optional simulators, with an error that names the pip extra to install.

The registry (``zoo_envs/__init__.py``) never imports a simulator; the env builders call
:func:`require` when an env is actually made.
"""

from __future__ import annotations

import importlib
from types import ModuleType

#: simulator module -> extra of ``sb3-recurrent-offpolicy`` that installs it
EXTRAS: dict[str, str] = {
    "pybullet": "bullet",
    "pybullet_envs_gymnasium": "bullet",
    "mujoco": "mujoco",
}


class MissingSimulatorError(ImportError):
    """Raised when an env needs a simulator that is not installed."""


def require(module: str) -> ModuleType:
    """Import ``module`` or raise :class:`MissingSimulatorError` naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        extra = EXTRAS.get(top)
        if extra is None:
            raise
        raise MissingSimulatorError(
            f"This environment needs the optional simulator '{top}', which could not be imported "
            f'({exc}). Install it with: pip install "sb3-recurrent-offpolicy[{extra}]"'
        ) from exc
