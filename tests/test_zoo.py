"""rl-zoo3 and optuna integration: start-up hook, YAML files, samplers, and the rl-zoo3 commands as typed.

The subprocess tests run ``python -m rl_zoo3.<script>`` with tiny budgets and networks
(``-n``, ``--hyperparams``) and need the package installed with its start-up hook
(``pip install -e .`` or ``pip install .``); after editing ``sb3_recurrent_offpolicy/zoo/startup.py``
reinstall, since site-packages holds a copy of it.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import optuna
import pytest
import yaml
from rl_zoo3.callbacks import TrialEvalCallback

import sb3_recurrent_offpolicy.zoo  # noqa: F401  (explicit registration: this process may run without the hook)
import zoo_envs
from sb3_recurrent_offpolicy.zoo import available_algorithms, hyperparams_file, startup
from sb3_recurrent_offpolicy.zoo import experiment as experiment_patches
from sb3_recurrent_offpolicy.zoo.samplers import (
    FACTORS,
    SearchSpace,
    convert_recurrent_params,
    sample_recurrent_params,
    train_schedule,
    yaml_entry,
)

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
#: a few hundred steps of training with small networks
TINY = ["learning_starts:100", "batch_size:8", "context_length:8", "buffer_size:5000"]
pytestmark = pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")


def tiny_policy(history_inputs: str) -> str:
    return f"policy_kwargs:dict(history_inputs='{history_inputs}', rnn_hidden_size=16, net_arch=[16])"


def run(
    command: list[str], cwd: Path, hook: bool = True, timeout: int = 400, check: bool = True
) -> subprocess.CompletedProcess:
    """Run ``command`` with the start-up hook on (default) or switched off; fail with its output on error."""
    env = {k: v for k, v in os.environ.items() if k != startup.DISABLE_VARIABLE}
    if not hook:
        env[startup.DISABLE_VARIABLE] = "1"
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    if check:
        assert result.returncode == 0, f"{' '.join(command)}\n{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
    return result


def python_json(code: str, cwd: Path, hook: bool = True, flags: tuple[str, ...] = ("-I",)) -> dict:
    """Run ``code`` in a fresh interpreter (isolated: cwd not on sys.path); it prints one JSON line last."""
    return json.loads(run([PYTHON, *flags, "-c", code], cwd, hook).stdout.strip().splitlines()[-1])


def zoo(script: str, *args: str, cwd: Path, hook: bool = True) -> str:
    threads = ["--num-threads", "1"] if script in ("train", "enjoy") else []
    result = run([PYTHON, "-m", f"rl_zoo3.{script}", *threads, *args], cwd, hook)
    return result.stdout + result.stderr


def experiment(algo: str, env_id: str, log_folder: Path, **kwargs):
    from rl_zoo3.exp_manager import ExperimentManager

    return ExperimentManager(
        argparse.Namespace(), algo, env_id, str(log_folder), eval_freq=-1, verbose=0, seed=0, device="cpu", **kwargs
    )


# ---------------------------------------------------------------------------------------------- start-up hook
_HEAVY = ("torch", "numpy", "gymnasium", "stable_baselines3", "rl_zoo3", "optuna", "sb3_recurrent_offpolicy", "zoo_envs")
_LOADED = f"sorted({{m.split('.')[0] for m in sys.modules}} & {set(_HEAVY)!r})"
_REGISTERED = """
import gymnasium as gym
from rl_zoo3.utils import ALGOS
from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER
state = dict(algos=sorted(a for a in ALGOS if a.startswith('r')),
             samplers=sorted(a for a in HYPERPARAMS_SAMPLER if a.startswith('r')),
             env='HopperV-v0' in gym.registry)
"""


def test_hook_is_installed_and_imports_nothing_at_start_up(tmp_path):
    code = f"""
import sys, json
at_start = {_LOADED}
import _sb3_recurrent_offpolicy_startup as hook
import gymnasium as gym
after_gymnasium = sorted(set({_LOADED}) - {{'gymnasium', 'numpy', 'zoo_envs'}})
registered_by_gymnasium = 'HopperV-v0' in gym.registry
{_REGISTERED}
print(json.dumps(dict(at_start=at_start, hook=hook.installed(), file=hook.__file__, after_gymnasium=after_gymnasium,
                      registered_by_gymnasium=registered_by_gymnasium, **state)))
