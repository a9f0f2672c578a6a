"""A plain recurrent TD3 update in PyTorch, the yardstick of update_speed.py.

What a straightforward implementation of the paper's agent does per update, at the given sizes:
separate actor and critic encoders (embedders of o_t and a_{t-1}, one RNN layer), the current
input shortcut, MLP heads, twin Q heads, target networks; one critic step on the one-step TD3
target over a window of T transitions, one actor step (the critic's RNN run again for it), and a
Polyak update parameter by parameter. No buffer, no masking beyond a full mask: the data are random
tensors, so the figure is the cost of the networks and their updates only.

usage: python benchmarks/speed/reference_update.py [--rnn lstm] [--batch 64] [--len 64] [--steps 10] [--threads 1]
       [--hidden 128] [--arch 256 256]
prints ``updates_per_s=<value>``.
"""

from __future__ import annotations

import argparse
import copy
import time

import torch as th
import torch.nn.functional as F
from torch import nn


class Network(nn.Module):
    """Encoder over ``(o_t, a_{t-1})`` plus a head on ``[h_t, relu(W [o_t, extra_t])]``."""

    def __init__(self, obs_dim: int, action_dim: int, rnn: str, hidden: int, arch: list[int], extra: int, out: int) -> None:
        super().__init__()
        self.obs_embed, self.action_embed = nn.Linear(obs_dim, 32), nn.Linear(action_dim, 16)
        self.rnn = (nn.LSTM if rnn == "lstm" else nn.GRU)(48, hidden, batch_first=True)
        self.shortcut = nn.Linear(obs_dim + extra, 64)
        layers, size = [], hidden + 64
        for width in arch:
            layers += [nn.Linear(size, width), nn.ReLU()]
            size = width
        self.head = nn.Sequential(*layers, nn.Linear(size, out))

    def memory(self, obs: th.Tensor, prev_actions: th.Tensor) -> th.Tensor:
        x = th.cat([F.relu(self.obs_embed(obs)), F.relu(self.action_embed(prev_actions))], dim=-1)
        return self.rnn(x)[0]

    def forward(self, memory: th.Tensor, obs: th.Tensor, *extra: th.Tensor) -> th.Tensor:
        return self.head(th.cat([memory, F.relu(self.shortcut(th.cat([obs, *extra], dim=-1)))], dim=-1))


def make_update(
    rnn: str,
    batch: int,
    length: int,
    hidden: int = 128,
    arch: tuple[int, ...] = (256, 256),
    obs_dim: int = 6,
    action_dim: int = 3,
):
    """The update step of a plain recurrent TD3 at these sizes, as a function of no arguments."""
    arch = list(arch)
    actor = Network(obs_dim, action_dim, rnn, hidden, arch, 0, action_dim)
    critics = nn.ModuleList(Network(obs_dim, action_dim, rnn, hidden, arch, action_dim, 1) for _ in range(2))
    actor_target, critics_target = copy.deepcopy(actor), copy.deepcopy(critics)
    actor_opt = th.optim.Adam(actor.parameters(), lr=3e-4)
    critic_opt = th.optim.Adam(critics.parameters(), lr=3e-4)
    obs = th.randn(batch, length + 1, obs_dim)
    prev_actions = th.rand(batch, length + 1, action_dim) * 2 - 1
    actions, rewards = prev_actions[:, 1:], th.randn(batch, length, 1)
    gamma, tau = 0.99, 0.005

    def update() -> None:
        with th.no_grad():
            next_actions = th.tanh(actor_target(actor_target.memory(obs, prev_actions)[:, 1:], obs[:, 1:]))
            next_actions = (next_actions + (0.2 * th.randn_like(next_actions)).clamp(-0.5, 0.5)).clamp(-1, 1)
            next_q = th.min(*[q(q.memory(obs, prev_actions)[:, 1:], obs[:, 1:], next_actions) for q in critics_target])
            target = rewards + gamma * next_q
        critic_loss = sum(
            F.mse_loss(q(q.memory(obs[:, :-1], prev_actions[:, :-1]), obs[:, :-1], actions), target) for q in critics
        )
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        q1 = critics[0]
        policy_actions = th.tanh(actor(actor.memory(obs[:, :-1], prev_actions[:, :-1]), obs[:, :-1]))
        actor_loss = -q1(q1.memory(obs[:, :-1], prev_actions[:, :-1]), obs[:, :-1], policy_actions).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        with th.no_grad():
            for online, target_net in ((actor, actor_target), (critics, critics_target)):
                for p, p_target in zip(online.parameters(), target_net.parameters()):
                    p_target.mul_(1 - tau).add_(tau * p)

    return update


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rnn", default="lstm", choices=["lstm", "gru"])
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--len", type=int, default=64)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--hidden", type=int, default=128)
    parser.add_argument("--arch", type=int, nargs="+", default=[256, 256])
    args = parser.parse_args()
    if args.threads:
        th.set_num_threads(args.threads)
    th.manual_seed(0)
    update = make_update(args.rnn, args.batch, args.len, args.hidden, tuple(args.arch))
    update()  # warm-up
    start = time.perf_counter()
    for _ in range(args.steps):
        update()
    print(f"updates_per_s={args.steps / (time.perf_counter() - start):.4f}")


if __name__ == "__main__":
    main()
