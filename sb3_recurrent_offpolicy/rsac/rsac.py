"""Recurrent SAC: Soft Actor-Critic with recurrent actor and critic, trained on windows of episodes."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_recurrent_offpolicy.common.off_policy_algorithm import RecurrentOffPolicyAlgorithm
from sb3_recurrent_offpolicy.common.type_aliases import SequenceBatch
from sb3_recurrent_offpolicy.common.utils import critic_loss, frozen, masked_mean, polyak_update
from sb3_recurrent_offpolicy.rsac.policies import POLICY_ALIASES, RecurrentSACPolicy


def actor_loss(log_prob: th.Tensor, q_pi: th.Tensor, ent_coef: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``masked_mean(alpha log pi(a_t|h_t) - min_i Q_i(h_t, a_t))``, ``a_t ~ pi(.|h_t)`` reparameterised."""
    return masked_mean(ent_coef * log_prob - q_pi, mask)


def entropy_coef_loss(log_ent_coef: th.Tensor, entropy: th.Tensor, target_entropy: float, mask: th.Tensor) -> th.Tensor:
    """``masked_mean(log_alpha * (H(pi(.|h_t)) - target_entropy))``: alpha grows while the entropy is below target.

    ``entropy`` is the policy's entropy at ``h_t`` (SAC: the estimate ``-log pi(a_t|h_t)``; SAC-Discrete: exact).
    """
    return masked_mean(log_ent_coef * (entropy - target_entropy).detach(), mask)


