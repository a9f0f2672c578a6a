"""Tiny environments and tiny model settings for the algorithm tests."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_recurrent_offpolicy import RecurrentSACD

TINY_POLICY = dict(rnn_hidden_size=16, net_arch=[16, 16], obs_embed_dim=8, action_embed_dim=4, reward_embed_dim=4)


def tiny(**overrides) -> dict:
    """Constructor kwargs for the tests' smallest model (hidden 16, batch 4, windows of 5);
    ``overrides`` win, and ``policy_kwargs`` in them are merged into the tiny policy's."""
    kwargs = dict(learning_starts=30, batch_size=4, context_length=5, buffer_size=1000, seed=0)
    policy_kwargs = {**TINY_POLICY, **overrides.pop("policy_kwargs", {})}
    return {**kwargs, **overrides, "policy_kwargs": policy_kwargs}


class CueEnv(gym.Env):
    """A POMDP in miniature: a cue shown at t=0 only, then blank observations, fixed horizon.

    The reward pays for actions whose sign matches the cue (with ``discrete``, action 1 is +1 and
    action 0 is -1), so memory helps; ``info["inner_done"]``
    marks every ``inner_length``-th step (for the ``d`` history input); ``terminate_at`` ends the
    episode with a true termination at that step (before the time limit truncates it).
    """

    def __init__(
        self,
        horizon: int = 12,
        inner_length: int = 4,
        terminate_at: int | None = None,
        obs_dim: int = 2,
        discrete: bool = False,
    ) -> None:
        self.observation_space = spaces.Box(-1.0, 1.0, (obs_dim,), np.float32)
        self.action_space = spaces.Discrete(2) if discrete else spaces.Box(-2.0, 2.0, (1,), np.float32)
        self.horizon, self.inner_length, self.terminate_at = horizon, inner_length, terminate_at

    def _obs(self) -> np.ndarray:
        obs = np.zeros(self.observation_space.shape, np.float32)
        obs[0] = self.cue if self.t == 0 else 0.0
        obs[-1] = self.t / self.horizon
        return obs

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.t, self.cue = 0, float(self.np_random.choice([-1.0, 1.0]))
        return self._obs(), {}

    def step(self, action):
        self.t += 1
        sign = 2 * int(action) - 1 if isinstance(self.action_space, spaces.Discrete) else np.sign(action[0])
        reward = float(sign == self.cue)
        terminated = self.terminate_at is not None and self.t >= self.terminate_at
        truncated = self.t >= self.horizon and not terminated
        return self._obs(), reward, terminated, truncated, {"inner_done": self.t % self.inner_length == 0}


class ImageCueEnv(CueEnv):
    """:class:`CueEnv` seen through a channels-last uint8 image: the cue lights a corner at t=0 only."""

    def __init__(self, image_shape: tuple[int, int, int] = (7, 7, 1), **kwargs) -> None:
        super().__init__(**kwargs)
        self.observation_space = spaces.Box(0, 255, image_shape, np.uint8)

    def _obs(self) -> np.ndarray:
        obs = np.zeros(self.observation_space.shape, np.uint8)
        if self.t == 0:
            obs[(0, 0) if self.cue > 0 else (-1, -1)] = 255
        return obs


def cue_env(algo: type, **kwargs) -> CueEnv:
    """The toy POMDP with the action space the algorithm acts in."""
    return CueEnv(discrete=algo is RecurrentSACD, **kwargs)