"""
    found = python_json(code, tmp_path)
    assert found["hook"] and found["at_start"] == [], "the .pth hook must import nothing heavy at start-up"
    assert found["after_gymnasium"] == [] and found["registered_by_gymnasium"], "gymnasium's hook imports zoo_envs only"
    assert {"rtd3", "rsac"} <= set(found["algos"]) and set(found["algos"]) == set(found["samplers"])
    installed = Path(found["file"]).read_text()
    assert installed == (ROOT / "sb3_recurrent_offpolicy/zoo/startup.py").read_text(), (
        f"{found['file']} is a stale copy of sb3_recurrent_offpolicy/zoo/startup.py: reinstall the package (pip install -e .)"
    )


def test_without_the_hook_nothing_is_registered_until_the_explicit_import(tmp_path):
    code = f"""
import sys, json
{_REGISTERED}
before = state
import sb3_recurrent_offpolicy.zoo
{_REGISTERED}
import rl_zoo3.exp_manager as em
print(json.dumps(dict(before=before, after=state, patched=em.ExperimentManager._sb3_recurrent_offpolicy_patched)))
"""
    found = python_json(code, tmp_path, hook=False)
    assert found["before"] == {"algos": [], "samplers": [], "env": False}
    assert {"rtd3", "rsac"} <= set(found["after"]["algos"]) and found["after"]["env"] and found["patched"]
    # without site (-S) no .pth file runs at all: the package alone registers nothing. The site-packages folders
    # come from this process: under -S, site.getsitepackages() of a virtualenv's python names the base interpreter's
    folders = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], str(ROOT)]
    path = f"import sys, json; sys.path += {folders!r}"
    code = f"{path}\n{_REGISTERED}\nprint(json.dumps(state))"
    assert python_json(code, tmp_path, flags=("-I", "-S")) == {"algos": [], "samplers": [], "env": False}


def test_a_failing_hook_warns_and_rl_zoo3_still_works(tmp_path):
    code = """
import sys, json
sys.modules['sb3_recurrent_offpolicy.rtd3'] = None  # the package cannot be imported
import rl_zoo3.utils as utils
print(json.dumps(dict(ppo='ppo' in utils.ALGOS, rtd3='rtd3' in utils.ALGOS)))
"""
    result = run([PYTHON, "-I", "-c", code], tmp_path)
    assert json.loads(result.stdout.splitlines()[-1]) == {"ppo": True, "rtd3": False}
    assert "could not register itself with rl_zoo3.utils" in result.stderr


@pytest.fixture
def watched(tmp_path, monkeypatch):
    """A fresh hook finder watching a throwaway module ``watched_module`` (hook target: ``hook_target``)."""
    (tmp_path / "watched_module.py").write_text("VALUE = 41\n")
    (tmp_path / "hook_target.py").write_text("def hook(module):\n    module.SEEN = module.VALUE + 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sys, "meta_path", [startup._PostImportFinder(), *sys.meta_path])
    for name in ("watched_module", "hook_target"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    return lambda target: monkeypatch.setitem(startup.HOOKS, "watched_module", target)


def test_the_hook_runs_once_the_module_has_executed_and_leaves_its_loader(watched):
    watched("hook_target:hook")
    import watched_module

    assert watched_module.SEEN == 42
    assert (
        type(watched_module.__loader__).__name__ == "SourceFileLoader"
        and watched_module.__spec__.loader is watched_module.__loader__
    )


def test_a_broken_hook_target_warns_and_the_module_still_imports(watched):
    watched("hook_target:no_such_function")
    with pytest.warns(RuntimeWarning, match="could not register itself with watched_module"):
        import watched_module
    assert watched_module.VALUE == 41


def test_the_disable_variable_switches_the_automatic_hook_off(monkeypatch):
    monkeypatch.setenv(startup.DISABLE_VARIABLE, "1")
    monkeypatch.setattr(sys, "meta_path", [f for f in sys.meta_path if not getattr(f, startup._MARK, False)])
    assert not startup.install() and not startup.installed()
    assert startup.install(force=True) and startup.installed()


def test_subprocess_envs_get_the_env_ids_from_the_hook(tmp_path):
    code = """
