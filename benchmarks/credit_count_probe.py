"""Probe: can RecurrentSACD's critic LSTM count Delayed-Catch catches when told the answer?

Fills the replay buffer with random-policy episodes of ``DelayedCatch-v0`` (``--runs`` runs), then
trains the critic's first Q head by regression on the final step only: Q(h_T, a_T) -> the episode's
reward (= the number of catches, which only the memory of the earlier runs can tell). Prints the
final-step MSE against the variance of the count (what a memoryless predictor would score).
A low MSE after a few thousand updates says the architecture can hold the count; then slow RL
learning comes from the TD signal, not from the network.

usage: python benchmarks/credit_count_probe.py [--runs 5] [--updates 3000] [--lr 1e-3]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch as th

import zoo_envs  # noqa: F401  (registers the env ids)
from sb3_recurrent_offpolicy.common.type_aliases import SequenceBatch
from sb3_recurrent_offpolicy.common.utils import masked_mean
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD


def taken_action_q(model: RecurrentSACD, batch: SequenceBatch) -> th.Tensor:
    """``Q_1(h_t, a_t)`` of the actions taken in ``batch``, ``(B, T)``, from one pass of the critic."""
    obs, prev_actions = batch.observations[:, :-1], batch.prev_actions[:, :-1]
    q = model.critic.q_values(model.critic.memory(obs, prev_actions), obs)[0]
    return q.gather(-1, batch.actions.unsqueeze(-1)).squeeze(-1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=600)
    parser.add_argument("--updates", type=int, default=3000)
    parser.add_argument("--lr", type=float, default=1e-3)
    args = parser.parse_args()
    th.set_num_threads(1)
    env = gym.make("DelayedCatch-v0", runs=args.runs)
    policy_kwargs = dict(rnn_hidden_size=64, net_arch=[64, 64], history_inputs="o")
    model = RecurrentSACD("MlpLstmPolicy", env, seed=0, learning_starts=10**9, context_length=-1, policy_kwargs=policy_kwargs)
    model.learn(env.unwrapped.episode_steps * args.episodes)  # random actions only: learning never starts
    optimizer = th.optim.Adam(model.critic.parameters(), lr=args.lr)
    start = time.time()
    for update in range(args.updates + 1):
        batch = model._sample_batch(32)
        q = taken_action_q(model, batch)
        last = batch.terminated * batch.mask
        loss = masked_mean((q - batch.rewards) ** 2, last)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if update % 500 == 0:
            variance = masked_mean((batch.rewards - masked_mean(batch.rewards, last)) ** 2, last).item()
            print(f"update {update:5d} ({time.time() - start:.0f}s): final-step MSE {loss.item():.3f}, "
                  f"variance of the count {variance:.3f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