class RecurrentSAC(RecurrentOffPolicyAlgorithm):
    """Recurrent Soft Actor-Critic (Ni et al. 2022) with automatic or fixed entropy coefficient.

    Each update samples ``batch_size`` windows of ``context_length`` steps; the actor runs its RNN
    once over the ``T + 1`` observations, which gives both the actions of the actor loss and the
    next actions of the target.

    :param policy: ``"MlpLstmPolicy"``, ``"MlpGruPolicy"``, ``"CnnLstmPolicy"`` / ``"CnnGruPolicy"`` (image
        observations) or a policy class
    :param env: the environment (a gymnasium env, an env id or a VecEnv)
    :param learning_rate: learning rate of all optimisers (a number or a schedule)
    :param buffer_size: replay buffer size in slots (transitions plus one per episode)
    :param learning_starts: random-action steps before learning starts
    :param batch_size: number of windows per update
    :param tau: Polyak coefficient of the target critic
    :param gamma: discount factor
    :param train_freq: update the model every ``train_freq`` steps (or ``(n, "episode")``)
    :param gradient_steps: gradient steps per rollout (-1: as many as environment steps)
    :param action_noise: optional extra exploration noise (SAC explores by sampling)
    :param replay_buffer_class: a :class:`SequenceReplayBuffer` subclass (default: that class)
    :param replay_buffer_kwargs: extra keyword arguments of the replay buffer
    :param context_length: training window length, or ``-1`` for whole episodes
    :param ent_coef: entropy coefficient: a number, ``"auto"`` (learned, starting at 1, as in the
        paper) or ``"auto_0.1"`` (learned, starting at 0.1)
    :param target_entropy: target entropy of the learned coefficient (``"auto"``: ``-dim(A)``)
    :param target_update_interval: target critic update every this many gradient steps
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
    policy: RecurrentSACPolicy

    def __init__(
        self,
        policy: str | type[RecurrentSACPolicy],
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
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        context_length: int = 64,
        ent_coef: str | float = "auto",
        target_entropy: str | float = "auto",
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
        self.ent_coef = ent_coef
        self.target_entropy = target_entropy
        self.target_update_interval = target_update_interval
        self.ent_coef_optimizer: th.optim.Adam | None = None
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
        if self.target_entropy == "auto":
            self.target_entropy = float(-np.prod(self.action_space.shape).astype(np.float32))  # type: ignore[arg-type]
        else:
            self.target_entropy = float(self.target_entropy)
        if isinstance(self.ent_coef, str):
            if not self.ent_coef.startswith("auto"):
                raise ValueError(
                    f"ent_coef={self.ent_coef!r} is invalid: use a positive number, 'auto' or 'auto_<initial value>'"
                )
            init_value = float(self.ent_coef.split("_")[1]) if "_" in self.ent_coef else 1.0
            if init_value <= 0:
                raise ValueError(f"The initial entropy coefficient must be positive, got {init_value}")
            self.log_ent_coef = th.log(th.ones(1, device=self.device) * init_value).requires_grad_(True)
            self.ent_coef_optimizer = th.optim.Adam([self.log_ent_coef], lr=self.lr_schedule(1))
        else:
            self.ent_coef_tensor = th.tensor(float(self.ent_coef), device=self.device)

    def _create_aliases(self) -> None:
        self.actor = self.policy.actor
        self.critic, self.critic_target = self.policy.critic, self.policy.critic_target
        self._critic_params, self._critic_target_params = list(self.critic.parameters()), list(self.critic_target.parameters())

    def _optimizers(self) -> list[th.optim.Optimizer]:
        learned_ent_coef = [] if self.ent_coef_optimizer is None else [self.ent_coef_optimizer]
        return [*super()._optimizers(), *learned_ent_coef]

    def _entropy_coef(self, entropy: th.Tensor, mask: th.Tensor, logs: dict[str, list[float]]) -> th.Tensor:
        """The entropy coefficient ``alpha`` of this update: the fixed one, or the learned one before its own step.

        :param entropy: ``(B, T)`` the policy's entropy at ``h_t`` (an estimate for SAC), for the learned one's loss
        """
        if self.ent_coef_optimizer is None:
            ent_coef = self.ent_coef_tensor
        else:
            ent_coef = th.exp(self.log_ent_coef.detach())
            loss = entropy_coef_loss(self.log_ent_coef, entropy, self.target_entropy, mask)  # type: ignore[arg-type]
            self.ent_coef_optimizer.zero_grad()
            loss.backward()
            logs["ent_coef_loss"].append(self._check_loss("ent_coef_loss", loss.item()))
            self.ent_coef_optimizer.step()
        logs["ent_coef"].append(ent_coef.item())
        return ent_coef

    def _update(self, batch: SequenceBatch, logs: dict[str, list[float]]) -> None:
        obs, prev_actions, mask = batch.observations, batch.prev_actions, batch.mask  # o_0..o_T, a_{-1}..a_{T-1}
        obs_t, prev_actions_t = obs[:, :-1], prev_actions[:, :-1]  # the T steps that have a transition

        # one actor pass over the T + 1 steps: a_t ~ pi(.|h_t) for the actor loss (t < T) and the target (t > 0)
        actions_pi, log_prob = self.actor.act_with_log_prob(self.actor.memory(obs, prev_actions), obs)
        ent_coef = self._entropy_coef(-log_prob[:, :-1], mask, logs)  # -log pi(a_t|h_t): a one-sample entropy estimate

        with th.no_grad():
            # y_t = r_t + gamma * (1 - terminated_t) * (min_i Q'_i(h'_{t+1}, a_{t+1}) - alpha * log pi(a_{t+1}|h_{t+1}))
            # (lambda-return if td_lambda > 0)
            target_memory = self.critic_target.memory(obs, prev_actions)[:, 1:]
            next_q = th.stack(self.critic_target.q_values(target_memory, obs[:, 1:], actions_pi[:, 1:])).min(dim=0).values
            target_q = self._critic_targets(batch, next_q, next_bonus=-ent_coef * log_prob[:, 1:])

        critic_memory = self.critic.memory(obs_t, prev_actions_t)
        q_values = self.critic.q_values(critic_memory, obs_t, batch.actions)
        self._gradient_step("critic", self.critic, 0.5 * critic_loss(q_values, target_q, mask), logs)
        logs["q_values"].append(masked_mean(q_values[0].detach(), mask).item())

        if self.policy.shared_encoder:  # the critic step changed the shared encoder: run it again
            actions_pi, log_prob = self.actor.act_with_log_prob(self.actor.memory(obs, prev_actions), obs)
        # the critic's RNN outputs are reused: the actor loss does not train the critic's encoder
        with frozen(self.critic.head_parameters()):
            q_pi = th.stack(self.critic.q_values(critic_memory.detach(), obs_t, actions_pi[:, :-1])).min(dim=0).values
            self._gradient_step("actor", self.actor, actor_loss(log_prob[:, :-1], q_pi, ent_coef, mask), logs)

        if self._n_updates % self.target_update_interval == 0:
            polyak_update(self._critic_params, self._critic_target_params, self.tau)

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        if self.ent_coef_optimizer is not None:
            return ["policy", "actor.optimizer", "critic.optimizer", "ent_coef_optimizer"], ["log_ent_coef"]
        return ["policy", "actor.optimizer", "critic.optimizer"], ["ent_coef_tensor"]
