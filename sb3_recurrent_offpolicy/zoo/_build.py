"""Build glue (``[tool.setuptools] cmdclass`` in pyproject.toml): ship the start-up hook and the YAML files.

setuptools loads this file by path at build time, without importing the package: it may use
the standard library and setuptools only.

- Regular wheels: the hook files (``.pth``, ``.start`` and the hook module, see
  :mod:`sb3_recurrent_offpolicy.zoo.startup`) go to the root of the wheel, which pip installs
  into site-packages; the repository's ``hyperparams/**/*.yml`` go into the package as
  ``sb3_recurrent_offpolicy/zoo/hyperparams/``.
- Editable wheels (PEP 660): setuptools assembles the editable wheel from the folder it gives
  the ``install`` command as ``install_lib``, so the hook files are written there; the YAML
  files are read in place from the repository.

Both wheels list the files in their RECORD, so ``pip uninstall`` removes them.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools.command.build_py import build_py as _build_py

HERE = Path(__file__).resolve().parent
#: the repository root (this file is sb3_recurrent_offpolicy/zoo/_build.py)
ROOT = HERE.parents[1]
#: top-level module name of the installed copy of startup.py
HOOK_MODULE = "_sb3_recurrent_offpolicy_startup"
#: base name of the .pth and .start files (equal, so that Python 3.15+ runs only the .start entry point)
HOOK_NAME = "sb3_recurrent_offpolicy_zoo"
#: where the YAML files go inside a built package
PACKAGED_HYPERPARAMS = Path("sb3_recurrent_offpolicy", "zoo", "hyperparams")


def hook_files() -> dict[str, str]:
    """File name -> content of the files installed at the top of site-packages."""
    return {
        f"{HOOK_MODULE}.py": (HERE / "startup.py").read_text(encoding="utf-8"),
        f"{HOOK_NAME}.pth": (
            "# sb3-recurrent-offpolicy: registers rtd3/rsac/rsacd with rl-zoo3 and the zoo_envs ids with gymnasium when they\n"
            "# are imported (see sb3_recurrent_offpolicy/zoo/startup.py); SB3_RECURRENT_OFFPOLICY_NO_HOOK=1 disables it\n"
            f"import {HOOK_MODULE}; {HOOK_MODULE}.install()\n"
        ),
        f"{HOOK_NAME}.start": f"# sb3-recurrent-offpolicy start-up hook (PEP 829)\n{HOOK_MODULE}:install\n",
    }


def yaml_files() -> list[Path]:
    """The repository's hyperparameter files, relative to ``hyperparams/`` (named settings in sub-folders)."""
    source = ROOT / "hyperparams"
    return sorted(path.relative_to(source) for path in source.rglob("*.yml"))


class build_py(_build_py):
    """setuptools' build_py, plus the start-up hook files and the packaged YAML files."""

    def run(self) -> None:
        super().run()
        site_root = Path(self._site_root())
        site_root.mkdir(parents=True, exist_ok=True)
        for name, content in hook_files().items():
            (site_root / name).write_text(content, encoding="utf-8")
        if not self.editable_mode:
            target = Path(self.build_lib, PACKAGED_HYPERPARAMS)
            for name in yaml_files():
                (target / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(ROOT / "hyperparams" / name, target / name)

    def _site_root(self) -> str:
        if self.editable_mode:
            # setuptools' editable_wheel points install_lib at the unpacked editable wheel
            return self.get_finalized_command("install").install_lib
        return self.build_lib

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        outputs = list(super().get_outputs(include_bytecode))
        if not self.editable_mode:
            outputs += [str(Path(self.build_lib, name)) for name in hook_files()]
            outputs += [str(Path(self.build_lib, PACKAGED_HYPERPARAMS, name)) for name in yaml_files()]
        return outputs
