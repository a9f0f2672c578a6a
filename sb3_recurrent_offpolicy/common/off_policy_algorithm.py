"""Base class of the recurrent off-policy algorithms: SB3's off-policy loop with a recurrent rollout state."""

from __future__ import annotations

import io
import pathlib
from typing import Any, TypeVar

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.preprocessing import is_image_space, is_image_space_channels_first
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.vec_env import VecEnv, VecTransposeImage

from sb3_recurrent_offpolicy.common.buffers import SequenceReplayBuffer, check_context_length
from sb3_recurrent_offpolicy.common.history import DEFAULT_HISTORY_INPUTS, HistoryInputs, HistoryWrapper, history_columns_of
from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy, check_spaces
from sb3_recurrent_offpolicy.common.recurrent import RecurrentNetwork
from sb3_recurrent_offpolicy.common.type_aliases import PolicyState, SequenceBatch
from sb3_recurrent_offpolicy.common.utils import lambda_returns, optimizer_step

SelfRecurrentOffPolicyAlgorithm = TypeVar("SelfRecurrentOffPolicyAlgorithm", bound="RecurrentOffPolicyAlgorithm")


def _history_of(policy_kwargs: dict[str, Any] | None) -> HistoryInputs:
    return HistoryInputs.parse((policy_kwargs or {}).get("history_inputs", DEFAULT_HISTORY_INPUTS))


def _wrapper_fix(history: HistoryInputs) -> str:
    return (
        f"build it from environments wrapped with HistoryWrapper(env, history_inputs={history.spec!r}), e.g. "
        f"make_vec_env(env_id, n_envs, wrapper_class=HistoryWrapper, wrapper_kwargs=dict(history_inputs={history.spec!r})), "
        "or pass a single gymnasium env (the algorithm wraps it)"
    )


def env_history_columns(env: GymEnv) -> str:
    """The columns a HistoryWrapper inside ``env`` (a gymnasium env or a VecEnv) appends; ``""`` without one."""
    if not isinstance(env, VecEnv):
        return history_columns_of(env) or ""
    wrapped = env.env_is_wrapped(HistoryWrapper)
    if any(wrapped) != all(wrapped):
        raise ValueError("Only some environments of the VecEnv are wrapped with HistoryWrapper: wrap all of them.")
    return env.get_attr("history_columns", [0])[0] if all(wrapped) else ""


def prepare_env(env: GymEnv | str, history: HistoryInputs, layout: str | None = None) -> tuple[GymEnv, str]:
    """Make ``env`` give the observations the history inputs read; return it with its appended columns.

    A gymnasium env (or an env id) without a :class:`HistoryWrapper` gets one when the inputs need
    the previous reward or done bit (with the columns ``layout`` if given: a loaded model's). A VecEnv
    cannot be wrapped from outside, so it must already contain one. An env may carry more columns
    than the inputs read; with ``layout`` given it must carry exactly those.
    """
    if isinstance(env, str):
        env = gym.make(env)
    found = env_history_columns(env)
    if not isinstance(env, VecEnv) and history_columns_of(env) is None and (layout or history.env_columns):
        env = HistoryWrapper(env, "o" + (history.env_columns if layout is None else layout))
        found = env_history_columns(env)
    missing = set(history.env_columns) - set(found)
    if missing or (layout is not None and found != layout):
        need = history.env_columns if layout is None else layout
        raise ValueError(
            f"history_inputs={history.spec!r} needs the observation columns {need!r} appended by HistoryWrapper, but the "
            f"env's observations carry {found!r}: "
            + (_wrapper_fix(history) if isinstance(env, VecEnv) else f"wrap it with HistoryWrapper(env, {('o' + need)!r}).")
        )
    return env, found


