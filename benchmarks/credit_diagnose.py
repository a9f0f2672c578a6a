"""Diagnose RecurrentSACD learning Delayed-Catch: probes of the critic and the policy during one run.

Trains RecurrentSACD (``learning.CREDIT``, overridden by ``--rsacd-kwargs``) on ``DelayedCatch-v0``
and, every ``--every`` env steps, prints:

- the final-step critic error: ``Q_1(h_T, a_T)`` against the episode's reward (the number of
  catches, known only from the memory of the earlier runs), mean squared over 64 sampled
  episodes, next to the variance of that count (what a critic without memory would score);
- decisive-step accuracy: on 20 random-action episodes, at each step whose action decides a catch
  (the fruit on row 5, the paddle within one column), how often ``argmax_a min_i Q_i(h_t, a)`` is
  the catching move (a random critic: about 1/3);
- the greedy return: mean catches of 20 deterministic episodes.

usage: python benchmarks/credit_diagnose.py --steps 60000 --every 4000 \
           --rsacd-kwargs '{"ent_coef": 0.03, "tau": 0.01, "train_freq": 4}'
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np
import torch as th
from credit_count_probe import taken_action_q
from learning import CREDIT, CREDIT_POLICY
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor

import zoo_envs  # noqa: F401  (registers the env ids)
from sb3_recurrent_offpolicy.common.utils import masked_mean
from sb3_recurrent_offpolicy.rsacd import RecurrentSACD
from zoo_envs.credit import DelayedCatchEnv

#: the fruit's row when the next action decides the catch (it lands on the bottom row after it)
DECIDING_ROW = DelayedCatchEnv.SIZE - 2


def play(model: RecurrentSACD, env: DelayedCatchEnv, seed: int, random_actions: bool) -> tuple[list, list, list, int]:
    """One episode: its observations, actions, (fruit, paddle column) before each step, and the catches."""
    obs, _ = env.reset(seed=seed)
    rng, state, observations, actions, layout = np.random.default_rng(seed), None, [], [], []
    for t in range(env.episode_steps):
        if random_actions:
            action = int(rng.integers(3))
        else:
            predicted, state = model.predict(obs, state=state, episode_start=np.array([t == 0]), deterministic=True)
            action = int(predicted)
        layout.append((env.fruit, env.paddle_col))
        observations.append(obs)
        actions.append(action)
        obs, *_ = env.step(action)
    return observations, actions, layout, env.catches


def q_table(model: RecurrentSACD, observations: list, actions: list) -> th.Tensor:
    """``min_i Q_i(h_t, .)`` along one episode, ``(T, |A|)``, from one pass of the critic."""
    obs = th.as_tensor(np.stack(observations).transpose(0, 3, 1, 2)[None], dtype=th.float32)  # channels first
    prev_actions = th.zeros(1, len(actions), 3)
    prev_actions[0, 1:] = th.eye(3)[th.as_tensor(actions[:-1])]
    return th.stack(model.critic.q_values(model.critic.memory(obs, prev_actions), obs)).min(dim=0).values[0]


class Probes(BaseCallback):
    """Print the three probes every ``every`` env steps."""

    def __init__(self, env: DelayedCatchEnv, every: int) -> None:
        super().__init__()
        self.env, self.every, self.start = env, every, time.time()

    def _on_step(self) -> bool:
        model = self.model
        if model.num_timesteps % self.every or model.num_timesteps <= model.learning_starts:
            return True
        with th.no_grad():
            batch = model._sample_batch(64)
            q = taken_action_q(model, batch)
            last = batch.terminated * batch.mask
            error = masked_mean((q - batch.rewards) ** 2, last).item()
            variance = batch.rewards[last.bool()].var().item()
            right = []
            for episode in range(20):
                observations, actions, layout, _ = play(model, self.env, 5000 + episode, random_actions=True)
                table = q_table(model, observations, actions)
                for t, (fruit, paddle) in enumerate(layout):
                    if fruit is not None and fruit[0] == DECIDING_ROW and abs(fruit[1] - paddle) <= 1:
                        right.append(int(table[t].argmax()) == 1 + np.sign(fruit[1] - paddle))
        greedy = np.mean([play(model, self.env, 7000 + episode, random_actions=False)[3] for episode in range(20)])
        print(
            f"{model.num_timesteps} env steps ({time.time() - self.start:.0f} s): final-step critic MSE {error:.3f} "
            f"(count variance {variance:.3f}), decisive-step argmax right {np.mean(right):.2f}, greedy return {greedy:.2f}",
            flush=True,
        )
        return True


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=60_000)
    parser.add_argument("--every", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rsacd-kwargs", type=json.loads, default={}, help="JSON dict overriding learning.CREDIT")
    args = parser.parse_args()
    th.set_num_threads(1)
    env = Monitor(gym.make("DelayedCatch-v0", runs=args.runs))
    model = RecurrentSACD(CREDIT_POLICY, env, seed=args.seed, **{**CREDIT, **args.rsacd_kwargs})
    model.learn(args.steps, callback=Probes(DelayedCatchEnv(runs=args.runs), args.every))


if __name__ == "__main__":
    main()