import gymnasium as gym
from stable_baselines3.common.vec_env import SubprocVecEnv
env = SubprocVecEnv([lambda: gym.make('PendulumV-v0')], start_method='forkserver')  # a fresh interpreter
print(env.observation_space.shape)
env.close()
"""
    assert run([PYTHON, "-I", "-c", code], tmp_path).stdout.strip().endswith("(1,)")
    assert run([PYTHON, "-I", "-c", code], tmp_path, hook=False, check=False).returncode != 0


def test_build_glue_ships_the_hook_in_regular_and_editable_wheels(tmp_path):
    project = tmp_path / "project"
    project.mkdir()
    for name in (
        "pyproject.toml",
        "setup.cfg",
        "README.md",
        "MANIFEST.in",
        "sb3_recurrent_offpolicy",
        "zoo_envs",
        "hyperparams",
    ):
        copy = shutil.copytree if (ROOT / name).is_dir() else shutil.copyfile
        copy(
            ROOT / name,
            project / name,
            **({"ignore": shutil.ignore_patterns("__pycache__")} if copy is shutil.copytree else {}),
        )
    code = "import sys; from setuptools import build_meta; print(getattr(build_meta, sys.argv[1])(sys.argv[2]))"
    regular, editable = (
        run([PYTHON, "-c", code, hook, str(tmp_path / "dist")], project).stdout.split()[-1]
        for hook in ("build_wheel", "build_editable")
    )
    hook = {"_sb3_recurrent_offpolicy_startup.py", "sb3_recurrent_offpolicy_zoo.pth", "sb3_recurrent_offpolicy_zoo.start"}
    yamls = {f"sb3_recurrent_offpolicy/zoo/hyperparams/{a}.yml" for a in ("rtd3", "rsac", "rsacd", "cpu/rtd3")}
    for wheel, expected in ((regular, hook | yamls), (editable, hook)):
        with zipfile.ZipFile(tmp_path / "dist" / wheel) as archive:
            record = archive.read(next(n for n in archive.namelist() if n.endswith(".dist-info/RECORD"))).decode()
            listed = {line.split(",")[0] for line in record.splitlines()}
            assert expected <= listed, f"{wheel}: pip uninstall removes the RECORD's files; missing {expected - listed}"
            assert (
                archive.read("sb3_recurrent_offpolicy_zoo.start")
                .decode()
                .strip()
                .endswith("_sb3_recurrent_offpolicy_startup:install")
            )
            pth = [
                line
                for line in archive.read("sb3_recurrent_offpolicy_zoo.pth").decode().splitlines()
                if not line.startswith("#")
            ]
            assert pth == ["import _sb3_recurrent_offpolicy_startup; _sb3_recurrent_offpolicy_startup.install()"]


# ---------------------------------------------------------------------------------------------- rl-zoo3 commands
def test_train_enjoy_and_record_video_as_typed(tmp_path):
    out = zoo(
        "train", "--algo", "rtd3", "--env", "HopperV-v0", "-n", "300", "--vec-env", "subproc", "--eval-freq", "200",
        "--eval-episodes", "1", "--seed", "0", "--hyperparams", *TINY, tiny_policy("oar"), cwd=tmp_path,
    )  # fmt: skip
    assert "Eval num_timesteps=200" in out  # the EvalCallback's env got the YAML's HistoryWrapper too
    run_dir = tmp_path / "logs/rtd3/HopperV-v0_1"
    assert (run_dir / "HopperV-v0.zip").is_file()
    config = yaml.load((run_dir / "HopperV-v0/config.yml").read_text(), Loader=yaml.UnsafeLoader)
    assert config["env_wrapper"] == [{"sb3_recurrent_offpolicy.common.history.HistoryWrapper": {"history_inputs": "oar"}}]

    out = zoo("enjoy", "--algo", "rtd3", "--env", "HopperV-v0", "-f", "logs", "--no-render", "-n", "300", cwd=tmp_path)
    returns = [float(r) for r in re.findall(r"Episode Reward: (-?[\d.]+)", out)]
    assert returns and re.search(r"Mean reward: -?[\d.]+", out)

    if importlib.util.find_spec("moviepy") is not None:
        zoo("record_video", "--algo", "rtd3", "--env", "HopperV-v0", "-f", "logs", "-n", "20", "--no-render", cwd=tmp_path)
        assert list((run_dir / "videos").glob("*.mp4"))


def test_explicit_alternative_runs_rl_zoo3_without_the_hook(tmp_path):
    command = [PYTHON, "-m", "sb3_recurrent_offpolicy.zoo", "train", "--algo", "rsac", "--env", "PendulumV-v0", "-n", "300"]
    run([*command, "--eval-freq", "-1", "--num-threads", "1", "--hyperparams", *TINY, tiny_policy("or")], tmp_path, hook=False)
    assert (tmp_path / "logs/rsac/PendulumV-v0_1/PendulumV-v0.zip").is_file()
    with pytest.raises(SystemExit, match="usage"):
        from sb3_recurrent_offpolicy.zoo.__main__ import main

        main(["no-such-script"])


def test_optimize_with_two_concurrent_workers_and_a_file_storage(tmp_path):
    script = [PYTHON, str(ROOT / "scripts/distributed_tuning.py"), "--workers", "2", "--trials-per-worker", "1"]
    out = run([*script, "--storage", "journal", "--out", str(tmp_path), "--steps", "300"], tmp_path).stdout
    assert "2 trials, 2 finished" in out and int(re.search(r"same time\): (\d+)", out).group(1)) >= 1, out
    study = optuna.load_study(
        study_name="distributed-demo",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(tmp_path / "study.log"))),
    )
    assert all(t.state == optuna.trial.TrialState.COMPLETE and set(t.params) == set(FACTORS) for t in study.trials)

    # --trial-id 0 (rl-zoo3 itself skips trial 0) reads trial 0 back through the converter, with the study's
    # --hyperparams (the workers pass learning_starts:200; the YAML entry says 1000)
    manager = experiment(
        "rtd3", "PendulumV-v0", tmp_path, storage=str(tmp_path / "study.log"), study_name="distributed-demo", trial_id=0
    )
    hyperparams, _ = manager.read_hyperparameters()
    expected = convert_recurrent_params(study.trials[0].params)
    assert {k: hyperparams[k] for k in expected} == expected
    assert _entries("rtd3")["PendulumV-v0"]["learning_starts"] == 1000 and hyperparams["learning_starts"] == 200
    assert hyperparams["search_space"]["net_arch"] == ["small"]  # the study's narrowed space, popped before the model
    model, _ = manager.setup_experiment()
    assert model.learning_starts == 200 and model.context_length == expected["context_length"]
    model.env.close()
    # this run's own --hyperparams still win
    again = experiment("rtd3", "PendulumV-v0", tmp_path, storage=str(tmp_path / "study.log"), study_name="distributed-demo",
                       trial_id=0, hyperparams={"learning_starts": 300})  # fmt: skip
    assert again.read_hyperparameters()[0]["learning_starts"] == 300


@pytest.mark.skipif(
    shutil.which("initdb") is None
    or importlib.util.find_spec("psycopg") is None
    and importlib.util.find_spec("psycopg2") is None,
    reason="needs the PostgreSQL server binaries (initdb, pg_ctl) and a driver (psycopg or psycopg2)",
)
def test_distributed_tuning_on_a_local_postgresql_server(tmp_path):
    script = [PYTHON, str(ROOT / "scripts/distributed_tuning.py"), "--workers", "2", "--trials-per-worker", "1"]
    out = run([*script, "--storage", "postgres", "--out", str(tmp_path), "--steps", "300"], tmp_path).stdout
    assert "2 trials, 2 finished" in out and "PostgreSQL stopped" in out, out
    data = Path(re.search(r"\(data (\S+)\)", out).group(1))
    assert not data.parent.exists(), "the server's data folder is removed"


# ---------------------------------------------------------------------------------------------- rl-zoo3 versions
def test_the_installed_rl_zoo3_has_every_name_the_patches_use(tmp_path):
    from packaging.requirements import Requirement
    from rl_zoo3.exp_manager import ExperimentManager

    missing = experiment_patches.missing_names(ExperimentManager)
    assert not missing, (
        f"rl-zoo3 {importlib.metadata.version('rl_zoo3')} lacks {missing}: update zoo/experiment.py and the pin"
    )
    manager = experiment("rtd3", "PendulumV-v0", tmp_path)  # the patched __init__ checks the attributes it reads
    assert all(hasattr(manager, name) for name in experiment_patches.READ_ATTRIBUTES)
    pin = next(Requirement(r) for r in _pyproject()["project"]["optional-dependencies"]["zoo"] if r.startswith("rl-zoo3"))
    assert str(pin.specifier) == str(Requirement(f"rl-zoo3{experiment_patches.SUPPORTED_RL_ZOO3}").specifier)
    assert pin.specifier.contains(importlib.metadata.version("rl_zoo3")), "the installed rl-zoo3 is outside the pin"


def test_patch_names_the_rl_zoo3_version_and_what_is_missing():
    class OldManager:  # an rl-zoo3 without _preprocess_action_noise, with an objective that takes no trial
        def __init__(self, args, algo, env_id, log_folder, config=None, trial_id=None): ...
        def _preprocess_hyperparams(self, hyperparams): ...
        def objective(self, study): ...
        def load_trial(self, storage, study_name, trial_id=None, convert=True): ...

    version = importlib.metadata.version("rl_zoo3")
    with pytest.raises(experiment_patches.UnsupportedRlZoo3Error, match=(
        rf"rl-zoo3 >=2.9,<2.10, but the installed rl-zoo3 {re.escape(version)} has no "
        r"ExperimentManager._preprocess_action_noise, argument 'trial' of ExperimentManager.objective"
    )):  # fmt: skip
        experiment_patches.patch(OldManager)
    assert "objective" in OldManager.__dict__ and not hasattr(OldManager, "_sb3_recurrent_offpolicy_patched")

    class NoCustomHyperparams(OldManager):  # every method, but __init__ sets none of the attributes read
        def _preprocess_action_noise(self, hyperparams, saved_hyperparams, env): ...
        def objective(self, trial): ...

    experiment_patches.patch(NoCustomHyperparams)
    manager = NoCustomHyperparams.__new__(NoCustomHyperparams)
    manager.algo = "rtd3"
    with pytest.raises(experiment_patches.UnsupportedRlZoo3Error, match="has no ExperimentManager attribute 'config'"):
        manager.__init__(None, "rtd3", "PendulumV-v0", ".")


# ---------------------------------------------------------------------------------------------- YAML files
def _pyproject() -> dict:
    import tomllib

    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _entries(algo: str) -> dict:
    return yaml.safe_load(hyperparams_file(algo).read_text())


#: rl-zoo3's own POMDP ids (rl_zoo3.import_envs: velocities masked), the ids of ppo_lstm's entries
NOVEL_CONTINUOUS = {"PendulumNoVel-v1", "MountainCarContinuousNoVel-v0", "LunarLanderContinuousNoVel-v3"}
NOVEL_DISCRETE = {"CartPoleNoVel-v1", "MountainCarNoVel-v0", "LunarLanderNoVel-v3"}


def test_yaml_files_cover_every_env_id():
    import rl_zoo3.import_envs  # noqa: F401  (registers the NoVel ids)

    continuous, discrete = set(_entries("rtd3")) - {"default"}, set(_entries("rsacd")) - {"default"}
    assert set(_entries("rsac")) - {"default"} == continuous
    assert continuous | discrete == set(zoo_envs.ENV_IDS) | NOVEL_CONTINUOUS | NOVEL_DISCRETE and not continuous & discrete
    credit = {"DelayedCatch-v0", "KeyToDoor-v0"}
    assert discrete - NOVEL_DISCRETE == {"CartPoleOracle-v0", "CartPoleP-v0", "CartPoleV-v0"} | credit
    novel = {env_id for env_id in gym.registry if "NoVel" in env_id}
    assert novel == NOVEL_CONTINUOUS | NOVEL_DISCRETE, "rl-zoo3 registers other NoVel ids now: give them entries"


#: (algo, env id) -> the paper's variant and budget:
#: rnn, context, history inputs, env steps, training ratio as (train_freq, gradient_steps)
PAPER = {
    ("rtd3", "HopperV-v0"): ("gru", 64, "oa", 1.5e6, (1, 1)),
    ("rtd3", "AntP-v0"): ("gru", 64, "oa", 1.5e6, (1, 1)),
    ("rtd3", "SemiCircle-v0"): ("lstm", 64, "or", 1.5e6, (3, 1)),
    ("rtd3", "Wind-v0"): ("lstm", 64, "oa", 7.5e5, (3, 2)),
    ("rtd3", "CheetahVel-v0"): ("lstm", 64, "oar", 5e6, (50, 1)),
    ("rsac", "CheetahDir-v0"): ("gru", -1, "oard", 2e7, (50, 1)),
    ("rsac", "AntDir-v0"): ("gru", -1, "oard", 3e7, (50, 1)),
    ("rsac", "HumanoidDir-v0"): ("gru", -1, "oard", 3e7, (50, 1)),
    ("rtd3", "WalkerRobust-v0"): ("lstm", 64, "o", 3e6, (5, 1)),
    ("rtd3", "HopperGeneralizeE-v0"): ("lstm", 64, "o", 3e6, (5, 1)),
}


@pytest.mark.parametrize("algo_env", sorted(PAPER))
def test_yaml_entries_carry_the_papers_best_variant_and_budget(algo_env):
    entry = _entries(algo_env[0])[algo_env[1]]
    rnn, context_length, history_inputs, steps, (train_freq, gradient_steps) = PAPER[algo_env]
    policy_kwargs = eval(entry["policy_kwargs"])
    assert (
        entry["policy"] == {"gru": "MlpGruPolicy", "lstm": "MlpLstmPolicy"}[rnn]
        and policy_kwargs["history_inputs"] == history_inputs
    )
    assert (entry["context_length"], float(entry["n_timesteps"]), entry["train_freq"], entry["gradient_steps"]) == (
        context_length,
        steps,
        train_freq,
        gradient_steps,
    )


def _build_cases() -> list[tuple[str, str]]:
    cases = []
    for algo, default_env in (("rtd3", "Pendulum-v1"), ("rsac", "Pendulum-v1"), ("rsacd", "CartPole-v1")):
        if algo in available_algorithms():
            cases += [(algo, env_id if env_id != "default" else default_env) for env_id in _entries(algo)]
    return cases


@pytest.mark.parametrize("algo,env_id", _build_cases())
def test_every_yaml_entry_builds_a_model_through_rl_zoo3(algo, env_id, tmp_path):
    entry = _entries(algo).get(env_id, _entries(algo)["default"])
    manager = experiment(algo, env_id, tmp_path)
    assert manager.config == str(hyperparams_file(algo))
    model, _ = manager.setup_experiment()  # rl-zoo3's own parsing: schedules, policy_kwargs, env_wrapper
    try:
        assert isinstance(model, available_algorithms()[algo])
        assert model.context_length == entry["context_length"] and model.batch_size == entry["batch_size"]
        assert model.history_inputs == eval(entry["policy_kwargs"])["history_inputs"]
        assert not model.replay_buffer._allocated, "the replay buffer is allocated on the first transition only"
    finally:
        model.env.close()


def test_conf_file_still_overrides_and_other_algorithms_are_untouched(tmp_path):
    conf = tmp_path / "mine.yml"
    conf.write_text("PendulumV-v0:\n  n_timesteps: 10\n  policy: MlpLstmPolicy\n")
    assert experiment("rtd3", "PendulumV-v0", tmp_path, config=str(conf)).config == str(conf)
    assert Path(experiment("td3", "Pendulum-v1", tmp_path).config).parent.name == "hyperparams"
    assert "rl_zoo3" in experiment("td3", "Pendulum-v1", tmp_path).config


def _cpu_entries() -> dict:
    return yaml.safe_load(hyperparams_file("rtd3", "cpu").read_text())


def test_conf_file_cpu_selects_the_packaged_cpu_setting(tmp_path):
    assert experiment("rtd3", "HopperV-v0", tmp_path, config="cpu").config == str(hyperparams_file("rtd3", "cpu"))
    with pytest.raises(ValueError, match="'cpu' setting has entries for rtd3 only, not for 'rsac'"):
        experiment("rsac", "HopperV-v0", tmp_path, config="cpu")
    (tmp_path / "cpu").write_text("a file of the user's own, named like the setting")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(tmp_path)
        assert experiment("rtd3", "HopperV-v0", tmp_path, config="cpu").config == "cpu"


def test_cpu_setting_covers_the_issue_envs_and_keeps_the_papers_design_factors():
    cpu, paper = _cpu_entries(), _entries("rtd3")
    locomotion = {f"{robot}{kind}-v0" for robot in ("Hopper", "Walker", "Ant", "Cheetah") for kind in ("P", "V", "Oracle")}
    meta = {f"{name}{kind}-v0" for name in ("SemiCircle", "Wind", "CheetahVel") for kind in ("", "Oracle")}
    assert set(cpu) == locomotion | meta
    assert {entry["policy"] for entry in cpu.values()} == {"MlpLstmPolicy"}, "nn.LSTM updates faster than nn.GRU on a CPU"
    for env_id, entry in cpu.items():
        ours, theirs = eval(entry["policy_kwargs"]), eval(paper[env_id]["policy_kwargs"])
        assert (entry["context_length"], ours["history_inputs"]) == (
            paper[env_id]["context_length"],
            theirs["history_inputs"],
        ), env_id
        assert entry["env_wrapper"] == paper[env_id]["env_wrapper"], env_id
        assert entry["n_timesteps"] == 300_000 and ours["rnn_hidden_size"] == 64, env_id
        assert entry["batch_size"] * entry["context_length"] <= 1024, f"{env_id}: an update reads at most 1024 transitions"


@pytest.mark.parametrize("env_id", ["HopperV-v0", "SemiCircle-v0", "CheetahVel-v0"])
def test_cpu_entries_build_a_model_through_rl_zoo3(env_id, tmp_path):
    entry = _cpu_entries()[env_id]
    model, _ = experiment("rtd3", env_id, tmp_path, config="cpu").setup_experiment()
    try:
        assert (model.context_length, model.batch_size, model.history_inputs) == (
            entry["context_length"],
            entry["batch_size"],
            eval(entry["policy_kwargs"])["history_inputs"],
        )
        assert model.policy.rnn_hidden_size == 64
    finally:
        model.env.close()


def test_the_ppo_lstm_baseline_is_rl_zoo3s_tuned_lunarlander_entry_under_the_v3_ids(tmp_path):
    """hyperparams/baselines/ppo_lstm.yml says it is rl-zoo3's v2 entry, unchanged, for the ids gymnasium 1.x has."""
    import rl_zoo3
    from sb3_contrib import RecurrentPPO

    def squeezed(entry: dict) -> dict:  # policy_kwargs is a Python expression: compare it without its spacing
        return {key: re.sub(r"\s", "", value) if isinstance(value, str) else value for key, value in entry.items()}

    conf = ROOT / "hyperparams" / "baselines" / "ppo_lstm.yml"
    ours = yaml.safe_load(conf.read_text())
    zoo = yaml.safe_load((Path(rl_zoo3.__file__).parent / "hyperparams" / "ppo_lstm.yml").read_text())
    for env_id in ("LunarLanderNoVel-v3", "LunarLanderContinuousNoVel-v3"):
        v2 = env_id.replace("-v3", "-v2")
        assert env_id not in zoo and squeezed(ours[env_id]) == squeezed(zoo[v2]), env_id
    model, _ = experiment("ppo_lstm", "LunarLanderNoVel-v3", tmp_path, config=str(conf)).setup_experiment()
    try:
        assert isinstance(model, RecurrentPPO) and (model.n_envs, model.n_steps, model.gamma) == (32, 512, 0.999)
        assert model.env.observation_space.shape == (8,) and model.policy.lstm_actor.hidden_size == 64
    finally:
        model.env.close()


