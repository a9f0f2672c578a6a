"""RecurrentTD3 / RecurrentSAC / RecurrentSACD: learning loop, acting state, save/load, SB3 tooling, bad input."""

from __future__ import annotations

import copy
import os
import subprocess
import sys
import warnings
from collections import defaultdict
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize
from toy_envs import CueEnv, cue_env, tiny

from sb3_recurrent_offpolicy import HistoryWrapper, RecurrentSAC, RecurrentSACD, RecurrentTD3
from sb3_recurrent_offpolicy.common.history import HistoryInputs
from sb3_recurrent_offpolicy.common.recurrent import HistoryEncoder

ALGOS = [RecurrentTD3, RecurrentSAC, RecurrentSACD]
HISTORIES = ["o", "oa", "or", "oar", "oard"]


def rollout_predictions(model, env: gym.Env, n_steps: int = 30) -> np.ndarray:
    """Deterministic actions of ``n_steps`` steps, carrying the state like evaluate_policy does."""
    obs, _ = env.reset(seed=3)
    state, start, actions = None, True, []
    for _ in range(n_steps):
        action, state = model.predict(obs, state=state, episode_start=np.array([start]), deterministic=True)
        actions.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        start = terminated or truncated
        if start:
            obs, _ = env.reset()
    return np.array(actions)


@pytest.mark.parametrize("algo", ALGOS)
@pytest.mark.parametrize("rnn", ["lstm", "gru"])
@pytest.mark.parametrize("history", HISTORIES)
def test_learn_every_variant(algo, rnn, history):
    model = algo(f"Mlp{rnn.capitalize()}Policy", cue_env(algo), **tiny(policy_kwargs=dict(history_inputs=history)))
    assert model.policy.rnn_type == rnn and model.history_inputs == history
    model.learn(60)
    assert model._n_updates > 0
    assert model.replay_buffer.observations.shape[-1] == 2  # history columns are never stored
    model.train(gradient_steps=2, batch_size=4)
    logged = model.logger.name_to_value
    for key in (
        "train/critic_loss",
        "train/actor_loss",
        "train/q_values",
        "train/critic_rnn_grad_norm",
        "train/actor_rnn_grad_norm",
    ):
        assert np.isfinite(logged[key]), key
    if algo is not RecurrentTD3:
        assert logged["train/ent_coef"] > 0


@pytest.mark.parametrize("algo", ALGOS)
def test_acting_sees_what_training_sees(algo):
    """Stepping predict() through an episode gives the actions of one RNN pass over its buffer window."""
    model = algo(
        "MlpLstmPolicy",
        cue_env(algo, horizon=12),
        **tiny(learning_starts=1000, context_length=-1, policy_kwargs=dict(history_inputs="oard")),
    )
    model.learn(12)  # one episode of random actions, stored
    batch = model.replay_buffer.sample(1, context_length=-1)
    obs, prev_actions = batch.observations, batch.prev_actions  # o_0..o_12, a_{-1}..a_11
    with th.no_grad():
        one_pass = model.actor.act(model.actor.memory(obs, prev_actions), obs, deterministic=True)[0].numpy()
    state = None
    for t in range(obs.shape[1]):
        _, state = model.predict(obs[0, t].numpy(), state=state, episode_start=np.array([t == 0]), deterministic=True)
        np.testing.assert_allclose(state[-1][0], model.policy.action_vector(one_pass[t : t + 1])[0], rtol=1e-4, atol=1e-5)
        if t < batch.actions.shape[1]:  # then act with the stored action, as the rollout did
            state = (*state[:-1], batch.prev_actions[:, t + 1].numpy())