def model_space(space: spaces.Space) -> spaces.Space:
    """The space a model sees for an env's ``space``: channels-last images are transposed, as SB3 does."""
    if is_image_space(space) and not is_image_space_channels_first(space):  # type: ignore[arg-type]
        return VecTransposeImage.transpose_space(space)  # type: ignore[arg-type]
    return space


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
    not saved. Subclasses implement :meth:`train`.

    :param context_length: training window length in steps, or ``-1`` for whole episodes
    :param max_grad_norm: clip each network's gradient norm to this value (``None``: no clipping)
    :param _init_setup_model: False when ``load`` builds the model (its env is prepared there)
    :param td_lambda: lambda of the critic targets (:func:`lambda_returns`): 0 is the one-step
        target of the paper, larger values carry rewards back faster over long delays
    The other parameters are SB3's (see :class:`~stable_baselines3.common.off_policy_algorithm.OffPolicyAlgorithm`).
    """

    policy: RecurrentOffPolicyPolicy
    replay_buffer: SequenceReplayBuffer
    #: the action space the algorithm acts in
    action_space_type: type[spaces.Space] = spaces.Box

    def __init__(
        self,
        policy: str | type[RecurrentOffPolicyPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule,
        buffer_size: int,
        learning_starts: int,
        batch_size: int,
        tau: float,
        gamma: float,
        train_freq: int | tuple[int, str],
        gradient_steps: int,
        action_noise: ActionNoise | None,
        replay_buffer_class: type[ReplayBuffer] | None,
        replay_buffer_kwargs: dict[str, Any] | None,
        context_length: int,
        max_grad_norm: float | None,
        policy_kwargs: dict[str, Any] | None,
        stats_window_size: int,
        tensorboard_log: str | None,
        verbose: int,
        device: th.device | str,
        seed: int | None,
        _init_setup_model: bool,
        td_lambda: float = 0.0,
    ) -> None:
        self.context_length = check_context_length(context_length)
        if not 0.0 <= td_lambda <= 1.0:
            raise ValueError(f"td_lambda={td_lambda} is invalid: use a value in [0, 1] (0: one-step targets)")
        self.td_lambda = float(td_lambda)
        self.max_grad_norm = max_grad_norm
        self._rollout_state: PolicyState | None = None
        history = _history_of(policy_kwargs)
        if env is not None and _init_setup_model:  # load() prepares its env from the saved history inputs
            env, columns = prepare_env(env, history)
            check_spaces(type(self).__name__, env.observation_space, env.action_space, columns, self.action_space_type)
            policy_kwargs = {**(policy_kwargs or {}), "history_columns": columns}
        super().__init__(
            policy,
            env,  # type: ignore[arg-type]
            learning_rate,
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
        return _history_of(self.policy_kwargs).spec

    def _history_columns(self) -> str:
        return self.policy_kwargs.get("history_columns", _history_of(self.policy_kwargs).env_columns)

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
        return prepare_env(env, _history_of(self.policy_kwargs), self._history_columns())[0]

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        super().set_env(self.wrap_history(env), force_reset=force_reset)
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
            history = _history_of(data.get("policy_kwargs"))
            env, _ = prepare_env(env, history, data["policy_kwargs"].get("history_columns", history.env_columns))
            for name in ("observation_space", "action_space"):
                if model_space(getattr(env, name)) != data[name]:
                    raise ValueError(
                        f"Cannot load this {cls.__name__} onto the given env: its {name} {getattr(env, name)} differs "
                        f"from the model's {data[name]}. Pass the env the model was trained on (with history_inputs="
                        f"{history.spec!r}), or load without env to only predict."
                    )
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
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if env_resets:
            self._rollout_state = None
        return result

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
        action, state = self.predict(
            self._last_obs,  # type: ignore[arg-type]
            state=self._rollout_state,
            episode_start=self._last_episode_starts,
            deterministic=False,
        )
        box = isinstance(self.action_space, spaces.Box)
        if self.num_timesteps < learning_starts:
            action = np.array([self.action_space.sample() for _ in range(n_envs)])
            buffer_action = self.policy.scale_action(action) if box else action
        else:  # the buffer stores Box actions in [-1, 1]: the policy's is the state's last entry
            buffer_action = state[-1] if box else action
        if box and action_noise is not None:
            buffer_action = np.clip(buffer_action + action_noise(), -1, 1)
        # the next step's "previous action" is the action taken, as the replay buffer stores it
        self._rollout_state = (*state[:-1], self.policy.action_vector(buffer_action))
        return self.policy.to_env_action(buffer_action), buffer_action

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

    def _gradient_step(self, network: RecurrentNetwork, loss: th.Tensor) -> float:
        """One optimiser step of ``network`` on ``loss``; returns its encoder's gradient norm (before clipping)."""
        return optimizer_step(network.optimizer, loss, network.parameters(), self.max_grad_norm, network.encoder)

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
        return self.replay_buffer.sample(batch_size, env=self._vec_normalize_env, context_length=self.context_length)
