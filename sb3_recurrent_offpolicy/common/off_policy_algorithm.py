"""Base class of the recurrent off-policy algorithms: SB3's off-policy loop with a recurrent rollout state."""

from __future__ import annotations

import io
import math
import pathlib
import warnings
from collections import defaultdict
from typing import Any, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule

from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer, check_burn_in, check_context_length
from sb3_recurrent_offpolicy.common.history import history_of, model_space, wrap_for_history
from sb3_recurrent_offpolicy.common.memory import release_free_heap
from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy, check_spaces
from sb3_recurrent_offpolicy.common.recurrent import RecurrentNetwork
from sb3_recurrent_offpolicy.common.type_aliases import PolicyState, RNNHidden, SequenceBatch
from sb3_recurrent_offpolicy.common.utils import NonFiniteLossError, check_td_lambda, lambda_returns, optimizer_step

SelfRecurrentOffPolicyAlgorithm = TypeVar("SelfRecurrentOffPolicyAlgorithm", bound="RecurrentOffPolicyAlgorithm")


def check_env_spaces(env: GymEnv, model: dict[str, Any], history_inputs: str, doing: str, other_fix: str = "") -> None:
    """Raise a ValueError that names the fix where ``env``'s spaces (as the model sees them) are not the model's.

    :param model: the model's ``observation_space`` and ``action_space``
    :param doing: what cannot be done, e.g. ``"load this RecurrentSAC onto the given env"``
    :param other_fix: the alternative to passing the right env, if any (``"or load without env to only predict"``)
    """
    for name in ("observation_space", "action_space"):
        found = getattr(env, name)
        if model_space(found) != model[name]:
            raise ValueError(
                f"Cannot {doing}: its {name} {found} differs from the model's {model[name]}. Pass the env the model was "
                f"trained on (with history_inputs={history_inputs!r}){', ' + other_fix if other_fix else ''}."
            )


def _iter_callbacks(callback: BaseCallback):
    yield callback
    if isinstance(callback, CallbackList):
        for child in callback.callbacks:
            yield from _iter_callbacks(child)