def test_predict_is_pure_and_resets_on_episode_start():
    model = RecurrentTD3("MlpGruPolicy", make_vec_env(CueEnv, n_envs=2), **tiny())
    obs = np.random.uniform(-1, 1, (2, 2)).astype(np.float32)
    fresh, fresh_state = model.predict(obs, state=None, episode_start=np.ones(2, dtype=bool))
    _, state = model.predict(obs)
    _, state = model.predict(obs, state=state)
    saved = [s.copy() for s in state]
    mixed, mixed_state = model.predict(obs, state=state, episode_start=np.array([True, False]))
    for before, after in zip(saved, state):
        np.testing.assert_array_equal(before, after)  # the given state is not modified
    np.testing.assert_allclose(mixed[0], fresh[0], rtol=1e-6)  # env 0 restarted from zero
    assert not np.allclose(mixed[1], fresh[1])  # env 1 kept its history
    continued, _ = model.predict(obs, state=state, episode_start=np.array([False, False]))
    np.testing.assert_allclose(mixed[1], continued[1], rtol=1e-6)
    single, single_state = model.predict(obs[0])  # one unvectorised observation
    assert single.shape == (1,) and single_state[0].shape == (1, 1, 16)
    with pytest.raises(ValueError, match="Invalid recurrent state"):
        model.predict(obs, state=(np.zeros((1, 2, 16)),))


def test_rollout_state_resets_where_episodes_start():
    model = RecurrentSAC("MlpLstmPolicy", make_vec_env(CueEnv, n_envs=2), **tiny(learning_starts=12))
    model.learn(20)
    model._last_episode_starts = np.array([True, False])
    before = model.policy._state_to_numpy(*model._rollout_state)
    model._sample_action(learning_starts=0, n_envs=2)
    after = model.policy._state_to_numpy(*model._rollout_state)
    # the rollout's tensor path gives the RNN state of the public predict() from the same state
    expected = model.policy.predict(model._last_obs, state=before, episode_start=np.array([True, False]))[1]
    for got, want in zip(after[:-1], expected[:-1]):
        np.testing.assert_allclose(got, want, rtol=1e-6)
    zero = model.policy.predict(model._last_obs[:1], state=None)[1]
    np.testing.assert_allclose(after[0][:, :1], zero[0], rtol=1e-6)
    # a new learn() call resets the environments and the rollout state with them
    model.learn(4)
    assert model._rollout_state is not None and model._rollout_state[0][0].shape == (2, 16)


def test_truncation_bootstraps_and_termination_does_not():
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(horizon=6), **tiny(learning_starts=100))
    model.learn(12)  # two truncated episodes
    assert not model.replay_buffer.terminated.any()
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(horizon=6, terminate_at=4), **tiny(learning_starts=100))
    model.learn(8)  # two terminated episodes of 4 steps
    batch = model.replay_buffer.sample(8, context_length=-1)
    np.testing.assert_array_equal(batch.terminated.numpy(), np.tile([0, 0, 0, 1], (8, 1)))
    # the final observation is stored: o_4 shows t = 4 / horizon
    np.testing.assert_allclose(batch.observations[:, 4, -1].numpy(), 4 / 6)


@pytest.mark.parametrize("algo", ALGOS)
def test_save_load_round_trip(algo, tmp_path):
    model = algo("MlpGruPolicy", cue_env(algo), **tiny(policy_kwargs=dict(history_inputs="oar")))
    model.learn(50)
    expected = rollout_predictions(model, model.wrap_history(cue_env(algo)))
    model.save(tmp_path / "model.zip")
    model.save_replay_buffer(tmp_path / "buffer.pkl")

    loaded = algo.load(tmp_path / "model.zip")  # to act only
    assert not hasattr(loaded.replay_buffer, "observations")  # no replay buffer storage allocated
    np.testing.assert_allclose(rollout_predictions(loaded, loaded.wrap_history(cue_env(algo))), expected, rtol=1e-6)

    resumed = algo.load(tmp_path / "model.zip", env=cue_env(algo))  # the env gets its HistoryWrapper
    resumed.load_replay_buffer(tmp_path / "buffer.pkl")
    assert resumed.replay_buffer.size() == model.replay_buffer.size()
    resumed.learn(20, reset_num_timesteps=False)
    assert resumed.num_timesteps == 70 and resumed._n_updates > model._n_updates