# ---------------------------------------------------------------------------------------------- documented studies
def _documented_search_spaces(doc: str) -> list[dict]:
    """The ``search_space:"dict(...)"`` of every command in ``docs/<doc>``, joined across its continued lines."""
    from sb3_recurrent_offpolicy.zoo.experiment import _parse_search_space

    text = (ROOT / "docs" / doc).read_text().replace("\\\n", " ")
    found = re.findall(r'search_space:"(dict\(.*?\))"', text)
    return [dict(_parse_search_space(space)) for space in found if space != "dict(...)"]  # the prose names it so


def test_the_first_documented_studies_are_small():
    for doc in ("rl_zoo.md", "tuning.md"):
        text = (ROOT / "docs" / doc).read_text().replace("\\\n", " ")
        first = next(line for line in text.splitlines() if "-optimize" in line and "rl_zoo3.train" in line)
        assert re.search(r"-n (\d+)", first) and int(re.search(r"-n (\d+)", first).group(1)) <= 3000, first
        space = SearchSpace(horizon=200, overrides=_documented_search_spaces(doc)[0])
        assert max(space.choices("rnn_hidden_size")) <= 32 and max(space.choices("batch_size")) <= 16, doc
        assert max(space.choices("train_ratio")) <= 0.5 and -1 not in space.choices("context_length"), doc


