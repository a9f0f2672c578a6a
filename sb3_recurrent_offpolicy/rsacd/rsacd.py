"""Recurrent SAC-Discrete: SAC for Discrete actions (Christodoulou 2019) with recurrent actor and critic."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_recurrent_offpolicy.common.type_aliases import SequenceBatch
from sb3_recurrent_offpolicy.common.utils import critic_loss, masked_mean, polyak_update
from sb3_recurrent_offpolicy.rsac.rsac import RecurrentSAC
from sb3_recurrent_offpolicy.rsacd.policies import POLICY_ALIASES, RecurrentSACDPolicy


def soft_value(pi: th.Tensor, log_pi: th.Tensor, q: th.Tensor, ent_coef: th.Tensor) -> th.Tensor:
    """``V = sum_a pi(a) [Q(a) - alpha log pi(a)]`` over the last (action) dimension."""
    return (pi * (q - ent_coef * log_pi)).sum(dim=-1)


def actor_loss_discrete(pi: th.Tensor, log_pi: th.Tensor, q: th.Tensor, ent_coef: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``masked_mean(sum_a pi(a|h_t) [alpha log pi(a|h_t) - Q(h_t, a)])``: minus the soft value."""
    return masked_mean(-soft_value(pi, log_pi, q, ent_coef), mask)


class RecurrentSACD(RecurrentSAC):
    """Recurrent SAC-Discrete (Ni et al. 2022): softmax policy, one Q value per action, expectation-form losses.

    Every loss takes the expectation over actions under ``pi(.|h_t)`` instead of sampling:
    ``V'(h_{t+1}) = sum_a pi(a|h_{t+1}) [min_i Q'_i(h'_{t+1}, a) - alpha log pi(a|h_{t+1})]``.

    :param ent_coef: a fixed entropy coefficient (the paper used 0.1 on the credit-assignment
        tasks, where it worked far better than tuning) or ``"auto"`` / ``"auto_<init>"``
    :param target_entropy: target entropy of the learned coefficient; ``"auto"`` means
        ``target_entropy_ratio * log |A|``
    :param target_entropy_ratio: fraction of the maximum entropy ``log |A|`` targeted by ``"auto"``
    :param td_lambda: lambda of the critic targets, 0 (the paper's one-step target) to 1 (the return
        to the window's end); see :func:`~sb3_recurrent_offpolicy.common.utils.lambda_returns`
    The other parameters are :class:`RecurrentSAC`'s (``action_noise`` does not apply).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = POLICY_ALIASES  # type: ignore[assignment]
    policy: RecurrentSACDPolicy  # type: ignore[assignment]
    action_space_type = spaces.Discrete

    def __init__(
        self,
        policy: str | type[RecurrentSACDPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 1000,
        batch_size: int = 32,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        context_length: int = 64,
        ent_coef: str | float = "auto",
        target_entropy: str | float = "auto",
        target_entropy_ratio: float = 0.98,
        target_update_interval: int = 1,
        max_grad_norm: float | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
        td_lambda: float = 0.0,
        burn_in: int = 0,
    ) -> None:
        self.target_entropy_ratio = target_entropy_ratio
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            context_length=context_length,
            ent_coef=ent_coef,
            target_entropy=target_entropy,
            target_update_interval=target_update_interval,
            max_grad_norm=max_grad_norm,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=_init_setup_model,
            td_lambda=td_lambda,
            burn_in=burn_in,
        )

    def _setup_model(self) -> None:
        if self.target_entropy == "auto":
            self.target_entropy = self.target_entropy_ratio * float(np.log(self.action_space.n))  # type: ignore[attr-defined]
        super()._setup_model()

    def _update(self, batch: SequenceBatch, logs: dict[str, list[float]]) -> None:
        obs, prev_actions, mask = batch.observations, batch.prev_actions, batch.mask  # o_0..o_T, one-hot a_{-1}..a_{T-1}
        obs_t, prev_actions_t = obs[:, :-1], prev_actions[:, :-1]

        # one actor pass over the T + 1 steps: pi(.|h_t) for the actor loss (t < T) and the target (t > 0)
        log_pi = self.actor.log_probs(self.actor.memory(obs, prev_actions), obs)  # (B, T + 1, |A|)
        pi = log_pi.exp()
        entropy = -(pi * log_pi).sum(dim=-1)  # H(pi(.|h_t)), (B, T + 1)
        logs["entropy"].append(masked_mean(entropy[:, :-1].detach(), mask).item())
        ent_coef = self._entropy_coef(entropy[:, :-1], mask, logs)

        with th.no_grad():
            # y_t = r_t + gamma * (1 - terminated_t) * V'(h_{t+1})  (lambda-return if td_lambda > 0),
            # V'(h_{t+1}) = sum_a pi(a|h_{t+1}) [min_i Q'_i(h'_{t+1}, a) - alpha log pi(a|h_{t+1})]
            #             = E_pi[min_i Q'_i(h'_{t+1}, .)] + alpha H(pi(.|h_{t+1}))
            target_memory = self.critic_target.memory(obs, prev_actions)[:, 1:]
            next_q = th.stack(self.critic_target.q_values(target_memory, obs[:, 1:])).min(dim=0).values
            target_q = self._critic_targets(batch, (pi[:, 1:] * next_q).sum(dim=-1), next_bonus=ent_coef * entropy[:, 1:])

        critic_memory = self.critic.memory(obs_t, prev_actions_t)
        q_values = [q.gather(-1, batch.actions.unsqueeze(-1)).squeeze(-1) for q in self.critic.q_values(critic_memory, obs_t)]
        self._gradient_step("critic", self.critic, 0.5 * critic_loss(q_values, target_q, mask), logs)
        logs["q_values"].append(masked_mean(q_values[0].detach(), mask).item())

        if self.policy.shared_encoder:  # the critic step changed the shared encoder: run it again
            log_pi = self.actor.log_probs(self.actor.memory(obs, prev_actions), obs)
            pi = log_pi.exp()
        # the expectation over actions needs no gradient through Q: the critic's RNN outputs are reused
        with th.no_grad():
            q_pi = th.stack(self.critic.q_values(critic_memory.detach(), obs_t)).min(dim=0).values
        self._gradient_step("actor", self.actor, actor_loss_discrete(pi[:, :-1], log_pi[:, :-1], q_pi, ent_coef, mask), logs)

        if self._n_updates % self.target_update_interval == 0:
            polyak_update(self._critic_params, self._critic_target_params, self.tau)