@pytest.mark.parametrize("algo", ALGOS)
def test_policy_saves_and_loads_alone(algo, tmp_path):
    """SB3's policy-only round trip: ``model.policy.save(path)``, then ``Policy.load(path)`` acts the same."""
    model = algo("MlpGruPolicy", cue_env(algo), **tiny(policy_kwargs=dict(history_inputs="oar")))
    model.learn(50)
    model.policy.save(tmp_path / "policy.pth")
    policy = type(model.policy).load(tmp_path / "policy.pth")
    assert policy.rnn_type == "gru" and policy.history.spec == "oar"
    env = model.wrap_history(cue_env(algo))
    obs, _ = env.reset(seed=1)
    state, loaded_state, start = None, None, np.ones(1, dtype=bool)
    for _ in range(12):  # the state carries over steps: compare a whole stretch of an episode
        action, state = model.policy.predict(obs[None], state, start, deterministic=True)
        loaded_action, loaded_state = policy.predict(obs[None], loaded_state, start, deterministic=True)
        np.testing.assert_allclose(loaded_action, action, rtol=1e-6)
        obs, _, terminated, truncated, _ = env.step(action[0])
        start = np.array([terminated or truncated])
        if start[0]:
            obs, _ = env.reset()


def updated_parameters(model, batch) -> list[th.Tensor]:
    """The policy's parameters after one update on ``batch`` from the model's current state (the model is kept)."""
    twin = copy.deepcopy(model)
    th.manual_seed(0)
    twin._update(batch, defaultdict(list))
    return [p.detach().clone() for p in twin.policy.parameters()]


@pytest.mark.parametrize("algo", ALGOS)
def test_burn_in_steps_reach_the_rnn_and_no_loss(algo, tmp_path):
    model = algo("MlpLstmPolicy", cue_env(algo), burn_in=3, **tiny(learning_starts=60))
    model.learn(60)  # fills the buffer; nothing trained yet
    np.random.seed(0)
    batch = model._sample_batch(16)
    assert batch.mask.shape == (16, 5 + 3)  # context_length + burn_in steps per window
    warm = batch.mask.argmax(dim=1)
    assert warm.max() == 3 and (batch.mask.sum(dim=1) == 5).all()  # CueEnv's episodes are longer than 5 + 3
    burn = th.arange(8)[None, :] < warm[:, None]
    band = batch.mask.bool()

    def rewards_plus_100(where: th.Tensor):
        return batch._replace(rewards=th.where(where, batch.rewards + 100.0, batch.rewards))

    before = updated_parameters(model, batch)
    for p, q in zip(before, updated_parameters(model, rewards_plus_100(burn))):
        th.testing.assert_close(p, q, rtol=0, atol=0)  # the burn-in's transitions reach no loss
    changed = updated_parameters(model, rewards_plus_100(band))
    assert any(not th.equal(p, q) for p, q in zip(before, changed))  # the window's do
    model.save(tmp_path / "model.zip")
    assert algo.load(tmp_path / "model.zip").burn_in == 3
    assert algo("MlpLstmPolicy", cue_env(algo), **tiny()).burn_in == 0  # the paper's zero-start windows by default


def test_load_or_set_env_onto_other_spaces_is_a_clear_error(tmp_path):
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(), **tiny())
    model.save(tmp_path / "model.zip")
    with pytest.raises(ValueError, match="observation_space .* differs from the model's.*history_inputs='oa'.*without env"):
        RecurrentTD3.load(tmp_path / "model.zip", env=CueEnv(obs_dim=3))
    with pytest.raises(ValueError, match="Cannot set the env of this RecurrentTD3: its observation_space .* history_inputs"):
        model.set_env(CueEnv(obs_dim=3))
    model.set_env(CueEnv())  # the same spaces: accepted


@pytest.mark.parametrize("algo", ALGOS)
def test_max_grad_norm_clips_every_gradient_step(algo):
    """With ``max_grad_norm`` the gradients each optimiser steps with are clipped to it; without, they are not."""

    def step_norms(max_grad_norm):
        model = algo("MlpLstmPolicy", cue_env(algo), max_grad_norm=max_grad_norm, **tiny(learning_starts=40))
        model.learn(40)  # fills the buffer; nothing trained yet
        norms = []

        def record_norm_before_step(optimizer):
            step = optimizer.step

            def recorded_step(*args, **kwargs):
                grads = [p.grad for group in optimizer.param_groups for p in group["params"] if p.grad is not None]
                norms.append(th.linalg.vector_norm(th.stack([g.norm() for g in grads])).item())
                return step(*args, **kwargs)

            optimizer.step = recorded_step

        record_norm_before_step(model.actor.optimizer)
        record_norm_before_step(model.critic.optimizer)
        model.train(gradient_steps=6, batch_size=4)
        return norms

    clipped = step_norms(1e-3)
    assert len(clipped) >= 6 and max(clipped) <= 1e-3 * (1 + 1e-4)
    assert max(step_norms(None)) > 1e-3  # the bound above is not met by chance