def test_the_documented_context_length_search_fixes_every_other_factor():
    (space,) = [s for s in _documented_search_spaces("tuning.md") if "rnn_type" in s]
    assert set(space) == set(FACTORS), f"free factors: {sorted(set(FACTORS) - set(space))}"
    fixed = {factor: choices for factor, choices in space.items() if factor != "context_length"}
    assert all(len(set(choices)) == 1 for choices in fixed.values()), fixed
    assert len(space["context_length"]) > 1


# ---------------------------------------------------------------------------------------------- samplers
def test_search_space_follows_the_env_wrapper_and_horizon():
    assert SearchSpace().choices("history_inputs") == ["o", "oa"]
    assert SearchSpace("r").choices("history_inputs") == ["o", "oa", "or", "oar"]
    assert len(SearchSpace("rd").choices("history_inputs")) == 8
    assert SearchSpace(horizon=200).choices("context_length") == [5, 16, 32, 64, 128, -1]
    assert SearchSpace(overrides={"context_length": [5, 400]}).choices("context_length") == [5, 400]
    for overrides, message in (
        ({"history_inputs": ["oar"]}, "HistoryWrapper"),
        ({"encoder": ["lstm"]}, "unknown factor"),
        ({"learning_rate": [1e-3]}, r"\[low, high\]"),
        ({"batch_size": 32}, "list of choices"),
    ):
        with pytest.raises(ValueError, match=message):
            SearchSpace(overrides=overrides)