class RecurrentOffPolicyAlgorithm(OffPolicyAlgorithm):
    """SB3's off-policy algorithm with recurrent policies trained on windows of episodes.

    The rollout hidden state lives here, one per environment: the policy runs at every
    environment step (also during the random warm-up, so the state always holds the real history),
    the state carries the action actually taken, and it is reset where an episode starts. It is
    not saved. Subclasses implement :meth:`_update` (one gradient step), set their own attributes
    before calling this constructor, which builds the model (unless ``_init_setup_model`` is False).

    :param policy: a policy alias of the algorithm (``"MlpLstmPolicy"``, ...) or a policy class
    :param env: the environment (a gymnasium env, an env id or a VecEnv); a gymnasium env is wrapped
        with ``HistoryWrapper`` when the history inputs need it
    :param context_length: training window length in steps, or ``-1`` for whole episodes
    :param max_grad_norm: clip each network's gradient norm to this value (``None``: no clipping)
    :param _init_setup_model: build the networks (False when ``load`` builds the model: its env is prepared there)
    :param td_lambda: lambda of the critic targets (:func:`lambda_returns`): 0 is the one-step
        target of the paper, larger values carry rewards back faster over long delays
    :param burn_in: steps before each training window that only warm up the RNN state (no loss on
        them; 0, the paper's windows, starts each window's RNN from a zero state); each update's RNN
        passes then run over ``context_length + burn_in`` steps
    The other parameters are SB3's (see :class:`~stable_baselines3.common.off_policy_algorithm.OffPolicyAlgorithm`).
    """

    policy: RecurrentOffPolicyPolicy
    replay_buffer: SequenceReplayBuffer
    actor: RecurrentNetwork
    critic: RecurrentNetwork
    #: the action space the algorithm acts in
    action_space_type: type[spaces.Space] = spaces.Box
    #: updates between two returns of the heap's free pages to the OS (:func:`release_free_heap`; 0: never).
    #: Without them a training on a C simulator such as Box2D's grows 1.5 to 2.5 KiB per env step.
    release_heap_every: int = 100

    def __init__(
        self,
        policy: str | type[RecurrentOffPolicyPolicy],
        env: GymEnv | str | None,
        *,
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
        max_grad_norm: float | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        device: th.device | str = "auto",
        seed: int | None = None,
        _init_setup_model: bool = True,
        td_lambda: float = 0.0,
        burn_in: int = 0,
    ) -> None:
        self.context_length = check_context_length(context_length)
        self.burn_in = check_burn_in(burn_in, self.context_length)
        self.td_lambda = check_td_lambda(td_lambda)
        self.max_grad_norm = max_grad_norm
        #: the rollout's RNN state (cell layout) and previous action per environment, as tensors
        self._rollout_state: tuple[RNNHidden, th.Tensor] | None = None
        if env is not None and _init_setup_model:  # load() prepares its env from the saved history inputs
            env, policy_kwargs = self._wrap_new_env(env, policy_kwargs)
        super().__init__(
            policy,
            env,  # type: ignore[arg-type]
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
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            support_multi_env=True,
            sde_support=False,
            supported_action_spaces=(self.action_space_type,),
        )
        if _init_setup_model:
            self._setup_model()

    def _wrap_new_env(self, env: GymEnv | str, policy_kwargs: dict[str, Any] | None) -> tuple[GymEnv, dict[str, Any]]:
        """The constructor's env, wrapped for the history inputs and checked, and the policy kwargs with its columns."""
        env, columns = wrap_for_history(env, history_of(policy_kwargs))
        check_spaces(type(self).__name__, env.observation_space, env.action_space, columns, self.action_space_type)
        return env, {**(policy_kwargs or {}), "history_columns": columns}

    # ------------------------------------------------------------------------------ setup
    def _get_policy_from_name(self, policy_name: str) -> type[BasePolicy]:
        if policy_name not in self.policy_aliases:
            raise ValueError(
                f"Unknown policy {policy_name!r} for {type(self).__name__}: use one of "
                f"{sorted(self.policy_aliases)} or pass a policy class."
            )
        return self.policy_aliases[policy_name]

    @property
    def history_inputs(self) -> str:
        """The history-input string the model's encoders read (``"oa"``, ``"oar"``, ...)."""
        return history_of(self.policy_kwargs).spec

    def _history_columns(self) -> str:
        return self.policy_kwargs.get("history_columns", history_of(self.policy_kwargs).env_columns)

    def _setup_model(self) -> None:
        if self.replay_buffer_class is None:
            self.replay_buffer_class = SequenceReplayBuffer
        if not issubclass(self.replay_buffer_class, SequenceReplayBuffer):
            raise ValueError(
                f"{type(self).__name__} trains on windows of episodes and needs a SequenceReplayBuffer "
                f"(subclass), got {self.replay_buffer_class.__name__}: leave replay_buffer_class unset."
            )
        self.replay_buffer_kwargs = {
            **self.replay_buffer_kwargs,
            "context_length": self.context_length,
            "history_columns": self._history_columns(),
        }
        super()._setup_model()
        self._create_aliases()

    def _create_aliases(self) -> None:
        raise NotImplementedError

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "actor", "critic", "actor_target", "critic_target", "_rollout_state"]

    def wrap_history(self, env: GymEnv | str) -> GymEnv:
        """Return ``env`` ready for this model: wrapped with ``HistoryWrapper`` if its history inputs need it.

        Use it for evaluation environments (``evaluate_policy``, ``EvalCallback``) built by hand.
        """
        return wrap_for_history(env, history_of(self.policy_kwargs), self._history_columns())[0]

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        """SB3's ``set_env``; a gymnasium ``env`` is wrapped for the model's history inputs, other spaces are a clear error."""
        env = self.wrap_history(env)
        model = {"observation_space": self.observation_space, "action_space": self.action_space}
        check_env_spaces(env, model, self.history_inputs, f"set the env of this {type(self).__name__}")
        super().set_env(env, force_reset=force_reset)
        self._rollout_state = None

    @classmethod
    def load(  # type: ignore[override]
        cls: type[SelfRecurrentOffPolicyAlgorithm],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> SelfRecurrentOffPolicyAlgorithm:
        """Load a model; a gymnasium ``env`` given here is wrapped for the model's history inputs."""
        if env is not None:
            data, _, _ = load_from_zip_file(path, device="cpu", custom_objects=custom_objects)
            if isinstance(path, io.BufferedIOBase):
                path.seek(0)
            assert data is not None
            history = history_of(data.get("policy_kwargs"))
            env, _ = wrap_for_history(env, history, data["policy_kwargs"].get("history_columns", history.env_columns))
            doing = f"load this {cls.__name__} onto the given env"
            check_env_spaces(env, data, history.spec, doing, "or load without env to only predict")
        return super().load(path, env, device, custom_objects, print_system_info, force_reset, **kwargs)

    # ------------------------------------------------------------------------------ rollouts
    def _setup_learn(
        self,
        total_timesteps: int,
        callback: Any = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ) -> tuple[int, BaseCallback]:
        env_resets = reset_num_timesteps or self._last_obs is None
        total_timesteps, callback = super()._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        if env_resets:
            self._rollout_state = None
        if total_timesteps <= self.learning_starts:
            warnings.warn(
                f"{type(self).__name__}.learn() ends at {total_timesteps} env steps, which is not more than learning_starts="
                f"{self.learning_starts}: no gradient step will be taken and the model stays untrained. Raise the number of "
                "steps (rl-zoo3: -n / n_timesteps) above learning_starts, or lower learning_starts.",
                UserWarning,
                stacklevel=4,  # the caller of learn()
            )
        return total_timesteps, callback

    def _init_callback(self, callback: Any, progress_bar: bool = False) -> BaseCallback:
        callback = super()._init_callback(callback, progress_bar)
        for child in _iter_callbacks(callback):
            if isinstance(child, EvalCallback) and model_space(child.eval_env.observation_space) != self.observation_space:
                raise ValueError(
                    f"The EvalCallback's eval_env gives observations {child.eval_env.observation_space}, but this model "
                    f"reads {self.observation_space} (history_inputs={self.history_inputs!r}): create the eval env with "
                    "model.wrap_history(env) or with the same wrappers as the training env."
                )
        return callback

    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        assert self._last_obs is not None, "self._last_obs was not set"
        policy = self.policy
        if self._rollout_state is None:
            self._rollout_state = policy.initial_state(n_envs)
        # the rollout state stays in tensors between steps: no conversion, no copy, one RNN cell step
        obs = policy.obs_tensor(self._last_obs)  # type: ignore[arg-type]
        actions, hidden = policy.act(obs, *self._rollout_state, self._last_episode_starts, deterministic=False)
        box = isinstance(self.action_space, spaces.Box)
        if self.num_timesteps < learning_starts:
            action = np.array([self.action_space.sample() for _ in range(n_envs)])
            buffer_action = policy.scale_action(action) if box else action
        else:  # the buffer stores Box actions in [-1, 1], as the actor gives them
            buffer_action = actions.cpu().numpy()
        if box and action_noise is not None:
            buffer_action = np.clip(buffer_action + action_noise(), -1, 1)
        # the next step's "previous action" is the action taken, as the replay buffer stores it
        self._rollout_state = (hidden, policy.action_tensor(buffer_action))
        return policy.to_env_action(buffer_action), buffer_action

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self._last_episode_starts = dones  # the off-policy loop does not track episode starts itself

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray,
        state: PolicyState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, PolicyState]:
        """Action(s) and next recurrent state; see :meth:`RecurrentOffPolicyPolicy.predict`."""
        return self.policy.predict(observation, state, episode_start, deterministic)

    def learn(  # type: ignore[override]
        self: SelfRecurrentOffPolicyAlgorithm,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRecurrentOffPolicyAlgorithm:
        """SB3's ``learn``; the tensorboard run is named after the algorithm unless ``tb_log_name`` is given."""
        tb_log_name = tb_log_name or type(self).__name__
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

    # ------------------------------------------------------------------------------ training
    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """``gradient_steps`` updates (:meth:`_update`), each on ``batch_size`` sampled windows; logs their mean statistics."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self._optimizers())
        logs: dict[str, list[float]] = defaultdict(list)
        for _ in range(gradient_steps):
            self._n_updates += 1
            self._update(self._sample_batch(batch_size), logs)
            if self.release_heap_every and self._n_updates % self.release_heap_every == 0:
                release_free_heap()
        self._record_train_logs(logs)

    def _optimizers(self) -> list[th.optim.Optimizer]:
        """The optimisers whose learning rate follows the schedule."""
        return [self.actor.optimizer, self.critic.optimizer]

    def _update(self, batch: SequenceBatch, logs: dict[str, list[float]]) -> None:
        """One gradient step of the algorithm on ``batch``; appends its statistics to ``logs``."""
        raise NotImplementedError

    def _gradient_step(self, role: str, network: RecurrentNetwork, loss: th.Tensor, logs: dict[str, list[float]]) -> None:
        """One optimiser step of ``network`` on ``loss``, logged as ``{role}_loss`` and ``{role}_rnn_grad_norm``.

        The encoder's gradient norm is the one before clipping. A non-finite loss raises before the step.
        """
        loss_value, norm = optimizer_step(
            network.optimizer,
            loss,
            network.parameters(),
            self.max_grad_norm,
            network.encoder,
            check=lambda value: self._check_loss(f"{role}_loss", value),
        )
        logs[f"{role}_loss"].append(loss_value)
        logs[f"{role}_rnn_grad_norm"].append(norm)

    def _check_loss(self, name: str, value: float) -> float:
        """``value``, or a :class:`NonFiniteLossError` naming the loss and the update if it is NaN or infinite."""
        if not math.isfinite(value):
            raise NonFiniteLossError(
                f"{type(self).__name__}: {name} = {value} at update {self._n_updates} (after {self.num_timesteps} env "
                "steps); that optimiser step was not taken. A NaN or infinite observation or reward reaches the loss "
                "this way: wrap the training env with stable_baselines3.common.vec_env.VecCheckNan(env, "
                "raise_exception=True) to find the step that returns it (or lower the learning rate if the losses diverged)."
            )
        return value

    def _critic_targets(self, batch: SequenceBatch, next_q: th.Tensor, next_bonus: th.Tensor | None = None) -> th.Tensor:
        """``y_t = r_t + gamma (1 - terminated_t) (bonus_{t+1} + Q'_{t+1})``, or its lambda-return if ``td_lambda > 0``.

        :param next_q: ``(B, T)`` target critic value of ``h_{t+1}``, the part a lambda-return replaces
        :param next_bonus: ``(B, T)`` entropy bonus of ``h_{t+1}`` (SAC), kept by every return
        """
        discount = self.gamma * (1.0 - batch.terminated)
        kept = batch.rewards if next_bonus is None else batch.rewards + discount * next_bonus
        return lambda_returns(kept, discount * next_q, batch.mask, self.gamma, self.td_lambda)

    def _record_train_logs(self, logs: dict[str, list[float]]) -> None:
        """Record the mean of each training statistic collected over the gradient steps."""
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in logs.items():
            if values:
                self.logger.record(f"train/{key}", float(np.mean(values)))

    def _sample_batch(self, batch_size: int) -> SequenceBatch:
        return self.replay_buffer.sample(
            batch_size, env=self._vec_normalize_env, context_length=self.context_length, burn_in=self.burn_in
        )