def test_bad_algorithm_and_policy_arguments_are_clear_errors():
    from stable_baselines3.common.buffers import ReplayBuffer
    from stable_baselines3.common.utils import ConstantSchedule

    from sb3_recurrent_offpolicy.rtd3.policies import CnnLstmPolicy, MlpLstmPolicy

    with pytest.raises(ValueError, match="needs a SequenceReplayBuffer .*got ReplayBuffer: leave replay_buffer_class unset"):
        RecurrentTD3("MlpLstmPolicy", CueEnv(), replay_buffer_class=ReplayBuffer, **tiny())
    with pytest.raises(ValueError, match="ent_coef='entropy' is invalid: use a positive number, 'auto'"):
        RecurrentSAC("MlpLstmPolicy", CueEnv(), ent_coef="entropy", **tiny())
    with pytest.raises(ValueError, match="initial entropy coefficient must be positive, got -1.0"):
        RecurrentSAC("MlpLstmPolicy", CueEnv(), ent_coef="auto_-1", **tiny())
    box, action = gym.spaces.Box(-1, 1, (2,), np.float32), gym.spaces.Box(-1, 1, (1,), np.float32)
    schedule = ConstantSchedule(1e-3)
    with pytest.raises(ValueError, match="history_inputs='oar' reads \\['r'\\], which the observations do not carry"):
        MlpLstmPolicy(box, action, schedule, history_inputs="oar", history_columns="")
    with pytest.raises(ValueError, match="too small to hold the 2 appended"):
        MlpLstmPolicy(box, action, schedule, history_inputs="oard", history_columns="rd")
    channels_last = gym.spaces.Box(0, 255, (7, 7, 1), np.uint8)
    with pytest.raises(ValueError, match="reads channels-first images"):
        CnnLstmPolicy(channels_last, action, schedule, history_inputs="oa")


def test_a_fixed_entropy_coefficient_is_saved_and_loaded(tmp_path):
    model = RecurrentSAC("MlpLstmPolicy", CueEnv(), ent_coef=0.2, **tiny())
    model.learn(40)
    model.save(tmp_path / "model.zip")
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    loaded = RecurrentSAC.load(tmp_path / "model.zip", env=CueEnv())
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    assert loaded.ent_coef_optimizer is None and loaded.ent_coef_tensor.item() == pytest.approx(0.2)
    loaded.learn(10, reset_num_timesteps=False)
    assert loaded.ent_coef_tensor.item() == pytest.approx(0.2)  # fixed: not learned


def test_predict_names_an_episode_start_of_the_wrong_length():
    model = RecurrentSAC("MlpLstmPolicy", CueEnv(), **tiny())
    obs = np.zeros((4, 2), np.float32)
    with pytest.raises(ValueError, match=r"episode_start has 1 value\(s\) but the observation holds 4 .*shape \(4,\)"):
        model.predict(obs, episode_start=np.array([True]))
    assert model.predict(obs, episode_start=np.ones(4, dtype=bool))[0].shape == (4, 1)
    assert model.predict(obs[0], episode_start=True)[0].shape == (1,)  # one env: a scalar will do


@pytest.mark.parametrize("algo", ALGOS)
def test_a_budget_within_learning_starts_warns_that_nothing_is_trained(algo, recwarn):
    model = algo("MlpLstmPolicy", cue_env(algo), **tiny(learning_starts=30))
    with pytest.warns(UserWarning, match="ends at 30 env steps.*learning_starts=30: no gradient step"):
        model.learn(30)
    assert model._n_updates == 0
    recwarn.clear()
    model.learn(20, reset_num_timesteps=False)  # 50 steps in all: trained, no warning
    assert model._n_updates > 0 and not [w for w in recwarn if "no gradient step" in str(w.message)]