def test_sampler_returns_complete_kwargs_that_build_a_model_and_convert_back():
    params = dict(context_length=-1, rnn_type="gru", history_inputs="oar", rnn_hidden_size=16, net_arch="small",
                  learning_rate=1e-3, batch_size=16, gamma=0.95, train_ratio=0.2, td_lambda=0.9, burn_in=8)  # fmt: skip
    kwargs = sample_recurrent_params(
        optuna.trial.FixedTrial(params),
        1,
        1,
        {"search_space": SearchSpace("r", overrides={"rnn_hidden_size": [16], "burn_in": [0, 8]})},
    )
    assert kwargs == convert_recurrent_params(params)
    assert kwargs["policy"] == "MlpGruPolicy" and (kwargs["train_freq"], kwargs["gradient_steps"]) == (5, 1)
    assert kwargs["policy_kwargs"] == dict(rnn_type="gru", history_inputs="oar", rnn_hidden_size=16, net_arch=[64, 64])
    from sb3_recurrent_offpolicy import HistoryWrapper

    for algo, cls in available_algorithms().items():
        model = cls(env=HistoryWrapper(gym.make("CartPoleV-v0" if algo == "rsacd" else "PendulumV-v0"), "oar"), **kwargs)
        assert model.context_length == -1 and model.history_inputs == "oar" and model.td_lambda == 0.9
        assert model.burn_in == 0  # a whole-episode window has nothing before it
    assert [train_schedule(r) for r in (0.1, 0.5, 1.0, 2.0)] == [(10, 1), (2, 1), (1, 1), (1, 2)]
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    assert all(HYPERPARAMS_SAMPLER[a] is sample_recurrent_params for a in available_algorithms())
    assert all(HYPERPARAMS_CONVERTER[a] is convert_recurrent_params for a in available_algorithms())


