"""The sweep runner: cells, resumable trainings through rl-zoo3, the Ray runner (local, capped for CI), the report."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("ray")
pytest.importorskip("rl_zoo3")

from sb3_recurrent_offpolicy.sweep.cells import Cell, cells_from_spec, grid, parse_params, report_settings  # noqa: E402
from sb3_recurrent_offpolicy.sweep.report import export, write_report  # noqa: E402
from sb3_recurrent_offpolicy.sweep.runner import check_algorithms  # noqa: E402
from sb3_recurrent_offpolicy.sweep.training import CellFolder, train_cell  # noqa: E402

#: the benchmark sweep files and their committed results
LEARNING = Path(__file__).resolve().parents[1] / "benchmarks" / "learning"
#: a tiny recurrent setting (PendulumV-v0's entry, smaller): a few seconds per 1000 env steps
TINY = {
    "learning_starts": "100",
    "batch_size": "4",
    "context_length": "4",
    "policy_kwargs.rnn_hidden_size": "8",
    "policy_kwargs.net_arch": "[8]",
}
TINY_ARGS = [f"{key}:{value}" for key, value in TINY.items()]


def tiny_cell(**fields) -> Cell:
    return Cell(
        **{"algo": "rtd3", "env": "PendulumV-v0", "seed": 0, "eval_freq": 100, "eval_episodes": 1, "params": TINY, **fields}
    )


def sweep(*args: str, cwd: Path, **kwargs) -> subprocess.Popen:
    command = [sys.executable, "-m", "sb3_recurrent_offpolicy.sweep", *args]
    return subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kwargs)


def status(out: Path, name: str) -> dict:
    path = out / name / "status.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def evaluations(out: Path, name: str) -> np.ndarray:
    with np.load(out / name / "evaluations.npz") as data:
        return data["timesteps"]


# ---------------------------------------------------------------------- cells
def test_grid_names_every_cell_and_merges_variant_settings():
    cells = grid(["rtd3", "td3"], ["HopperV-v0"], [0, 1], {"": {}, "ctx5": {"params": {"context_length": "5"}}}, params=TINY)
    assert [c.name for c in cells][:4] == [
        "rtd3_HopperV-v0_s0",
        "rtd3_HopperV-v0_s1",
        "rtd3_HopperV-v0_ctx5_s0",
        "rtd3_HopperV-v0_ctx5_s1",
    ]
    assert cells[2].params == {**TINY, "context_length": "5"} and cells[2].group == "rtd3_ctx5"
    assert "--hyperparams" in cells[2].train_args("logs", 1) and "context_length:5" in cells[2].train_args("logs", 1)


def test_sweep_file_values_become_python_expressions():
    spec = {
        "algos": ["rsac"],
        "envs": ["PendulumV-v0"],
        "seeds": [0],
        "params": {"gamma": 0.9},
        "variants": {"oa": {"params": {"policy_kwargs.history_inputs": "oa"}}, "gru": {"n_timesteps": 500}},
    }
    oa, gru = cells_from_spec(spec, base={"n_timesteps": 1000})
    assert oa.params == {"gamma": "0.9", "policy_kwargs.history_inputs": "'oa'"} and oa.n_timesteps == 1000
    assert gru.n_timesteps == 500 and gru.variant == "gru"


def test_the_command_lines_options_replace_the_sweep_files_variants_included(tmp_path):
    """``run --spec F -n 1500`` trains every cell of F for 1500 steps (a quick try of a long sweep), never F's budget."""
    from sb3_recurrent_offpolicy.sweep.__main__ import cells_to_run, parser

    spec = tmp_path / "sweep.yml"
    spec.write_text(
        "algos: [rtd3]\nenvs: [HopperV-v0]\nseeds: [0, 1]\nn_timesteps: 300000\neval_freq: 10000\n"
        "params: {learning_starts: 10000, gamma: 0.99}\n"
        "variants:\n  ctx16: {n_timesteps: 200000, params: {context_length: 16, batch_size: 64}}\n"
    )

    def cells(*options):
        return cells_to_run(parser().parse_args(["run", "--spec", str(spec), "--out", "o", *options]))

    plain, tried = cells()[0], cells("-n", "1500", "--eval-freq", "500", "--params", "batch_size:8", "learning_starts:100")[0]
    assert plain.n_timesteps == 200000 and plain.eval_freq == 10000 and plain.params["batch_size"] == "64"
    assert tried.name == plain.name and tried.n_timesteps == 1500 and tried.eval_freq == 500
    assert tried.params == {"learning_starts": "100", "gamma": "0.99", "context_length": "16", "batch_size": "8"}
    assert [c.name for c in cells("--seeds", "2")] == ["rtd3_HopperV-v0_ctx16_s2"]
    with pytest.raises(ValueError, match="names its own"):
        cells("--variant", "mine")
    spec.write_text("seeds: [0]\ngrids:\n  - {algos: [rtd3], envs: [HopperV-v0]}\n  - {algos: [td3], envs: [HopperV-v0]}\n")
    assert [c.name for c in cells("--seeds", "3")] == ["rtd3_HopperV-v0_s3", "td3_HopperV-v0_s3"]
    with pytest.raises(ValueError, match="set their own algos: pick cells with --only instead"):
        cells("--algos", "rtd3")


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "lr": 1}, "Unknown keys"),
        ({"algos": ["rtd3"], "envs": ["E"]}, "names no seeds"),
        ({"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "variants": {"x": {"seeds": [1]}}}, "not algos/envs/seeds"),
        ({"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "variants": {"a b": {}}}, "folder name"),
    ],
)
def test_bad_sweep_files_are_clear_errors(spec, message):
    with pytest.raises(ValueError, match=message):
        cells_from_spec(spec)


@pytest.mark.parametrize(
    "report, message",
    [
        ({"oracl": ["A=B"]}, "Unknown keys under report"),
        ({"oracle": "A=B"}, "oracle must be a list of strings"),
        ({"random_episodes": "20"}, "random_episodes must be an integer"),
        (["--oracle"], "report must be a mapping"),
    ],
)
def test_bad_report_settings_are_clear_errors(report, message):
    with pytest.raises(ValueError, match=message):
        report_settings({"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "report": report})
    with pytest.raises(ValueError, match=message):  # refused before a sweep trains, too
        cells_from_spec({"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "report": report})


def test_report_settings_belong_to_the_top_level_of_a_sweep_file():
    spec = {"algos": ["rtd3"], "envs": ["E"], "seeds": [0], "report": {"target": ["E=1"], "random_episodes": 5}}
    assert [c.name for c in cells_from_spec(spec)] == ["rtd3_E_s0"]  # no cell field
    assert report_settings(spec) == {"target": ["E=1"], "random_episodes": 5}
    assert report_settings({"algos": ["rtd3"]}) == {}
    with pytest.raises(ValueError, match="not to one of its grids"):
        cells_from_spec({"seeds": [0], "grids": [{"algos": ["rtd3"], "envs": ["E"], "report": {}}]})
    with pytest.raises(ValueError, match="grids or report"):
        cells_from_spec({**spec, "variants": {"v": {"report": {}}}})


def test_bad_params_and_checkpoint_freq_are_clear_errors():
    with pytest.raises(ValueError, match="key:value"):
        parse_params(["batch_size=32"])
    with pytest.raises(ValueError, match="multiple of eval_freq"):
        tiny_cell(checkpoint_freq=150)


def test_a_folder_of_another_setting_is_refused(tmp_path):
    CellFolder(tmp_path, tiny_cell()).claim()
    CellFolder(tmp_path, tiny_cell(n_timesteps=5000)).claim()  # a longer budget continues the same training
    with pytest.raises(ValueError, match="another setting.*context_length"):
        CellFolder(tmp_path, tiny_cell(params={**TINY, "context_length": "8"})).claim()


# ---------------------------------------------------------------------- one cell, in this process
def test_a_cell_trains_through_rl_zoo3_and_an_extended_budget_resumes_it(tmp_path):
    folder = CellFolder(tmp_path, tiny_cell(n_timesteps=300))
    folder.claim()
    budgets = []  # the budget the status gives while the cell trains (the done status is written after)
    first = train_cell(folder, progress=lambda steps: budgets.append(folder.status.get("n_timesteps")), log_output=False)
    assert budgets and set(budgets) == {300}
    assert first["state"] == "done" and first["num_timesteps"] == 300 and first["attempts"] == 1
    assert first["peak_rss_mb"] > 50  # this process's, torch and gymnasium loaded
    np.testing.assert_array_equal(evaluations(tmp_path, folder.cell.name), [100, 200, 300])
    # the policy kwarg override kept the entry's other policy kwargs (history_inputs 'oar')
    config = yaml.unsafe_load((tmp_path / folder.cell.name / "logs/rtd3/PendulumV-v0_1/PendulumV-v0/config.yml").read_text())
    policy_kwargs = dict(config)["policy_kwargs"]
    assert "history_inputs='oar'" in policy_kwargs and "rnn_hidden_size=8" in policy_kwargs

    longer = CellFolder(tmp_path, tiny_cell(n_timesteps=500))
    longer.claim()
    second = train_cell(longer, log_output=False)
    assert second["num_timesteps"] == 500 and second["attempts"] == 2
    assert second["peak_rss_mb"] >= first["peak_rss_mb"]  # the largest over the attempts
    # the final checkpoint's stretch: from the resumed attempt's start (the first one's end) to its end
    since = longer.checkpoint
    assert since["recent_env_steps"] == 100 and 0 < since["recent_seconds"] < second["wall_time"] - first["wall_time"] + 1e-6
    np.testing.assert_array_equal(evaluations(tmp_path, folder.cell.name), [100, 200, 300, 400, 500])
    from sb3_recurrent_offpolicy import RecurrentTD3

    checkpoint = tmp_path / folder.cell.name / longer.checkpoint["folder"]
    model = RecurrentTD3.load(checkpoint / "model.zip")
    model.load_replay_buffer(checkpoint / "replay_buffer.pkl")
    assert model.num_timesteps == 500 and model.replay_buffer.size() >= 500  # the first 300 steps' transitions kept
    assert model.policy.actor.encoder.rnn.hidden_size == 8


def test_a_cell_evaluates_a_meta_rl_env_on_its_held_out_tasks(tmp_path):
    spec = {"algos": ["rtd3"], "envs": ["SemiCircle-v0"], "seeds": [0], "eval_env_kwargs": {"split": "eval"}}
    (cell,) = cells_from_spec(spec, base={"params": TINY, "n_timesteps": 240, "eval_freq": 120, "eval_episodes": 1})
    assert cell.eval_env_kwargs == {"split": "'eval'"} and cell.env_kwargs == {}
    args = cell.train_args("logs", 1)
    assert args[args.index("--eval-env-kwargs") + 1] == "split:'eval'"
    folder = CellFolder(tmp_path, cell)
    folder.claim()
    assert train_cell(folder, log_output=False)["state"] == "done"
    (recorded,) = (tmp_path / cell.name / "logs").rglob("args.yml")
    ran = dict(yaml.unsafe_load(recorded.read_text()))
    assert ran["eval_env_kwargs"] == {"split": "eval"} and not ran["env_kwargs"]  # training on the train tasks


def test_past_the_time_limit_a_cell_checkpoints_its_current_step_stops_and_resumes_from_there(tmp_path, monkeypatch):
    from sb3_recurrent_offpolicy.sweep import training

    folder = CellFolder(tmp_path, tiny_cell(n_timesteps=600))
    folder.claim()
    reported = []  # the limit passes once 250 env steps are reported: between two checkpoints (every 100)
    monkeypatch.setattr(training, "PROGRESS_EVERY", 50)
    monkeypatch.setattr(training, "past", lambda deadline: deadline is not None and bool(reported) and reported[-1] >= 250)
    stopped = train_cell(folder, progress=reported.append, log_output=False, deadline=0.0)
    assert stopped["state"] == "stopped" and stopped["attempts"] == 1
    assert folder.checkpoint["num_timesteps"] == 250 and reported[-1] == 250  # this very step, off the grid
    np.testing.assert_array_equal(evaluations(tmp_path, folder.cell.name), [100, 200])

    resumed = []
    done = train_cell(folder, progress=resumed.append, log_output=False)  # no time limit
    assert done["state"] == "done" and done["num_timesteps"] == 600 and done["attempts"] == 2
    assert resumed[0] == 300  # counting on from the checkpoint at 250
    np.testing.assert_array_equal(evaluations(tmp_path, folder.cell.name), [100, 200, 300, 400, 500, 600])


def test_a_cell_whose_turn_comes_after_the_time_limit_does_not_start(tmp_path):
    folder = CellFolder(tmp_path, tiny_cell(n_timesteps=300))
    folder.claim()
    assert train_cell(folder, log_output=False, deadline=time.time() - 1) == {}
    assert not folder.checkpoint and not (folder.path / "logs").exists()


def test_a_failing_training_is_recorded_with_its_error(tmp_path):
    folder = CellFolder(tmp_path, tiny_cell(env="NoSuchEnv-v0", n_timesteps=300))
    folder.claim()
    with pytest.raises(ValueError, match="not found in gym registry"):
        train_cell(folder, log_output=False)
    assert folder.status["state"] == "failed" and "not found in gym registry" in folder.status["error"]


# ---------------------------------------------------------------------- the Ray runner
def _spec(tmp_path: Path) -> Path:
    spec = {
        "algos": ["rtd3", "rsac"],
        "envs": ["PendulumV-v0"],
        "seeds": [0],
        "eval_freq": 200,
        "eval_episodes": 1,
        "params": {key: yaml.safe_load(value) for key, value in TINY.items()},
        "variants": {"short": {"n_timesteps": 400}, "long": {"n_timesteps": 2400}},
    }
    path = tmp_path / "sweep.yml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_a_killed_sweep_resumes_without_retraining_finished_cells(tmp_path):
    """A 2 x 2 sweep on a local Ray of 2 CPUs, stopped (SIGTERM) once a short cell finished and a long one checkpointed."""
    out, run = tmp_path / "sw", ["run", "--spec", str(_spec(tmp_path)), "--out", "sw", "--num-cpus", "2", "--no-progress"]
    first = sweep(*run, cwd=tmp_path)
    names = [f"{algo}_PendulumV-v0_{variant}_s0" for algo in ("rtd3", "rsac") for variant in ("short", "long")]
    deadline, interrupted = time.time() + 240, None
    while time.time() < deadline and first.poll() is None:
        done = [n for n in names if status(out, n).get("state") == "done"]
        partial = [n for n in names if n not in done and (out / n / "checkpoint.json").is_file()]
        if done and partial:
            interrupted = partial[0]
            first.send_signal(signal.SIGTERM)  # what a scheduler (or `kill`) sends; Ctrl-C takes the same path
            break
        time.sleep(0.2)
    output = first.communicate(timeout=120)[0]
    assert interrupted is not None, output
    assert first.returncode != 0 and "rerun the same command" in output, output
    assert all(status(out, n).get("state") in ("done", "interrupted", None) for n in names)  # none left "running"
    assert status(out, interrupted)["state"] == "interrupted"
    steps_before = json.loads((out / interrupted / "checkpoint.json").read_text())["num_timesteps"]
    evals_before = evaluations(out, interrupted)
    finished = {n: (out / n / "checkpoint.json").stat().st_mtime_ns for n in names if status(out, n).get("state") == "done"}

    second = sweep(*run, cwd=tmp_path)
    output = second.communicate(timeout=300)[0]
    assert second.returncode == 0, output
    assert all(status(out, n)["state"] == "done" for n in names), output
    for name, mtime in finished.items():  # not retrained
        assert (out / name / "checkpoint.json").stat().st_mtime_ns == mtime and status(out, name)["attempts"] == 1
    log = (out / interrupted / "train.log").read_text()
    assert f"-i {out.name}/{interrupted}/checkpoints/{steps_before:012d}/model.zip" in log and "Loading replay buffer" in log
    after = evaluations(out, interrupted)
    np.testing.assert_array_equal(after[: len(evals_before)], evals_before)  # the evaluation history is kept
    assert after[-1] == 2400 and np.all(np.diff(after) == 200)  # and goes on from the checkpoint on the same grid

    start = time.time()
    third = sweep(*run, cwd=tmp_path)
    output = third.communicate(timeout=60)[0]
    assert third.returncode == 0 and "4 finished, 0 to train" in output and time.time() - start < 60


def test_a_cell_that_fails_is_reported_while_the_others_finish(tmp_path):
    args = ["run", "--algos", "rtd3", "--envs", "PendulumV-v0", "NoSuchEnv-v0", "--seeds", "0", "-n", "200"]
    args += ["--eval-freq", "100", "--eval-episodes", "1", "--params", *TINY_ARGS, "--out", "sw", "--num-cpus", "2"]
    result = sweep(*args, "--max-retries", "1", "--no-progress", cwd=tmp_path)
    output = result.communicate(timeout=240)[0]
    assert result.returncode == 1 and "FAILED  rtd3_NoSuchEnv-v0_s0 after 2 attempt(s)" in output, output
    failed = status(tmp_path / "sw", "rtd3_NoSuchEnv-v0_s0")
    assert failed["state"] == "failed" and "not found in gym registry" in failed["error"] and failed["attempts"] == 2
    assert status(tmp_path / "sw", "rtd3_PendulumV-v0_s0")["state"] == "done"


def test_stop_after_stops_the_running_cell_at_its_current_step_and_starts_no_other(tmp_path):
    """One CPU, two cells too long to finish: the limit passes while the first trains, which checkpoints the env step
    it is at and stops; the second's turn comes after the limit. 60 s leaves Ray and the first worker time to start
    (28 s beside two trainings on 2 cores); the in-process tests above stop and resume a cell at a given step."""
    args = ["run", "--algos", "rtd3", "--envs", "PendulumV-v0", "--seeds", "0", "1", "-n", "1000000"]
    args += ["--eval-freq", "1000", "--eval-episodes", "1", "--params", *TINY_ARGS, "--out", "sw", "--num-cpus", "1"]
    result = sweep(*args, "--stop-after", "60s", "--no-progress", cwd=tmp_path)
    output = result.communicate(timeout=300)[0]
    assert result.returncode == 75, output
    out = tmp_path / "sw"
    names = [f"rtd3_PendulumV-v0_s{seed}" for seed in (0, 1)]
    stopped, other = sorted(names, key=lambda name: status(out, name).get("state") != "stopped")
    assert status(out, stopped).get("state") == "stopped" and status(out, other) == {}, output
    steps = json.loads((out / stopped / "checkpoint.json").read_text())["num_timesteps"]
    assert steps > 0 and f"stopped {stopped} at the time limit: checkpoint at {steps} env steps" in output, output
    assert (out / stopped / "checkpoints" / f"{steps:012d}" / "model.zip").is_file()
    assert f"not started {other}: the time limit had passed" in output, output
    assert "0 of 2 cells finished" in output and "rerun the same command to resume" in output, output


def test_a_bad_stop_after_is_a_clear_error(tmp_path):
    args = ["run", "--algos", "rtd3", "--envs", "PendulumV-v0", "--seeds", "0", "--out", "sw", "--stop-after", "2x"]
    result = sweep(*args, cwd=tmp_path)
    output = result.communicate(timeout=60)[0]
    assert result.returncode == 2 and "'2x' is not a positive duration: give e.g. 2h30m" in output, output


def test_an_unknown_algorithm_is_refused_before_anything_runs(tmp_path):
    result = sweep("run", "--algos", "nope", "--envs", "PendulumV-v0", "--seeds", "0", "--out", "sw", cwd=tmp_path)
    output = result.communicate(timeout=120)[0]
    assert result.returncode != 0 and "Unknown rl-zoo3 algorithm(s) ['nope']" in output and "rtd3" in output


# ---------------------------------------------------------------------- the report
def _write_cell(
    out: Path, algo: str, env: str, seed: int, final: float, variant: str = "", peak: float | None = None, **fields
) -> None:
    """A finished cell of 1000 env steps, evaluations every 100, whose curve rises to ``final`` by 800."""
    steps = np.arange(100, 1001, 100)
    cell = Cell(algo=algo, env=env, seed=seed, variant=variant, n_timesteps=1000, eval_freq=100, eval_episodes=2, **fields)
    folder = out / cell.name
    folder.mkdir(parents=True)
    (folder / "cell.json").write_text(json.dumps(cell.to_json()))
    status = {"state": "done", "n_timesteps": 1000, "wall_time": 100.0}
    if peak is not None:  # cells trained before the peak memory was recorded have none
        status["peak_rss_mb"] = peak
    (folder / "status.json").write_text(json.dumps(status))
    curve = np.linspace(-1300, final, len(steps))
    curve[-3:] = final  # the last 20 % of the budget: evaluations at 800, 900 and 1000
    np.savez(folder / "evaluations.npz", timesteps=steps, results=np.stack([curve, curve], axis=1), ep_lengths=steps * 0)


def _fixture(out: Path) -> None:
    """Two agents x 2 seeds on PendulumV-v0 and one oracle agent, 1000 env steps, evaluations every 100."""
    finals = {("rtd3", "PendulumV-v0"): [-200.0, -400.0], ("td3", "PendulumV-v0"): [-1000.0, -1100.0]}
    finals[("td3", "PendulumOracle-v0")] = [-150.0, -250.0]
    for (algo, env), values in finals.items():
        for seed, final in enumerate(values):
            _write_cell(out, algo, env, seed, final, peak=900.0 + 300 * seed if algo == "rtd3" else None)
    (out / "random_returns.json").write_text(json.dumps({"PendulumV-v0 x10": -1300.0}))


def test_report_writes_a_table_per_env_and_curves(tmp_path):
    _fixture(tmp_path / "sw")
    text = write_report(tmp_path / "sw", oracles=["PendulumV-v0=PendulumOracle-v0"], targets=["PendulumV-v0=-500"])
    assert "## PendulumV-v0 (oracle: PendulumOracle-v0, R_random = -1300.0" in text
    # rtd3: finals -200, -400, oracle td3 -200: normalised (R + 1300) / (-200 + 1300) = 1.00, 0.82
    assert "| rtd3 | 2 | 1k | -300.0 ± 100.0 | -200.0, -400.0 | 0.91 ± 0.09 | 1.00, 0.82 | td3 -200.0 |" in text
    assert "| td3 | 2 | 1k | -1050.0 ± 50.0 |" in text and "never, never" in text
    # the peak memory of the row's runs: the larger of rtd3's two; none recorded for td3's
    section = text.split("## PendulumV-v0")[1].splitlines()
    rtd3_row, td3_row = (next(line for line in section if line.startswith(f"| {algo} |")) for algo in ("rtd3", "td3"))
    assert rtd3_row.endswith("| 2 min | 10 | 1.2 GiB |") and td3_row.endswith("| 2 min | 10 |  |")
    assert (tmp_path / "sw" / "report.md").read_text() == text
    assert (tmp_path / "sw" / "curves_PendulumV-v0.png").stat().st_size > 0
    assert (tmp_path / "sw" / "curves_PendulumOracle-v0.png").stat().st_size > 0


def test_an_exported_sweep_reports_the_same(tmp_path):
    _fixture(tmp_path / "sw")
    (tmp_path / "sw" / "td3_PendulumV-v0_s0" / "checkpoints").mkdir()  # what export leaves behind
    unfinished = Cell(algo="rtd3", env="PendulumV-v0", seed=2, n_timesteps=1000, eval_freq=100, eval_episodes=2)
    running = tmp_path / "sw" / unfinished.name  # left out of the export, and named
    running.mkdir()
    (running / "cell.json").write_text(json.dumps(unfinished.to_json()))
    (running / "status.json").write_text(json.dumps({"state": "running"}))
    copied, left_out = export(tmp_path / "sw", tmp_path / "kept")
    assert len(copied) == 6 and left_out == ["rtd3_PendulumV-v0_s2"]
    assert not (tmp_path / "kept" / "rtd3_PendulumV-v0_s2").exists()
    assert not (tmp_path / "kept" / "td3_PendulumV-v0_s0" / "checkpoints").exists()
    (tmp_path / "kept" / "random_returns.json").write_text((tmp_path / "sw" / "random_returns.json").read_text())
    oracle = ["PendulumV-v0=PendulumOracle-v0"]
    kept, original = write_report(tmp_path / "kept", oracles=oracle), write_report(tmp_path / "sw", oracles=oracle)
    original, unfinished_section = original.split("\n## Not finished\n")
    # its status line (no sweep holds the folder, so nothing trains the cell recorded as running)
    assert "- rtd3_PendulumV-v0_s2 | interrupted | 0 of 1k env steps" in unfinished_section
    assert kept.split("\n", 1)[1] == original.split("\n", 1)[1]  # all but the title and the unfinished cell


def test_the_random_action_return_is_measured_on_the_env_as_the_cells_evaluate_it(tmp_path):
    """R_random comes from the evaluation env's kwargs (``eval_env_kwargs``, else ``env_kwargs``), not the defaults.

    DelayedCatch-v0 pays one point per catch: 40 runs by default (random actions catch about 6 in 10 episodes),
    one run here, so a random episode scores 0 or 1.
    """
    out = tmp_path / "sw"
    for seed in (0, 1):
        _write_cell(out, "rsacd", "DelayedCatch-v0", seed, 0.9, env_kwargs={"runs": "5"}, eval_env_kwargs={"runs": "1"})
    text = write_report(out, oracles=["DelayedCatch-v0=DelayedCatch-v0"])
    cache = json.loads((out / "random_returns.json").read_text())
    assert list(cache) == ["DelayedCatch-v0 runs=1 x10"] and 0.0 <= cache["DelayedCatch-v0 runs=1 x10"] <= 1.0
    r_random = cache["DelayedCatch-v0 runs=1 x10"]
    assert f"R_random = {r_random:.1f} over 10 episodes of DelayedCatch-v0(runs=1))" in text
    # without eval_env_kwargs the evaluation env is made as the training env (rl-zoo3's rule)
    _write_cell(tmp_path / "train", "rsacd", "DelayedCatch-v0", 0, 0.9, env_kwargs={"runs": "2"})
    write_report(tmp_path / "train", oracles=["DelayedCatch-v0=DelayedCatch-v0"])
    assert list(json.loads((tmp_path / "train" / "random_returns.json").read_text())) == ["DelayedCatch-v0 runs=2 x10"]
    # cells that evaluate the env differently share no random-action return, and are refused by name
    _write_cell(out, "rsacd", "DelayedCatch-v0", 2, 0.9)
    with pytest.raises(ValueError, match=r"evaluate it with different env kwargs \(no kwargs; runs=1\)"):
        write_report(out, oracles=["DelayedCatch-v0=DelayedCatch-v0"])
    _write_cell(tmp_path / "expr", "rsacd", "DelayedCatch-v0", 0, 0.9, env_kwargs={"runs": "int('1')"})
    with pytest.raises(ValueError, match="runs=int\\('1'\\) of DelayedCatch-v0's cells is not a Python literal"):
        write_report(tmp_path / "expr", oracles=["DelayedCatch-v0=DelayedCatch-v0"])


def test_report_compares_another_sweeps_cells_labelled_by_their_folder(tmp_path):
    """A variant sweep is measured against the baselines and the oracle of another sweep, never merged with them."""
    base, variants = tmp_path / "base", tmp_path / "variants"
    _fixture(base)
    _write_cell(variants, "rtd3", "PendulumV-v0", 0, -300.0, variant="oar")
    (variants / "random_returns.json").write_text((base / "random_returns.json").read_text())
    text = write_report(variants, oracles=["PendulumV-v0=PendulumOracle-v0"], compare=[base])
    assert "Compared: the finished cells of base" in text
    rows = [line for line in text.split("## PendulumV-v0")[1].splitlines() if line.startswith("| ") and "---" not in line]
    assert [row.split(" | ")[0] for row in rows[1:]] == ["| rtd3 (base)", "| rtd3_oar", "| td3 (base)"]
    # (-300 + 1300) / (-200 + 1300): the compared oracle's best group, named with its folder
    assert rows[2].startswith("| rtd3_oar | 1 | 1k | -300.0 ± 0.0 | -300.0 | 0.91 ± 0.00 | 0.91 | td3 (base) -200.0 |")
    assert rows[1].startswith("| rtd3 (base) | 2 | 1k | -300.0 ± 100.0 | -200.0, -400.0 | 0.91 ± 0.09 |")
    # the compared sweep's other envs get no table and no curves; the oracle can be named by its label
    assert "## PendulumOracle-v0" not in text and not (variants / "curves_PendulumOracle-v0.png").exists()
    named = write_report(variants, oracles=["PendulumV-v0=PendulumOracle-v0:td3 (base)"], compare=[base])
    assert named == text
    refused = (([base, base], "label their rows alike"), ([variants], "alike"), ([tmp_path / "no"], "not a folder"))
    for compare, message in refused:
        with pytest.raises(ValueError, match=message):
            write_report(variants, compare=compare)


def test_report_reads_its_settings_from_the_sweep_file_and_a_flag_replaces_one(tmp_path):
    from sb3_recurrent_offpolicy.sweep.__main__ import main

    _fixture(tmp_path / "sw")
    spec = tmp_path / "sweep.yml"
    spec.write_text(
        yaml.safe_dump({"algos": ["rtd3"], "envs": ["PendulumV-v0"], "seeds": [0], "report": {
            "oracle": ["PendulumV-v0=PendulumOracle-v0"], "target": ["PendulumV-v0=-500"]}})
    )  # fmt: skip
    assert main(["report", str(tmp_path / "sw"), "--spec", str(spec)]) == 0
    expected = write_report(tmp_path / "sw", oracles=["PendulumV-v0=PendulumOracle-v0"], targets=["PendulumV-v0=-500"])
    main(["report", str(tmp_path / "sw"), "--spec", str(spec), "--target", "PendulumV-v0=-250"])
    replaced = (tmp_path / "sw" / "report.md").read_text()
    assert replaced == write_report(tmp_path / "sw", oracles=["PendulumV-v0=PendulumOracle-v0"], targets=["PendulumV-v0=-250"])
    assert replaced != expected and "oracle: PendulumOracle-v0" in replaced
    (tmp_path / "list.yml").write_text("- rtd3\n")
    for bad, message in ((tmp_path / "none.yml", "no sweep file"), (tmp_path / "list.yml", "must be a YAML mapping")):
        with pytest.raises(SystemExit, match=message):
            main(["report", str(tmp_path / "sw"), "--spec", str(bad)])


@pytest.mark.parametrize("name", sorted(p.name for p in (LEARNING / "results").iterdir() if p.is_dir()))
def test_each_committed_report_is_what_its_sweep_files_settings_give(name, tmp_path, monkeypatch):
    """``report benchmarks/learning/results/NAME --spec benchmarks/learning/NAME.yml`` rewrites the committed report.

    The normalisation, targets and comparisons are in the sweep file and nowhere else, so no command written in
    the docs can drift from the committed tables.
    """
    from sb3_recurrent_offpolicy.sweep.__main__ import main

    shutil.copytree(LEARNING / "results" / name, tmp_path / name)
    monkeypatch.chdir(LEARNING.parents[1])  # the sweep files' --compare folders are relative to the repository
    assert main(["report", str(tmp_path / name), "--spec", str(LEARNING / f"{name}.yml")]) == 0
    assert (tmp_path / name / "report.md").read_text() == (LEARNING / "results" / name / "report.md").read_text()


def test_status_has_a_line_per_cell_finished_or_not(tmp_path, capsys):
    from sb3_recurrent_offpolicy.sweep.__main__ import main

    out = tmp_path / "sw"
    _write_cell(out, "rtd3", "PendulumV-v0", 0, -200.0)
    running = Cell(algo="rtd3", env="PendulumV-v0", seed=1, n_timesteps=-1, eval_freq=100, eval_episodes=2)
    (out / running.name).mkdir()
    (out / running.name / "cell.json").write_text(json.dumps(running.to_json()))
    (out / running.name / "status.json").write_text(json.dumps({"state": "running", "attempts": 2}))
    # 200 env steps in 6 s since the previous checkpoint: the rate the rest of the budget is timed at
    record = {"folder": "checkpoints/000000000400", "num_timesteps": 400, "n_timesteps": 1000, "wall_time": 8.0}
    record_since = {**record, "recent_env_steps": 200, "recent_seconds": 6.0}
    (out / running.name / "checkpoint.json").write_text(json.dumps(record_since))
    np.savez(out / running.name / "evaluations.npz", timesteps=np.array([200, 400]), results=np.array([[-900.0], [-1100.0]]))
    failed = Cell(algo="td3", env="PendulumV-v0", seed=0, n_timesteps=1000, eval_freq=100, eval_episodes=2)
    (out / failed.name).mkdir()
    (out / failed.name / "cell.json").write_text(json.dumps(failed.to_json()))
    error = "Traceback (most recent call last):\n  ...\nValueError: the env exploded\n"
    (out / failed.name / "status.json").write_text(json.dumps({"state": "failed", "attempts": 3, "error": error}))
    fresh = Cell(algo="td3", env="PendulumV-v0", seed=1, n_timesteps=1000, eval_freq=100, eval_episodes=2)
    (out / fresh.name).mkdir()
    (out / fresh.name / "cell.json").write_text(json.dumps(fresh.to_json()))  # claimed, never started

    from sb3_recurrent_offpolicy.sweep.runner import LOCK_FILE, _sweep_lock

    with _sweep_lock(out):  # a sweep runs there
        assert main(["status", str(out)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "rtd3_PendulumV-v0_s0 | done | 1k of 1k env steps | last -200.0 @ 1k, best -200.0 @ 0.8k | 2 min, 10 env steps/s",
        "rtd3_PendulumV-v0_s1 | running | 0.4k of 1k env steps | attempts 2 | last -1100.0 @ 0.4k, best -900.0 @ 0.2k | "
        "8 s, 50 env steps/s, 18 s to go at the last 0.2k's 33 env steps/s",
        "td3_PendulumV-v0_s0 | failed | 0 of 1k env steps | attempts 3 | error: ValueError: the env exploded",
        "td3_PendulumV-v0_s1 | not started | 0 of 1k env steps",
    ]
    (out / running.name / "checkpoint.json").write_text(json.dumps(record))  # written before the stretch was recorded
    with _sweep_lock(out):
        assert main(["status", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[1].endswith("8 s, 50 env steps/s, 12 s to go at that rate")
    # no sweep holds the folder (one was killed, or its machine shut down): nothing is training the running cell
    assert main(["status", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("rtd3_PendulumV-v0_s1 | interrupted | 0.4k of 1k")
    (out / LOCK_FILE).write_text(json.dumps({"host": "another-node", "pid": 1}))  # held on a node not seen from here
    assert main(["status", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("rtd3_PendulumV-v0_s1 | running | 0.4k of 1k")
    (out / LOCK_FILE).unlink()
    spec = tmp_path / "sweep.yml"  # its cells without a folder are pending; --only as the run selects them
    spec.write_text("algos: [rtd3, td3]\nenvs: [PendulumV-v0]\nseeds: [0, 1, 2]\nn_timesteps: 1000\n")
    assert main(["status", str(out), "--spec", str(spec)]) == 0
    assert capsys.readouterr().out.splitlines()[4:] == ["rtd3_PendulumV-v0_s2 | pending", "td3_PendulumV-v0_s2 | pending"]
    assert main(["status", str(out), "--spec", str(spec), "--only", "td3_*"]) == 0
    assert [line.split(" | ")[:2] for line in capsys.readouterr().out.splitlines()] == [
        ["td3_PendulumV-v0_s0", "failed"],
        ["td3_PendulumV-v0_s1", "not started"],
        ["td3_PendulumV-v0_s2", "pending"],
    ]
    # before its first checkpoint, a cell whose budget is its entry's (n_timesteps -1) reads it from its status
    (out / running.name / "checkpoint.json").unlink()
    (out / running.name / "evaluations.npz").unlink()
    (out / running.name / "status.json").write_text(json.dumps({"state": "running", "attempts": 3, "n_timesteps": 1000}))
    with _sweep_lock(out):
        assert main(["status", str(out), "--only", running.name]) == 0
    assert capsys.readouterr().out.splitlines() == ["rtd3_PendulumV-v0_s1 | running | 0 of 1k env steps | attempts 3"]
    # a finished cell given a longer budget: its status has the new one before its checkpoint does
    (out / running.name / "checkpoint.json").write_text(json.dumps(record))
    (out / running.name / "status.json").write_text(json.dumps({"state": "running", "attempts": 4, "n_timesteps": 2000}))
    with _sweep_lock(out):
        assert main(["status", str(out), "--only", running.name]) == 0
    assert capsys.readouterr().out.splitlines()[0].startswith("rtd3_PendulumV-v0_s1 | running | 0.4k of 2k env steps")
    (tmp_path / "empty").mkdir()
    assert main(["status", str(tmp_path / "empty")]) == 0
    assert "no cell folders under" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="is not a folder"):
        main(["status", str(tmp_path / "typo")])


def test_report_of_nothing_finished_says_so(tmp_path):
    (tmp_path / "sw").mkdir()
    with pytest.raises(ValueError, match="No finished cell"):
        write_report(tmp_path / "sw")
    with pytest.raises(ValueError, match="is not a folder"):
        write_report(tmp_path / "typo")


def test_a_sweep_file_of_several_grids_with_a_file_per_algorithm():
    spec = {
        "seeds": [0, 1],
        "n_timesteps": 1000,
        "conf_file": {"td3": "baselines/td3.yml"},
        "grids": [
            {"algos": ["rtd3"], "envs": ["HopperV-v0"], "params": {"context_length": 32}},
            {"algos": ["td3"], "envs": ["HopperV-v0", "HopperOracle-v0"], "seeds": [0], "n_timesteps": 500},
        ],
    }
    cells = cells_from_spec(spec)
    assert [c.name for c in cells] == [
        "rtd3_HopperV-v0_s0",
        "rtd3_HopperV-v0_s1",
        "td3_HopperV-v0_s0",
        "td3_HopperOracle-v0_s0",
    ]
    assert cells[0].conf_file is None and cells[0].params == {"context_length": "32"} and cells[0].n_timesteps == 1000
    assert cells[2].conf_file == "baselines/td3.yml" and cells[2].n_timesteps == 500 and cells[2].params == {}
    with pytest.raises(ValueError, match="twice"):
        cells_from_spec({**spec, "grids": spec["grids"] + spec["grids"][:1]})


@pytest.mark.parametrize("name", sorted(p.stem for p in LEARNING.glob("*.yml")))
def test_each_benchmark_sweep_file_builds_its_cells(name):
    """A sweep file under benchmarks/learning that nobody has run yet still parses into a grid the runner accepts.

    ``cells_from_spec`` itself refuses unknown keys and a cell named twice; ``check_algorithms`` an unknown algorithm.
    """
    cells = cells_from_spec(yaml.safe_load((LEARNING / f"{name}.yml").read_text()))
    assert cells
    check_algorithms(cells)


@pytest.mark.parametrize("name", sorted(p.stem for p in LEARNING.glob("*.yml")))
def test_the_benchmarks_readme_lists_each_sweep_file_with_its_report_command(name):
    """benchmarks/README.md's table has a row per sweep file, naming the command that rewrites its committed report."""
    rows = [line for line in (LEARNING.parent / "README.md").read_text().splitlines() if line.startswith(f"| `{name}.yml` |")]
    assert len(rows) == 1, f"benchmarks/README.md: one row for {name}.yml, found {len(rows)}"
    if (LEARNING / "results" / name).is_dir():
        folder, spec = f"benchmarks/learning/results/{name}", f"benchmarks/learning/{name}.yml"
        assert f"`python -m sb3_recurrent_offpolicy.sweep report {folder} --spec {spec}`" in rows[0]


@pytest.mark.parametrize("name", sorted(p.name for p in (LEARNING / "results").iterdir() if p.is_dir()))
def test_each_committed_result_is_a_cell_of_its_sweep_file(name):
    """Rerunning a benchmark sweep file over (a copy of) its results folder would skip every committed cell."""
    cells = {cell.name: cell for cell in cells_from_spec(yaml.safe_load((LEARNING / f"{name}.yml").read_text()))}
    results = sorted(p for p in (LEARNING / "results" / name).iterdir() if p.is_dir())
    assert results and {p.name for p in results} <= set(cells)
    for folder in results:
        recorded = Cell.from_json(json.loads((folder / "cell.json").read_text()))
        assert recorded.same_training(cells[folder.name]), folder.name
        assert json.loads((folder / "status.json").read_text())["state"] == "done"


def test_a_second_sweep_on_the_same_folder_is_refused_and_a_stale_lock_is_taken_over(tmp_path):
    from sb3_recurrent_offpolicy.sweep.runner import LOCK_FILE, _sweep_lock, sweep_holder

    with _sweep_lock(tmp_path):
        assert json.loads((tmp_path / LOCK_FILE).read_text())["pid"] > 0
        with pytest.raises(RuntimeError, match="Another sweep runs in"):
            with _sweep_lock(tmp_path):
                pass
    assert not (tmp_path / LOCK_FILE).exists()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (tmp_path / LOCK_FILE).write_text(json.dumps({"host": os.uname().nodename, "pid": int(dead.stdout)}))
    with _sweep_lock(tmp_path):  # the process that held it is gone
        pass
    me = {"host": os.uname().nodename, "pid": os.getpid()}
    (tmp_path / LOCK_FILE).write_text(json.dumps(me))  # a lock without the process's identity: its pid decides
    assert sweep_holder(tmp_path) == me
    (tmp_path / LOCK_FILE).unlink()
    with _sweep_lock(tmp_path):  # this process's own identity, as a lock records it
        mine = json.loads((tmp_path / LOCK_FILE).read_text())
    if sys.platform.startswith("linux"):  # /proc tells a live pid that is not the holder's process: it holds nothing
        assert {"boot", "started"} <= mine.keys()
        (tmp_path / LOCK_FILE).write_text(json.dumps(mine))
        assert sweep_holder(tmp_path) == mine
        for key, other in (("started", "1"), ("boot", "an-earlier-boot")):
            (tmp_path / LOCK_FILE).write_text(json.dumps({**mine, key: other}))
            assert sweep_holder(tmp_path) is None, key
            with _sweep_lock(tmp_path):  # taken over
                pass


def test_only_selects_cells_by_folder_name_and_names_them_when_nothing_matches():
    from sb3_recurrent_offpolicy.sweep.cells import select

    cells = grid(["rtd3", "td3"], ["HopperV-v0", "HopperP-v0"], [0, 1])
    assert [c.name for c in select(cells, ["rtd3_*_s0"])] == ["rtd3_HopperV-v0_s0", "rtd3_HopperP-v0_s0"]
    assert [c.name for c in select(cells, ["*HopperP*_s1", "td3_HopperV-v0_s0"])] == [
        "rtd3_HopperP-v0_s1",
        "td3_HopperV-v0_s0",
        "td3_HopperP-v0_s1",
    ]
    assert select(cells, None) == cells
    with pytest.raises(ValueError, match="no cell's name matches sac_.*the names are rtd3_HopperV-v0_s0"):
        select(cells, ["sac_*"])