@pytest.mark.parametrize("algo", ALGOS)
def test_policy_aliases_are_importable_and_saved_by_reference(algo):
    import importlib
    import pickle

    module = importlib.import_module(algo.__module__.rsplit(".", 1)[0] + ".policies")
    package = importlib.import_module(algo.__module__.rsplit(".", 1)[0])
    expected = {"MlpLstmPolicy": ("lstm", False), "MlpGruPolicy": ("gru", False), "CnnLstmPolicy": ("lstm", True),
                "CnnGruPolicy": ("gru", True)}  # fmt: skip
    assert list(algo.policy_aliases) == list(expected)
    base = algo.policy_aliases["MlpLstmPolicy"]
    for name, (rnn_type, cnn) in expected.items():
        cls = algo.policy_aliases[name]
        assert getattr(module, name) is cls is getattr(package, name) and issubclass(cls, base)
        assert (cls.default_rnn_type, cls.cnn) == (rnn_type, cnn)
        assert cls.__name__ == name or cls is base
        assert pickle.loads(pickle.dumps(cls)) is cls


def test_evaluate_policy_and_eval_callback():
    model = RecurrentSAC("MlpLstmPolicy", CueEnv(), **tiny(policy_kwargs=dict(history_inputs="or")))
    eval_env = model.wrap_history(CueEnv())
    callback = EvalCallback(eval_env, eval_freq=20, n_eval_episodes=2, log_path=".", warn=False, verbose=0)
    model.learn(60, callback=callback)
    assert len(callback.evaluations_results) == 3
    with warnings.catch_warnings(record=True) as caught:  # the README's line: a Monitor inside, no warning
        warnings.simplefilter("always")
        mean, _ = evaluate_policy(model, model.wrap_history(Monitor(CueEnv())), n_eval_episodes=2)
    assert 0 <= mean <= 12 and not [w for w in caught if "Monitor" in str(w.message)]
    # an eval env without the previous-reward column fails before training, naming the fix
    with pytest.raises(ValueError, match="wrap_history"):
        model.learn(10, callback=EvalCallback(CueEnv(), eval_freq=5, warn=False))
    with pytest.raises(ValueError, match="HistoryWrapper"):
        evaluate_policy(model, CueEnv(), n_eval_episodes=1)


@pytest.mark.parametrize("vec_env_cls", [DummyVecEnv, SubprocVecEnv])
def test_two_envs(vec_env_cls):
    env = make_vec_env(
        CueEnv, n_envs=2, vec_env_cls=vec_env_cls, wrapper_class=HistoryWrapper, wrapper_kwargs=dict(history_inputs="oar")
    )
    model = RecurrentTD3("MlpLstmPolicy", env, **tiny(policy_kwargs=dict(history_inputs="oar")))
    model.learn(60)
    assert model.replay_buffer.size() == 60
    env.close()


def test_vec_env_without_history_wrapper_is_a_clear_error():
    with pytest.raises(ValueError, match="wrapper_class=HistoryWrapper"):
        RecurrentSAC("MlpLstmPolicy", make_vec_env(CueEnv, n_envs=2), **tiny(policy_kwargs=dict(history_inputs="oar")))


def test_vecnormalize():
    env = VecNormalize(make_vec_env(CueEnv, n_envs=1, wrapper_class=HistoryWrapper, wrapper_kwargs=dict(history_inputs="oar")))
    model = RecurrentSAC("MlpGruPolicy", env, **tiny(policy_kwargs=dict(history_inputs="oar")))
    model.learn(60)
    assert model._n_updates > 0
    raw = model.replay_buffer.observations[:60, 0, 0]  # cue column: -1, 0 or 1 before normalisation
    assert np.allclose(raw, np.round(raw), atol=1e-6)  # the buffer keeps unnormalised observations


