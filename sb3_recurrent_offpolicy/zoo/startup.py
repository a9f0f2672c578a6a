"""Start-up hook: registers this package with gymnasium and rl-zoo3 when (and only when) they are imported.

rl-zoo3 validates ``--algo`` against ``rl_zoo3.utils.ALGOS`` before it imports ``--gym-packages``
and has no plugin entry points, so a pip-installed package can only add algorithms by running
code before rl-zoo3's argument parser. The wheel therefore installs, at the top of
site-packages:

- ``sb3_recurrent_offpolicy_zoo.pth`` with the line
  ``import _sb3_recurrent_offpolicy_startup; _sb3_recurrent_offpolicy_startup.install()``
  (Python up to 3.14 runs ``import`` lines of ``.pth`` files at start-up);
- ``sb3_recurrent_offpolicy_zoo.start`` with ``_sb3_recurrent_offpolicy_startup:install``
  (PEP 829, Python 3.15+, which then ignores the ``.pth`` import line);
- ``_sb3_recurrent_offpolicy_startup.py``, a copy of this file.

``pip uninstall`` removes all three (they are in the wheel's RECORD).

:func:`install` only puts a small finder at the front of ``sys.meta_path``. The finder ignores
every import except the modules named in :data:`HOOKS`; for those it lets the regular finders
locate the module and, once the module has finished executing, runs the hook's target with
the module. Nothing is imported at interpreter start-up: this file uses the standard library
only, and torch / Stable-Baselines3 are imported when rl-zoo3 itself imports them. A hook that
fails emits a warning and leaves the module as it was, so a missing or broken dependency never
breaks Python or rl-zoo3.

Set the environment variable ``SB3_RECURRENT_OFFPOLICY_NO_HOOK=1`` to switch the automatic hook
off; ``import sb3_recurrent_offpolicy.zoo`` registers everything explicitly, hook or not.
"""

from __future__ import annotations

import importlib
import os
import sys
import warnings
from types import ModuleType
from typing import Any

#: environment variable that switches the automatic start-up hook off (any value but "" or "0")
DISABLE_VARIABLE = "SB3_RECURRENT_OFFPOLICY_NO_HOOK"

#: watched module -> ``"module"`` (import it) or ``"module:function"`` (call it with the watched module).
#: The gymnasium hook imports ``zoo_envs`` only: it registers string entry points, no simulator, no torch.
HOOKS: dict[str, str] = {
    "gymnasium": "zoo_envs",
    "rl_zoo3.utils": "sb3_recurrent_offpolicy.zoo.registration:add_algorithms",
    "rl_zoo3.hyperparams_opt": "sb3_recurrent_offpolicy.zoo.registration:add_samplers",
    "rl_zoo3.exp_manager": "sb3_recurrent_offpolicy.zoo.experiment:patch_experiment_manager",
}

#: attribute that marks the finder, whichever copy of this module created it
_MARK = "_sb3_recurrent_offpolicy_hook"


def run_hook(name: str, module: ModuleType) -> bool:
    """Run the hook of the watched module ``name``; warn (never raise) if it fails. Return success."""
    target_module, _, function = HOOKS[name].partition(":")
    try:
        target = importlib.import_module(target_module)
        if function:
            getattr(target, function)(module)
    except Exception as error:  # a hook must never break the import that triggered it
        warnings.warn(
            f"sb3-recurrent-offpolicy could not register itself with {name} ({HOOKS[name]} failed: {error!r}). "
            f"{name} works as usual without this package's additions; `import sb3_recurrent_offpolicy.zoo` "
            f"registers them explicitly and shows the full error. Set {DISABLE_VARIABLE}=1 to silence this.",
            RuntimeWarning,
            stacklevel=2,
        )
        return False
    return True


class _HookedLoader:
    """Delegates to the module's real loader and runs the hook once the module has executed."""

    def __init__(self, loader: Any, name: str) -> None:
        self._loader = loader
        self._name = name

    def __getattr__(self, attribute: str) -> Any:
        return getattr(self._loader, attribute)

    def create_module(self, spec: Any) -> ModuleType | None:
        return self._loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self._loader.exec_module(module)
        # leave no trace: the module keeps its real loader
        module.__loader__ = self._loader
        if getattr(module, "__spec__", None) is not None:
            module.__spec__.loader = self._loader
        run_hook(self._name, module)


class _PostImportFinder:
    """Meta path finder that finds nothing itself: it wraps the loader of the watched modules."""

    _sb3_recurrent_offpolicy_hook = True

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        if fullname not in HOOKS:
            return None
        for finder in sys.meta_path:
            if getattr(finder, _MARK, False) or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(fullname, path, target)
            if spec is not None:
                if spec.loader is not None and hasattr(spec.loader, "exec_module"):
                    spec.loader = _HookedLoader(spec.loader, fullname)
                return spec
        return None


def installed() -> bool:
    """Whether a finder of this hook (from any copy of this module) is on ``sys.meta_path``."""
    return any(getattr(finder, _MARK, False) for finder in sys.meta_path)


def _loaded(name: str) -> ModuleType | None:
    module = sys.modules.get(name)
    initializing = getattr(getattr(module, "__spec__", None), "_initializing", False)
    return None if module is None or initializing else module


def install(force: bool = False) -> bool:
    """Install the hook (idempotent) and run the hooks of watched modules that are already imported.

    :param force: install even if ``SB3_RECURRENT_OFFPOLICY_NO_HOOK`` is set (explicit registration)
    :return: whether the hook is active
    """
    if not force and os.environ.get(DISABLE_VARIABLE, "").strip() not in ("", "0"):
        return False
    try:
        if not installed():
            sys.meta_path.insert(0, _PostImportFinder())
        for name in HOOKS:
            module = _loaded(name)
            if module is not None:
                run_hook(name, module)
    except Exception as error:  # start-up code must never break the interpreter
        warnings.warn(f"sb3-recurrent-offpolicy start-up hook failed: {error!r}", RuntimeWarning, stacklevel=2)
        return False
    return True
