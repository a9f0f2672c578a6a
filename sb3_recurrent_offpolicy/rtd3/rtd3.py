"""Recurrent TD3: TD3 with recurrent actor and critic, trained on windows of episodes."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from torch import nn

from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm
from sb3_recurrent_offpolicy.common.type_aliases import SequenceBatch
from sb3_recurrent_offpolicy.common.utils import critic_loss, frozen, masked_mean, polyak_update
from sb3_recurrent_offpolicy.rtd3.policies import POLICY_ALIASES, RecurrentTD3Policy


def actor_loss(q_pi: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``-masked_mean(Q_1(h_t, mu(h_t)))``."""
    return -masked_mean(q_pi, mask)


class RecurrentTD3(RecurrentOffPolicyAlgorithm):
    """Recurrent Twin Delayed DDPG (Ni et al. 2022, "Recurrent Model-Free RL Can Be a Strong Baseline for Many POMDPs").

    Each update samples ``batch_size`` windows of ``context_length`` steps and runs every RNN once
    over the window. Defaults follow the paper (no policy delay, exploration noise 0.1).

    :param policy: ``"MlpLstmPolicy"``, ``"MlpGruPolicy"``, ``"CnnLstmPolicy"`` / ``"CnnGruPolicy"`` (image
        observations) or a policy class
    :param env: the environment (a gymnasium env, an env id or a VecEnv)
    :param learning_rate: learning rate of both optimisers (a number or a schedule)
    :param buffer_size: replay buffer size in slots (transitions plus one per episode)
    :param learning_starts: random-action steps before learning starts
    :param batch_size: number of windows per update
    :param tau: Polyak coefficient of the target networks
    :param gamma: discount factor
    :param train_freq: update the model every ``train_freq`` steps (or ``(n, "episode")``)
    :param gradient_steps: gradient steps per rollout (-1: as many as environment steps)
    :param action_noise: exploration noise; ``None`` means Gaussian noise of std ``exploration_noise``
    :param exploration_noise: std of the default Gaussian exploration noise (0 for none)
    :param replay_buffer_class: a :class:`SequenceReplayBuffer` subclass (default: that class)
    :param replay_buffer_kwargs: extra keyword arguments of the replay buffer
    :param context_length: training window length, or ``-1`` for whole episodes
    :param policy_delay: actor and target updates every ``policy_delay`` critic updates (SB3's
        TD3 uses 2, the paper's reference 1)
    :param target_policy_noise: std of the target policy smoothing noise
    :param target_noise_clip: clip of the target policy smoothing noise
    :param max_grad_norm: gradient norm clipping of each network (``None``: none, as in the paper)
    :param stats_window_size: episodes averaged in the rollout logs
    :param tensorboard_log: tensorboard log folder
    :param policy_kwargs: policy keyword arguments (``rnn_type``, ``history_inputs``, ``net_arch``,
        ``rnn_hidden_size``, ...; see :class:`RecurrentOffPolicyPolicy`)
    :param verbose: 0 silent, 1 info, 2 debug
    :param seed: random seed
    :param device: torch device
    :param _init_setup_model: build the networks at construction (False when loading)
    :param td_lambda: lambda of the critic targets: 0 (the paper's one-step target) to 1 (the
        return to the window's end); see :func:`~sb3_recurrent_offpolicy.common.utils.lambda_returns`
    :param burn_in: steps before each training window that only warm up the RNN state (R2D2's
        burn-in; 0, the paper's choice, starts every window from a zero state)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = POLICY_ALIASES  # type: ignore[assignment]
    policy: RecurrentTD3Policy

    def __init__(
        self,
        policy: str | type[RecurrentTD3Policy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 3e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 1000,
        batch_size: int = 64,
        tau: float = 0.005,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        exploration_noise: float = 0.1,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        context_length: int = 64,
        policy_delay: int = 1,
        target_policy_noise: float = 0.2,
        target_noise_clip: float = 0.5,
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
        self.exploration_noise = exploration_noise
        self.policy_delay = policy_delay
        self.target_policy_noise = target_policy_noise
        self.target_noise_clip = target_noise_clip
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
            action_noise=action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            context_length=context_length,
            max_grad_norm=max_grad_norm,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            _init_setup_model=_init_setup_model,
            td_lambda=td_lambda,
            burn_in=burn_in,
        )

    def _setup_model(self) -> None:
        super()._setup_model()
        if self.action_noise is None and self.exploration_noise > 0:
            n_actions = self.action_space.shape[-1]  # type: ignore[index]
            self.action_noise = NormalActionNoise(np.zeros(n_actions), self.exploration_noise * np.ones(n_actions))

    def _create_aliases(self) -> None:
        self.actor, self.actor_target = self.policy.actor, self.policy.actor_target
        self.critic, self.critic_target = self.policy.critic, self.policy.critic_target
        # through a ModuleList, a shared encoder is listed (and averaged) once
        self._online_params = list(nn.ModuleList([self.actor, self.critic]).parameters())
        self._target_params = list(nn.ModuleList([self.actor_target, self.critic_target]).parameters())

    def _update(self, batch: SequenceBatch, logs: dict[str, list[float]]) -> None:
        obs, prev_actions, mask = batch.observations, batch.prev_actions, batch.mask  # o_0..o_T, a_{-1}..a_{T-1}
        obs_t, prev_actions_t = obs[:, :-1], prev_actions[:, :-1]  # the T steps that have a transition
        # y_t = r_t + gamma * (1 - terminated_t) * min_i Q'_i(h'_{t+1}, a'_{t+1})  (lambda-return if td_lambda > 0)
        with th.no_grad():
            target_q = self._critic_targets(batch, self._next_q(obs, prev_actions))

        critic_memory = self.critic.memory(obs_t, prev_actions_t)
        q_values = self.critic.q_values(critic_memory, obs_t, batch.actions)
        self._gradient_step("critic", self.critic, critic_loss(q_values, target_q, mask), logs)
        logs["q_values"].append(masked_mean(q_values[0].detach(), mask).item())

        if self._n_updates % self.policy_delay == 0:
            # the critic's RNN outputs are reused: the actor loss does not train the critic's encoder
            with frozen(self.critic.head_parameters()):
                q_pi = self.critic.q1(critic_memory.detach(), obs_t, self.actor(obs_t, prev_actions_t))
                self._gradient_step("actor", self.actor, actor_loss(q_pi, mask), logs)
            polyak_update(self._online_params, self._target_params, self.tau)

    def _next_q(self, obs: th.Tensor, prev_actions: th.Tensor) -> th.Tensor:
        """``min_i Q'_i(h'_{t+1}, a'_{t+1})`` of the smoothed target action, for ``t = 0 .. T-1``.

        ``a'_{t+1} = clip(mu'(h'_{t+1}) + clip(eps, -c, c), -1, 1)``, ``eps ~ N(0, s^2)``, with ``s`` the
        ``target_policy_noise`` and ``c`` the ``target_noise_clip``.
        """
        next_actions = self.actor_target.act(self.actor_target.memory(obs, prev_actions)[:, 1:], obs[:, 1:])
        noise = (th.randn_like(next_actions) * self.target_policy_noise).clamp(-self.target_noise_clip, self.target_noise_clip)
        next_actions = (next_actions + noise).clamp(-1.0, 1.0)
        target_memory = self.critic_target.memory(obs, prev_actions)[:, 1:]
        return th.stack(self.critic_target.q_values(target_memory, obs[:, 1:], next_actions)).min(dim=0).values

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "actor.optimizer", "critic.optimizer"], []