def test_a_trial_becomes_a_yaml_entry_that_rl_zoo3_reads(tmp_path):
    params = dict(context_length=16, rnn_type="lstm", history_inputs="or", rnn_hidden_size=32, net_arch="medium",
                  learning_rate=5e-4, batch_size=16, gamma=0.9, train_ratio=0.5, td_lambda=0.5, burn_in=4)  # fmt: skip
    base = {**_entries("rtd3")["PendulumV-v0"], "search_space": {"context_length": [5, 16]}}
    conf = tmp_path / "tuned.yml"
    conf.write_text(yaml.safe_dump({"PendulumV-v0": yaml_entry(params, base)}, sort_keys=False))
    model, _ = experiment("rtd3", "PendulumV-v0", tmp_path, config=str(conf)).setup_experiment()
    assert (model.context_length, model.history_inputs, model.train_freq.frequency, model.policy.rnn_hidden_size) == (
        16,
        "or",
        2,
        32,
    )
    assert model.td_lambda == 0.5 and model.burn_in == 4
    assert model.learning_starts == base["learning_starts"] and "search_space" not in conf.read_text()
    model.env.close()


def test_trial_evaluation_carries_the_hidden_state_and_prunes():
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from sb3_recurrent_offpolicy import RecurrentTD3

    model = RecurrentTD3("MlpLstmPolicy", "PendulumV-v0", learning_starts=50, batch_size=4, context_length=4,
                         policy_kwargs=dict(rnn_hidden_size=8, net_arch=[8]), seed=0)  # fmt: skip
    states = []
    predict = model.predict
    model.predict = lambda obs, state=None, episode_start=None, deterministic=False: (
        states.append(state is not None) or predict(obs, state, episode_start, deterministic)
    )
    study = optuna.create_study(direction="maximize", pruner=optuna.pruners.ThresholdPruner(lower=0.0))
    eval_env = DummyVecEnv([lambda: Monitor(gym.make("PendulumV-v0"))])
    callback = TrialEvalCallback(eval_env, study.ask(), n_eval_episodes=1, eval_freq=100)
    model.learn(1000, callback=callback)
    assert callback.is_pruned and model.num_timesteps == 100, "Pendulum returns are negative: pruned at the first report"
    evaluation = states[-200:]  # the 200 steps of the evaluation episode: the state flows back into predict
    assert evaluation[0] is False and all(evaluation[1:])


