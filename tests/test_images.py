"""Image observations: the CNN embedder, uint8 storage, and the Cnn*Policy aliases of every algorithm."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from toy_envs import CueEnv, ImageCueEnv

from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentTD3
from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer
from sb3_recurrent_offpolicy.common.recurrent import CnnFeatures, ScaledFlatten, observation_features
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD

SMALL = dict(
    batch_size=4,
    context_length=8,
    learning_starts=24,
    policy_kwargs=dict(rnn_hidden_size=16, net_arch=[16], history_inputs="oa"),
    seed=0,
)


@pytest.mark.parametrize(
    "shape, features_dim",
    [
        ((1, 7, 7), 32 * 3 * 3),  # Delayed-Catch: two valid 3x3 convolutions
        ((3, 5, 5), 32 * 1 * 1),  # Key-to-Door's egocentric view
        ((3, 3, 3), 32 * 3 * 3),  # below 5 pixels: zero padding keeps the size
        ((3, 84, 84), 64 * 7 * 7),  # ordinary images: the Nature-DQN stack
    ],
)
def test_cnn_features_shapes(shape, features_dim):
    cnn = CnnFeatures(shape)
    assert cnn.features_dim == features_dim
    images = th.randint(0, 256, (2, 5, *shape)).float()  # (B, T, C, H, W)
    assert cnn(images).shape == (2, 5, features_dim)
    assert cnn(images[0, 0]).shape == (features_dim,)


def test_cnn_features_scale_images_to_unit_range():
    cnn = CnnFeatures((1, 7, 7))
    images = th.randint(0, 256, (3, 1, 7, 7)).float()
    assert th.allclose(cnn(images), cnn.convs(images / 255.0))
    assert not th.allclose(cnn(images), cnn.convs(images))
    module, dim = observation_features((1, 7, 7), cnn=False)
    assert isinstance(module, ScaledFlatten) and dim == 49
    assert th.allclose(module(images), images.reshape(3, 49) / 255.0)
    assert observation_features((5,), cnn=True)[1] == 5  # vectors pass through unchanged


def test_buffer_stores_images_as_uint8_once():
    space = spaces.Box(0, 255, (1, 7, 7), np.uint8)
    buffer = SequenceReplayBuffer(100, space, spaces.Discrete(3), context_length=4)
    obs = np.full((1, 1, 7, 7), 7, np.uint8)
    for t in range(6):
        next_obs = np.full((1, 1, 7, 7), 8 + t, np.uint8)
        buffer.add(obs, next_obs, np.array([[t % 3]]), np.array([1.0]), np.array([t == 5]), [{}])
        obs = next_obs
    assert buffer.observations.dtype == np.uint8 and buffer.observations.shape == (100, 1, 1, 7, 7)
    # 49 observation bytes + 1 action byte + 4 reward bytes + 1 flag, one extra slot for the 6-step episode
    assert buffer.bytes_per_slot == 49 + 1 + 4 + 1
    batch = buffer.sample(3)
    assert batch.observations.shape == (3, 5, 1, 7, 7) and batch.observations.dtype == th.float32
    values = batch.observations[:, :, 0, 0, 0]
    assert th.equal(values[:, 1:] - values[:, :-1], th.ones(3, 4))  # consecutive observations, unscaled


@pytest.mark.parametrize(
    "algo, policy, image_shape, discrete",
    [
        (RecurrentSACD, "CnnLstmPolicy", (7, 7, 1), True),
        (RecurrentSACD, "CnnGruPolicy", (5, 5, 3), True),
        (RecurrentSACD, "MlpLstmPolicy", (5, 5, 3), True),
        (RecurrentSAC, "CnnGruPolicy", (5, 5, 3), False),
        (RecurrentTD3, "CnnLstmPolicy", (7, 7, 1), False),
    ],
)
def test_image_observations_learn_save_and_load(tmp_path, algo, policy, image_shape, discrete):
    env = ImageCueEnv(image_shape, discrete=discrete)
    model = algo(policy, env, **SMALL)
    model.learn(48)
    assert model.observation_space.shape == (image_shape[2], *image_shape[:2])  # transposed channels-first
    assert model.replay_buffer.observations.dtype == np.uint8
    assert model.policy.cnn == policy.startswith("Cnn")
    # the paper's credit-assignment critic reads h_t only; the actors keep their observation shortcut
    assert (model.policy.critic.shortcut is None) == discrete and model.policy.actor.shortcut is not None
    model.save(tmp_path / "model.zip")
    loaded = algo.load(tmp_path / "model.zip", env=ImageCueEnv(image_shape, discrete=discrete))
    obs = np.stack([ImageCueEnv(image_shape, discrete=discrete).reset(seed=s)[0] for s in range(2)])  # channels-last
    for deterministic in (True,):
        actions, state = model.predict(obs, deterministic=deterministic)
        loaded_actions, loaded_state = loaded.predict(obs, deterministic=deterministic)
        np.testing.assert_allclose(actions, loaded_actions)
        for a, b in zip(state, loaded_state):
            np.testing.assert_allclose(a, b)
    mean, _ = evaluate_policy(loaded, Monitor(ImageCueEnv(image_shape, discrete=discrete)), n_eval_episodes=2)
    assert np.isfinite(mean)


def test_image_observation_errors():
    with pytest.raises(ValueError, match="Mlp\\*Policy aliases"):
        RecurrentSACD("CnnLstmPolicy", CueEnv(discrete=True), **SMALL)
    with pytest.raises(ValueError, match="without 'r'/'d'"):
        RecurrentSACD("CnnLstmPolicy", ImageCueEnv(discrete=True), **{**SMALL, "policy_kwargs": dict(history_inputs="oar")})
    float_images = ImageCueEnv(discrete=True)
    float_images.observation_space = spaces.Box(0.0, 1.0, (7, 7, 1), np.float32)
    with pytest.raises(ValueError, match="uint8 images"):
        RecurrentSACD("CnnLstmPolicy", float_images, **SMALL)


@pytest.mark.parametrize("env_id, kwargs", [("DelayedCatch-v0", dict(runs=2)), ("KeyToDoor-v0", dict(distractor_steps=3))])
def test_rsacd_cnn_runs_on_the_credit_assignment_envs(env_id, kwargs):
    import gymnasium as gym

    import zoo_envs  # noqa: F401

    config = {**SMALL, "context_length": -1, "ent_coef": 0.1, "learning_starts": 30}  # > one episode
    model = RecurrentSACD("CnnLstmPolicy", gym.make(env_id, **kwargs), **config)
    model.learn(70)
    batch = model.replay_buffer.sample(2)
    assert batch.observations.shape[2:] == model.observation_space.shape
    episode_rewards, _ = evaluate_policy(model, Monitor(gym.make(env_id, **kwargs)), n_eval_episodes=1)
    assert np.isfinite(episode_rewards)
