"""Shared pieces of the benchmark scripts."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class RandomWalkEnv(gym.Env):
    """Cheap env of a given observation/action size for speed benchmarks (random observations, fixed horizon)."""

    def __init__(self, obs_dim: int = 6, action_dim: int = 3, horizon: int = 1000) -> None:
        self.observation_space = spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (action_dim,), np.float32)
        self.horizon = horizon

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.t = 0
        return self.np_random.standard_normal(self.observation_space.shape).astype(np.float32), {}

    def step(self, action):
        self.t += 1
        obs = self.np_random.standard_normal(self.observation_space.shape).astype(np.float32)
        return obs, float(-np.square(action).sum()), False, self.t >= self.horizon, {}