def test_saved_model_reloads_through_algos_without_its_replay_buffer(tmp_path):
    from rl_zoo3 import ALGOS, create_test_env

    manager = experiment(
        "rtd3",
        "PendulumV-v0",
        tmp_path,
        hyperparams={"policy_kwargs": dict(history_inputs="oar", rnn_hidden_size=8, net_arch=[8])},
    )
    model, saved = manager.setup_experiment()
    model.learn(20)
    model.save(tmp_path / "model")
    model.env.close()
    loaded = ALGOS["rtd3"].load(tmp_path / "model", custom_objects={"learning_rate": 0.0, "lr_schedule": lambda _: 0.0})
    assert loaded.history_inputs == "oar" and not loaded.replay_buffer._allocated
    env = create_test_env("PendulumV-v0", should_render=False, hyperparams=dict(saved))  # as enjoy builds it
    obs, state, start = env.reset(), None, np.ones(1, dtype=bool)
    carried, fresh = [], []
    for _ in range(20):
        fresh.append(loaded.predict(obs, state=None, episode_start=start, deterministic=True)[0])
        action, state = loaded.predict(obs, state=state, episode_start=start, deterministic=True)
        carried.append(action)
        obs, _, start, _ = env.step(action)
    assert not np.allclose(carried, fresh), "the recurrent state carries the history"
    env.close()
