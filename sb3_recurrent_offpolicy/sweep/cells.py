"""The cells of a sweep: one rl-zoo3 training each, named, with a folder and an identity.

A cell is everything that decides what ``python -m rl_zoo3.train`` trains: the algorithm, the env
id, the seed, the budget, the hyperparameter file and overrides, the env kwargs and the evaluation
protocol. Its folder under the sweep's output directory is named after it; ``cell.json`` in that
folder records the cell, so that a rerun can tell a cell it may resume from a different setting
that happens to have the same name.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import itertools
import json
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

#: file in a cell's folder that records the cell
CELL_FILE = "cell.json"
#: the prefix of a hyperparameter override merged into the entry's ``policy_kwargs`` (``policy_kwargs.rnn_type``)
POLICY_KWARG_PREFIX = "policy_kwargs."
_NAME_OK = re.compile(r"^[A-Za-z0-9_.+=-]*$")
#: the Cell fields that map names to Python expressions (merged, not replaced, by a variant) -> their rl-zoo3 flag
_MAPPINGS = {"params": "--hyperparams", "env_kwargs": "--env-kwargs", "eval_env_kwargs": "--eval-env-kwargs"}


@dataclasses.dataclass(frozen=True)
class Cell:
    """One training of a sweep.

    :param algo: rl-zoo3 algorithm name (``rtd3``, ``rsac``, ``rsacd``, or rl-zoo3's own ``td3``, ``sac``, ``dqn``, ...)
    :param env: gymnasium env id
    :param seed: random seed
    :param variant: label of the setting (``""`` for the YAML entry as it is); part of the folder name
    :param n_timesteps: env steps to train (``-1``: the YAML entry's ``n_timesteps``)
    :param params: rl-zoo3 ``--hyperparams`` overrides, ``key -> Python expression`` (``"batch_size": "32"``);
        a key ``policy_kwargs.NAME`` sets one policy keyword argument, keeping the entry's others
    :param conf_file: rl-zoo3 ``--conf-file`` (``None``: the algorithm's own YAML)
    :param env_kwargs: rl-zoo3 ``--env-kwargs``, ``key -> Python expression``
    :param eval_env_kwargs: rl-zoo3 ``--eval-env-kwargs``: the evaluation env's kwargs, which replace
        ``env_kwargs`` there (``{"split": "'eval'"}``: a meta-RL env evaluated on its held-out tasks);
        empty: the evaluation env is made as the training env
    :param eval_freq: env steps between evaluations (rl-zoo3's ``--eval-freq``)
    :param eval_episodes: deterministic episodes per evaluation
    :param checkpoint_freq: env steps between checkpoints (``0``: at every evaluation)
    """

    algo: str
    env: str
    seed: int
    variant: str = ""
    n_timesteps: int = -1
    params: Mapping[str, str] = dataclasses.field(default_factory=dict)
    conf_file: str | None = None
    env_kwargs: Mapping[str, str] = dataclasses.field(default_factory=dict)
    eval_env_kwargs: Mapping[str, str] = dataclasses.field(default_factory=dict)
    eval_freq: int = 10_000
    eval_episodes: int = 10
    checkpoint_freq: int = 0

    def __post_init__(self) -> None:
        if not _NAME_OK.match(self.variant):
            raise ValueError(f"Variant name {self.variant!r} is not usable in a folder name: use letters, digits and _.+=-")
        if self.eval_freq <= 0:
            raise ValueError(f"eval_freq={self.eval_freq}: a sweep cell needs evaluations (the report reads them); use > 0")
        if self.checkpoint_freq < 0 or self.checkpoint_freq % self.eval_freq:
            raise ValueError(
                f"checkpoint_freq={self.checkpoint_freq}: use a multiple of eval_freq={self.eval_freq} (a resumed training "
                "then evaluates on the same grid of env steps), or 0 for a checkpoint at every evaluation"
            )
        for mapping in _MAPPINGS:
            object.__setattr__(self, mapping, dict(getattr(self, mapping)))

    @property
    def name(self) -> str:
        """The folder name: ``<algo>_<env>[_<variant>]_s<seed>``."""
        variant = f"_{self.variant}" if self.variant else ""
        return f"{self.algo}_{self.env}{variant}_s{self.seed}"

    @property
    def group(self) -> str:
        """What the seeds of a report row share: ``<algo>`` or ``<algo>_<variant>``."""
        return f"{self.algo}_{self.variant}" if self.variant else self.algo

    @property
    def every(self) -> int:
        """Env steps between checkpoints."""
        return self.checkpoint_freq or self.eval_freq

    def to_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Cell:
        return cls(**data)

    def same_training(self, other: Cell) -> bool:
        """Whether ``other`` trains the same thing, allowing a different budget (a cell may be extended)."""
        return dataclasses.replace(self, n_timesteps=-1) == dataclasses.replace(other, n_timesteps=-1)

    def train_args(self, log_folder: str | Path, num_threads: int, trained_agent: str | Path | None = None) -> list[str]:
        """The ``python -m rl_zoo3.train`` arguments of this cell (continuing ``trained_agent`` if given)."""
        args = ["--algo", self.algo, "--env", self.env, "--seed", str(self.seed), "-f", str(log_folder)]
        args += ["--num-threads", str(num_threads), "--eval-freq", str(self.eval_freq)]
        args += ["--eval-episodes", str(self.eval_episodes), "-n", str(self.n_timesteps)]
        if self.conf_file:
            args += ["--conf-file", self.conf_file]
        for field, flag in _MAPPINGS.items():
            pairs = getattr(self, field)
            if pairs:
                args += [flag, *(f"{key}:{value}" for key, value in pairs.items())]
        if trained_agent is not None:
            args += ["-i", str(trained_agent)]
        return args


def parse_pairs(items: Sequence[str] | None, sep: str, form: str) -> dict[str, str]:
    """``KEY<sep>VALUE`` items as a dict; a malformed item is a ValueError showing ``form``, the expected shape."""
    pairs = {}
    for item in items or ():
        key, found, value = item.partition(sep)
        if not found or not key or not value:
            raise ValueError(f"Cannot read {item!r}: write {form}")
        pairs[key] = value
    return pairs


def parse_params(items: Sequence[str] | None) -> dict[str, str]:
    """``["batch_size:32", "policy_kwargs.rnn_type:'gru'"]`` -> ``{"batch_size": "32", ...}`` (rl-zoo3's syntax)."""
    return parse_pairs(items, ":", "key:value, with value a Python expression (batch_size:32)")


def _expressions(values: Mapping[str, Any] | None, what: str) -> dict[str, str]:
    """A spec file's values as the Python expressions rl-zoo3's ``--hyperparams`` takes."""
    if values is None:
        return {}
    if not isinstance(values, Mapping):
        raise ValueError(f"{what} must map names to values, got {values!r}")
    return {str(key): repr(value) for key, value in values.items()}


def grid(
    algos: Iterable[str],
    envs: Iterable[str],
    seeds: Iterable[int],
    variants: Mapping[str, Mapping[str, Any]] | None = None,
    **common: Any,
) -> list[Cell]:
    """The cells of ``algos x envs x variants x seeds``.

    :param variants: ``label -> Cell fields`` (``params``, ``n_timesteps``, ...) that differ from
        ``common``; ``params``, ``env_kwargs`` and ``eval_env_kwargs`` are merged into the common ones. ``None``: one
        variant, ``""``.
    :param common: Cell fields shared by every cell
    """
    variants = variants or {"": {}}
    cells = []
    for algo, env, (label, own), seed in itertools.product(algos, envs, variants.items(), seeds):
        own = dict(own)
        fields = {**common, **own}
        for merged in _MAPPINGS:
            fields[merged] = {**common.get(merged, {}), **own.get(merged, {})}
        if isinstance(fields.get("conf_file"), Mapping):  # one hyperparameter file per algorithm
            fields["conf_file"] = fields["conf_file"].get(algo)
        cells.append(Cell(algo=algo, env=env, seed=int(seed), variant=label, **fields))
    return _unique(cells)


def _unique(cells: list[Cell]) -> list[Cell]:
    names = [cell.name for cell in cells]
    if len(set(names)) != len(names):
        raise ValueError(f"The sweep names some cells twice: {sorted({n for n in names if names.count(n) > 1})}")
    return cells


SPEC_KEYS = {"algos", "envs", "seeds", "n_timesteps", "conf_file", "eval_freq", "eval_episodes", "checkpoint_freq"}
SPEC_KEYS |= {*_MAPPINGS, "variants", "grids", "report"}
#: the keys of a sweep file's ``report:`` mapping: the defaults of ``sweep report --spec FILE``
REPORT_KEYS = {"oracle": list, "target": list, "compare": list, "random_episodes": int}


def report_settings(spec: Mapping[str, Any]) -> dict[str, Any]:
    """The report settings a sweep file keeps under ``report:`` (the normalisation and targets its results are read with).

    They live in the sweep file so that the one experiment has one definition; ``sweep report OUT --spec FILE``
    uses them, and a flag given on the command line replaces the file's.
    """
    settings = spec.get("report") or {}
    if not isinstance(settings, Mapping):
        raise ValueError(f"report must be a mapping of {sorted(REPORT_KEYS)}, got {settings!r}")
    unknown = set(settings) - set(REPORT_KEYS)
    if unknown:
        raise ValueError(f"Unknown keys under report: {sorted(unknown)}; the keys are {sorted(REPORT_KEYS)}")
    for key, value in settings.items():
        kind = REPORT_KEYS[key]
        if (
            isinstance(value, bool)
            or not isinstance(value, kind)
            or (kind is list and not all(isinstance(v, str) for v in value))
        ):
            raise ValueError(f"report: {key} must be {'a list of strings' if kind is list else 'an integer'}, got {value!r}")
    return {key: list(value) if isinstance(value, list) else value for key, value in settings.items()}


def cells_from_spec(spec: Mapping[str, Any], base: Mapping[str, Any] | None = None) -> list[Cell]:
    """The cells of a sweep file (a mapping read from YAML).

    Top-level keys: ``algos``, ``envs``, ``seeds`` (lists), the common cell fields (``n_timesteps``,
    ``params``, ``env_kwargs``, ``eval_env_kwargs``, ``conf_file``, ``eval_freq``, ``eval_episodes``,
    ``checkpoint_freq``), and ``variants``: ``label -> fields`` (e.g. ``ctx5: {params:
    {context_length: 5}}``). Values under ``params``, ``env_kwargs`` and ``eval_env_kwargs`` are YAML
    values (``history_inputs: oar``), not Python expressions. ``conf_file`` may map algorithms to
    files (``{td3: baselines/td3.yml}``). ``grids``: a list of such specs, each a grid of its own that
    inherits the top-level keys, for cells that do not form one grid. ``report``: the report's settings
    (:func:`report_settings`), top level only. ``base`` fills what the file does not set (a grid's inherited
    keys; the command line replaces the file's settings with :func:`override` instead).
    """
    unknown = set(spec) - SPEC_KEYS
    if unknown:
        raise ValueError(f"Unknown keys in the sweep file: {sorted(unknown)}; the keys are {sorted(SPEC_KEYS)}")
    report_settings(spec)  # a typo there is refused before anything trains, not at the report
    fields = dict(base or {})
    for key, value in spec.items():
        if key in _MAPPINGS:
            fields[key] = {**fields.get(key, {}), **_expressions(value, key)}
        elif key not in ("variants", "grids", "report"):
            fields[key] = value
    if "grids" in spec:
        if not isinstance(spec["grids"], list):
            raise ValueError(f"grids must be a list of grid specs, got {spec['grids']!r}")
        inherited = {**fields, **({"variants": spec["variants"]} if "variants" in spec else {})}
        return _unique([cell for sub in spec["grids"] for cell in _sub_grid(sub, inherited)])
    variants = {}
    for label, own in (spec.get("variants") or {}).items():
        own = dict(own or {})
        bad = set(own) - (SPEC_KEYS - {"algos", "envs", "seeds", "variants", "grids", "report"})
        if bad:
            raise ValueError(
                f"Variant {label!r} sets {sorted(bad)}: "
                "a variant may set the cell fields, not algos/envs/seeds, grids or report"
            )
        for key in _MAPPINGS:
            if key in own:
                own[key] = _expressions(own[key], f"variant {label!r} {key}")
        variants[str(label)] = own
    missing = [key for key in ("algos", "envs", "seeds") if not fields.get(key)]
    if missing:
        raise ValueError(f"The sweep names no {', '.join(missing)}: give them in the sweep file or on the command line")
    algos, envs, seeds = (fields.pop(key) for key in ("algos", "envs", "seeds"))
    return grid(algos, envs, seeds, variants or None, **fields)


def override(cells: Iterable[Cell], fields: Mapping[str, Any]) -> list[Cell]:
    """``cells`` with ``fields`` in place of theirs: the command line's settings over a sweep file's, variants included.

    ``params``, ``env_kwargs`` and ``eval_env_kwargs`` replace the keys they name and keep each cell's others; a
    ``conf_file`` given here is every cell's.
    """
    changed = []
    for cell in cells:
        new = {key: {**getattr(cell, key), **value} if key in _MAPPINGS else value for key, value in fields.items()}
        changed.append(dataclasses.replace(cell, **new))
    return changed


def _sub_grid(sub: Mapping[str, Any], inherited: Mapping[str, Any]) -> list[Cell]:
    if "grids" in sub:
        raise ValueError("grids cannot be nested")
    if "report" in sub:
        raise ValueError("report belongs to the top level of the sweep file, not to one of its grids")
    base = {key: value for key, value in inherited.items() if key != "variants"}
    if "variants" in inherited and "variants" not in sub:
        sub = {**sub, "variants": inherited["variants"]}
    return cells_from_spec(sub, base)


def matches(name: str, patterns: Sequence[str] | None) -> bool:
    """Whether a cell's folder name matches one of the shell-style ``patterns`` (any name, without patterns)."""
    return not patterns or any(fnmatch.fnmatchcase(name, pattern) for pattern in patterns)


def select(cells: list[Cell], patterns: Sequence[str] | None) -> list[Cell]:
    """The cells whose folder name matches one of the shell-style ``patterns`` (all of them without patterns).

    This is how a sweep too long for one sitting runs in parts (``--only 'rtd3_*_s0'``).
    """
    if not patterns:
        return cells
    chosen = [cell for cell in cells if matches(cell.name, patterns)]
    if not chosen:
        raise ValueError(f"no cell's name matches {' '.join(patterns)}; the names are {', '.join(c.name for c in cells)}")
    return chosen


def read_cell(folder: Path) -> Cell | None:
    """The cell recorded in ``folder``, or ``None`` for a folder that is not a cell's."""
    path = folder / CELL_FILE
    return Cell.from_json(json.loads(path.read_text())) if path.is_file() else None