def test_progress_bar_and_tensorboard(tmp_path):
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(), tensorboard_log=str(tmp_path / "tb"), **tiny())
    model.learn(40, progress_bar=True)
    assert any("events.out.tfevents" in f for _, _, files in os.walk(tmp_path / "tb") for f in files)


@pytest.mark.parametrize("algo", ALGOS)
def test_same_seed_same_run(algo):
    params = []
    for _ in range(2):
        model = algo("MlpLstmPolicy", cue_env(algo), **tiny(seed=7))
        model.learn(50)
        params.append(th.cat([p.flatten() for p in model.policy.parameters()]))
    assert th.equal(params[0], params[1])


@pytest.mark.parametrize("algo", ALGOS)
def test_adam_is_fused_by_default_and_optimizer_kwargs_override_it(algo):
    model = algo("MlpLstmPolicy", cue_env(algo), **tiny())
    assert all(group["fused"] for net in (model.actor, model.critic) for group in net.optimizer.param_groups)
    plain = algo("MlpLstmPolicy", cue_env(algo), **tiny(policy_kwargs=dict(optimizer_kwargs=dict())))
    assert not any(group["fused"] for group in plain.critic.optimizer.param_groups)
    model.learn(50)  # the fused step runs (on the CPU, torch >= 2.4)


def test_shared_encoder_ablation():
    model = RecurrentSAC("MlpLstmPolicy", CueEnv(), **tiny(policy_kwargs=dict(shared_encoder=True)))
    assert model.actor.encoder is model.critic.encoder
    assert model.critic_target.encoder is not model.critic.encoder
    model.learn(50)
    td3 = RecurrentTD3("MlpLstmPolicy", CueEnv(), **tiny(policy_kwargs=dict(shared_encoder=True)))
    td3.learn(50)
    assert td3.actor_target.encoder is td3.critic_target.encoder


def test_bad_input_errors():
    with pytest.raises(ValueError, match="Box action space.*RecurrentSACD"):
        RecurrentTD3("MlpLstmPolicy", "CartPole-v1")
    with pytest.raises(ValueError, match="Box action space"):
        RecurrentSAC("MlpLstmPolicy", "CartPole-v1")
    with pytest.raises(ValueError, match="Discrete action space.*use RecurrentSAC"):
        RecurrentSACD("MlpLstmPolicy", CueEnv())
    with pytest.raises(ValueError, match="flat Box observation"):
        RecurrentSAC(
            "MlpLstmPolicy",
            gym.wrappers.TransformObservation(
                CueEnv(), lambda o: {"x": o}, gym.spaces.Dict({"x": CueEnv().observation_space})
            ),
        )
    for bad in (0, -2):
        with pytest.raises(ValueError, match="context_length"):
            RecurrentTD3("MlpLstmPolicy", CueEnv(), context_length=bad)
    for bad in (-1, 2.5):
        with pytest.raises(ValueError, match="burn_in"):
            RecurrentSAC("MlpLstmPolicy", CueEnv(), burn_in=bad)
    with pytest.raises(ValueError, match="whole-episode windows"):
        RecurrentSAC("MlpLstmPolicy", CueEnv(), context_length=-1, burn_in=8)
    with pytest.raises(ValueError, match="Unknown history_inputs 'oxa'"):
        RecurrentTD3("MlpLstmPolicy", CueEnv(), policy_kwargs=dict(history_inputs="oxa"))
    with pytest.raises(ValueError, match="Unknown history_inputs 'ora'"):
        RecurrentTD3("MlpLstmPolicy", CueEnv(), policy_kwargs=dict(history_inputs="ora"))
    with pytest.raises(ValueError, match="Unknown policy 'MlpPolicy'.*MlpGruPolicy"):
        RecurrentTD3("MlpPolicy", CueEnv())
    with pytest.raises(ValueError, match="rnn_type"):
        RecurrentTD3("MlpLstmPolicy", CueEnv(), policy_kwargs=dict(rnn_type="transformer"))
    with pytest.raises(KeyError, match="inner_done"):
        env = HistoryWrapper(gym.make("Pendulum-v1"), "oard")
        env.reset(seed=0)
        env.step(env.action_space.sample())
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(), **tiny(learning_starts=0, context_length=-1))
    with pytest.raises(ValueError, match="No complete training window"):
        model.learn(3)  # whole-episode windows, but no episode has finished yet


