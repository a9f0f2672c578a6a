"""Bytes per stored transition: SequenceReplayBuffer vs the physical floor vs SB3's ReplayBuffer.

The floor is each observation once in its dtype + the action + a float32 reward + one flag byte.
Buffers are filled to capacity with episodes of a fixed length (the ring wraps around), then
``bytes_per_transition()`` is read; SB3's figure is its array bytes over its capacity.

usage: python benchmarks/speed/memory.py [--size 200000]
"""

from __future__ import annotations

import argparse

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_recurrent_offpolicy import SequenceReplayBuffer


def fill(buffer, obs_dim: int, action_dim: int, episode_length: int, n_steps: int) -> None:
    obs = np.random.randn(1, obs_dim).astype(np.float32)
    for t in range(n_steps):
        next_obs = np.random.randn(1, obs_dim).astype(np.float32)
        done = np.array([(t + 1) % episode_length == 0])
        buffer.add(
            obs, next_obs, np.zeros((1, action_dim), np.float32), np.zeros(1), done, [{"TimeLimit.truncated": bool(done[0])}]
        )
        obs = np.random.randn(1, obs_dim).astype(np.float32) if done[0] else next_obs


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=200_000)
    args = parser.parse_args()
    print(
        "| obs dim (float32) | action dim | episode length | floor B | SequenceReplayBuffer B | ratio "
        "| SB3 ReplayBuffer B | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for obs_dim, action_dim, length in [(1, 1, 200), (2, 1, 200), (6, 3, 1000), (11, 3, 1000), (6, 3, 64), (6, 3, 10)]:
        obs_space = spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        act_space = spaces.Box(-1, 1, (action_dim,), np.float32)
        seq = SequenceReplayBuffer(args.size, obs_space, act_space, "cpu")
        fill(seq, obs_dim, action_dim, length, int(args.size * 1.5))
        sb3 = ReplayBuffer(args.size, obs_space, act_space, "cpu")
        sb3_bytes = sum(
            getattr(sb3, k).nbytes for k in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
        )
        floor = obs_dim * 4 + action_dim * 4 + 4 + 1
        ours, theirs = seq.bytes_per_transition(), sb3_bytes / args.size
        print(
            f"| {obs_dim} | {action_dim} | {length} | {floor} | {ours:.2f} | {ours / floor:.3f} "
            f"| {theirs:.1f} | {theirs / floor:.2f} |"
        )


if __name__ == "__main__":
    main()