def test_import_is_light():
    heavy = "('rl_zoo3', 'optuna', 'pybullet', 'mujoco')"
    code = f"import sys, sb3_recurrent_offpolicy; print(any(m in sys.modules for m in {heavy}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def _imports(path: Path, root: Path) -> set[str]:
    """The modules of the repository that ``path`` imports anywhere (function-level imports included)."""
    import ast

    def is_module(name: str) -> bool:
        return root.joinpath(*name.split(".")).with_suffix(".py").is_file()

    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # "from package import module" imports the module, "from module import name" the module itself
            names = [f"{node.module}.{a.name}" for a in node.names if is_module(f"{node.module}.{a.name}")] or [node.module]
        found |= {n for n in names if n.split(".")[0] in ("sb3_recurrent_offpolicy", "zoo_envs")}
    return found


def test_no_import_cycles_between_modules():
    root = Path(__file__).resolve().parents[1]
    modules = {}
    for package in ("sb3_recurrent_offpolicy", "zoo_envs"):
        for path in (root / package).rglob("*.py"):
            name = ".".join(path.relative_to(root).with_suffix("").parts).removesuffix(".__init__")
            modules[name] = _imports(path, root)

    def cycle_from(start: str, module: str, seen: tuple[str, ...]) -> tuple[str, ...] | None:
        for target in sorted(modules.get(module, ())):
            if target == start:
                return (*seen, target)
            if target not in seen:
                found = cycle_from(start, target, (*seen, target))
                if found:
                    return found
        return None

    cycles = [cycle for start in sorted(modules) if (cycle := cycle_from(start, start, (start,)))]
    assert not cycles, f"import cycles: {cycles[:3]}"


def test_env_may_carry_more_history_columns_than_the_model_reads(tmp_path):
    """One env configuration (with r and d) serves models of any history inputs, e.g. in a hyperparameter search."""
    env = make_vec_env(CueEnv, n_envs=1, wrapper_class=HistoryWrapper, wrapper_kwargs=dict(history_inputs="oard"))
    model = RecurrentSAC("MlpGruPolicy", env, **tiny(policy_kwargs=dict(history_inputs="oa")))
    assert model.policy.history_columns == "rd" and model.actor.encoder.reward_embed is None
    model.learn(40)
    model.save(tmp_path / "m.zip")
    loaded = RecurrentSAC.load(tmp_path / "m.zip", env=CueEnv())  # wrapped with the saved columns
    assert loaded.observation_space.shape == (4,)
    for_d = RecurrentTD3("MlpLstmPolicy", env, **tiny(policy_kwargs=dict(history_inputs="od")))
    assert for_d.actor.encoder.read_columns == [1]
    with pytest.raises(ValueError, match="needs the observation columns 'r'"):
        RecurrentTD3("MlpLstmPolicy", make_vec_env(CueEnv, n_envs=1), **tiny(policy_kwargs=dict(history_inputs="or")))


@pytest.mark.parametrize("rnn_type", ["lstm", "gru"])
def test_the_acting_cell_step_is_the_training_rnn(rnn_type):
    """``HistoryEncoder.step`` (the cell kernel of acting) chained over a window gives ``forward``'s outputs."""
    encoder = HistoryEncoder((3,), 2, HistoryInputs.parse("oar"), "r", rnn_type, hidden_size=8)
    obs, prev_actions = th.randn(4, 6, 4), th.randn(4, 6, 2)
    with th.no_grad():
        sequence, final = encoder(obs, prev_actions)
        zeros = th.zeros(4, 8)
        hidden = (zeros, zeros) if rnn_type == "lstm" else zeros
        for t in range(6):
            out, hidden = encoder.step(obs[:, t], prev_actions[:, t], hidden)
            th.testing.assert_close(out, sequence[:, t], rtol=1e-5, atol=1e-6)
    for got, want in zip(hidden if rnn_type == "lstm" else (hidden,), final if rnn_type == "lstm" else (final,)):
        th.testing.assert_close(got, want[0], rtol=1e-5, atol=1e-6)
