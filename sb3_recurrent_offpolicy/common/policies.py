"""Base policy of the recurrent off-policy algorithms: networks, optimisers and stateful ``predict``."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.preprocessing import is_image_space, is_image_space_channels_first
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_recurrent_offpolicy.common.history import (
    DEFAULT_HISTORY_INPUTS,
    HistoryInputs,
    check_history_columns,
    observation_shape,
)
from sb3_recurrent_offpolicy.common.recurrent import HistoryEncoder, RecurrentCritic, RecurrentNetwork, check_rnn_type
from sb3_recurrent_offpolicy.common.type_aliases import PolicyState, RNNHidden
from sb3_recurrent_offpolicy.common.utils import one_hot

_ACTION_SPACE_HINTS = {
    spaces.Box: ("a continuous Box", "For discrete actions use RecurrentSACD (SAC-Discrete)."),
    spaces.Discrete: ("a Discrete", "For continuous actions use RecurrentSAC or RecurrentTD3."),
}


def check_spaces(
    algorithm: str,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    history_columns: str,
    action_space_type: type[spaces.Space] = spaces.Box,
) -> None:
    """Raise a clear error for spaces the recurrent off-policy networks do not support."""
    if not isinstance(action_space, action_space_type):
        kind, hint = _ACTION_SPACE_HINTS[action_space_type]
        raise ValueError(f"{algorithm} needs {kind} action space, got {action_space}. {hint}")
    if is_image_space(observation_space):
        observation_shape(observation_space, history_columns)  # images take no appended columns
        return
    if not (isinstance(observation_space, spaces.Box) and len(observation_space.shape) == 1):
        raise ValueError(
            f"{algorithm} supports flat Box observations and uint8 images ((H, W, C) or (C, H, W), values 0..255), "
            f"got {observation_space}: flatten other observations first (gymnasium.wrappers.FlattenObservation)."
        )
    if observation_space.shape[0] <= len(history_columns):
        raise ValueError(
            f"Observation space {observation_space} is too small to hold the {len(history_columns)} appended "
            f"history column(s) {history_columns!r} after the observation."
        )


def reset_state(hidden: RNNHidden, prev_action: th.Tensor, episode_start: th.Tensor) -> tuple[RNNHidden, th.Tensor]:
    """Zero the RNN state and previous action of the environments whose episode starts (new tensors).

    ``hidden`` is in the cell layout (``(n_envs, hidden)`` tensors), ``episode_start`` ``(n_envs,)``.
    """
    keep = (~episode_start.bool()).to(prev_action.dtype)[:, None]
    hidden = tuple(h * keep for h in hidden) if isinstance(hidden, tuple) else hidden * keep
    return hidden, prev_action * keep


class RecurrentOffPolicyPolicy(BasePolicy):
    """Actor, critic and their targets, with separate (default) or shared history encoders.

    ``predict(observation, state, episode_start, deterministic)`` works like sb3-contrib's
    RecurrentPPO: ``state`` is ``None`` (zero state) or what the previous call returned, it is
    never modified, and it is reset for environments whose ``episode_start`` is True.

    :param observation_space: flat Box observation space (with the columns of a ``HistoryWrapper``
        appended when ``history_inputs`` has ``r`` or ``d``), or a channels-first uint8 image space
        (``Cnn*Policy`` embeds it with a CNN, ``Mlp*Policy`` flattens it)
    :param action_space: Box action space
    :param lr_schedule: learning rate schedule
    :param net_arch: hidden sizes of the MLP heads, a list for both or ``dict(pi=[...], qf=[...])``
    :param rnn_type: ``"lstm"`` or ``"gru"`` (default: the class's ``default_rnn_type``)
    :param history_inputs: what the encoders read: ``"o"``, ``"oa"``, ``"or"``, ``"oar"``, ``"oard"``...
    :param history_columns: the columns HistoryWrapper appended to the observations (default: the
        ones ``history_inputs`` reads; the algorithm sets it from its env)
    :param rnn_hidden_size: hidden size of each RNN
    :param obs_embed_dim: observation embedding size
    :param action_embed_dim: previous-action embedding size
    :param reward_embed_dim: previous-reward (and done bit) embedding size
    :param shared_encoder: one encoder for actor and critic, trained by both losses. This is the
        paper's ablation, shown there to be unstable (large RNN gradients): keep it False unless
        you study it.
    :param n_critics: number of Q heads (the minimum is used)
    :param optimizer_class: optimiser class
    :param optimizer_kwargs: optimiser keyword arguments, except the learning rate (default for Adam:
        ``dict(fused=True)``, one kernel per step instead of a dozen ops per parameter tensor, the same
        update up to rounding; give ``dict()`` for PyTorch's default implementation)
    """

    actor: RecurrentNetwork
    critic: RecurrentCritic
    critic_target: RecurrentCritic
    has_actor_target = False
    #: the action space this policy acts in
    action_space_type: type[spaces.Space] = spaces.Box
    #: RNN type when ``rnn_type`` is not given (the ``MlpGruPolicy`` aliases set ``"gru"``)
    default_rnn_type = "lstm"
    #: embed image observations with a CNN (the ``Cnn*Policy`` aliases)
    cnn = False

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        rnn_type: str | None = None,
        history_inputs: str = DEFAULT_HISTORY_INPUTS,
        history_columns: str | None = None,
        rnn_hidden_size: int = 128,
        obs_embed_dim: int = 32,
        action_embed_dim: int = 16,
        reward_embed_dim: int = 16,
        shared_encoder: bool = False,
        n_critics: int = 2,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
    ) -> None:
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=True,
            normalize_images=False,
        )
        self.history = HistoryInputs.parse(history_inputs)
        self.history_columns = self._checked_history_columns(history_columns)
        check_spaces(type(self).__name__, observation_space, action_space, self.history_columns, self.action_space_type)
        self._check_image_space(observation_space)
        if net_arch is None:
            net_arch = [256, 256]
        self.net_arch = net_arch
        self.pi_arch, self.qf_arch = (net_arch["pi"], net_arch["qf"]) if isinstance(net_arch, dict) else (net_arch, net_arch)
        self.rnn_type = check_rnn_type(rnn_type or self.default_rnn_type)
        self.rnn_hidden_size = rnn_hidden_size
        self.embed_dims = dict(
            obs_embed_dim=obs_embed_dim, action_embed_dim=action_embed_dim, reward_embed_dim=reward_embed_dim
        )
        self.shared_encoder = shared_encoder
        self.n_critics = n_critics
        self.obs_shape = observation_shape(observation_space, self.history_columns)  # (obs_dim,) or (C, H, W)
        # size of the action vectors the networks read: the action itself, or a one-hot of a discrete action
        self.action_dim = (
            int(action_space.n) if isinstance(action_space, spaces.Discrete) else int(np.prod(action_space.shape))
        )
        if isinstance(action_space, spaces.Box):  # SB3's unscale_action reads them from the space at every call
            self._action_low, self._action_width = action_space.low, action_space.high - action_space.low
        self._build(lr_schedule)

    # ------------------------------------------------------------------------------ building
    def _checked_history_columns(self, history_columns: str | None) -> str:
        """The appended columns (default: those the history inputs read); they must hold what the inputs read."""
        columns = check_history_columns(self.history.env_columns if history_columns is None else history_columns)
        missing = set(self.history.env_columns) - set(columns)
        if missing:
            raise ValueError(
                f"history_inputs={self.history.spec!r} reads {sorted(missing)}, which the observations do not carry "
                f"(history_columns={columns!r}): wrap the env with HistoryWrapper(env, {self.history.spec!r})."
            )
        return columns

    def _check_image_space(self, observation_space: spaces.Space) -> None:
        """``Cnn*Policy`` needs images, and images must be channels-first (the algorithms transpose them)."""
        image = is_image_space(observation_space)
        if self.cnn and not image:
            raise ValueError(
                f"{type(self).__name__} embeds image observations with a CNN, but got {observation_space}: use the "
                "Mlp*Policy aliases (e.g. MlpLstmPolicy) for vector observations."
            )
        if image and not is_image_space_channels_first(observation_space):  # type: ignore[arg-type]
            raise ValueError(
                f"{type(self).__name__} reads channels-first images, got {observation_space}: wrap the VecEnv with "
                "VecTransposeImage (the algorithms do it for you)."
            )

    def make_encoder(self) -> HistoryEncoder:
        return HistoryEncoder(
            self.obs_shape,
            self.action_dim,
            self.history,
            self.history_columns,
            self.rnn_type,
            self.rnn_hidden_size,
            **self.embed_dims,
            cnn=self.cnn,
        )

    def make_actor(self, encoder: HistoryEncoder) -> RecurrentNetwork:
        raise NotImplementedError

    def make_critic(self, encoder: HistoryEncoder) -> RecurrentCritic:
        return RecurrentCritic(encoder, self.action_dim, self.qf_arch, self.n_critics)

    def _build(self, lr_schedule: Schedule) -> None:
        actor_encoder = self.make_encoder()
        critic_encoder = actor_encoder if self.shared_encoder else self.make_encoder()
        self.actor = self.make_actor(actor_encoder)
        self.critic = self.make_critic(critic_encoder)
        # one deepcopy keeps a shared encoder shared between the targets too
        targets = copy.deepcopy(nn.ModuleList([self.actor, self.critic]))
        if self.has_actor_target:
            self.actor_target = targets[0]
            self.actor_target.requires_grad_(False)
        self.critic_target = targets[1]
        self.critic_target.requires_grad_(False)
        self.actor.optimizer = self.optimizer_class(self.actor.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)  # type: ignore[call-arg]
        self.critic.optimizer = self.optimizer_class(self.critic.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)  # type: ignore[call-arg]

    def _get_constructor_parameters(self) -> dict[str, Any]:
        """What ``policy.save`` stores for ``Policy.load`` to rebuild this policy (SB3's policy-only round trip)."""
        data = super()._get_constructor_parameters()
        data.pop("normalize_images", None)  # always False here: the encoders scale images themselves
        data.update(
            lr_schedule=self._dummy_schedule,  # the optimisers are rebuilt, not restored: a policy alone only acts
            net_arch=self.net_arch,
            rnn_type=self.rnn_type,
            history_inputs=self.history.spec,
            history_columns=self.history_columns,
            rnn_hidden_size=self.rnn_hidden_size,
            shared_encoder=self.shared_encoder,
            n_critics=self.n_critics,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            **self.embed_dims,
        )
        return data

    def set_training_mode(self, mode: bool) -> None:
        if mode == self.training:  # SB3 calls this at every rollout step: skip walking the module tree
            return
        self.actor.train(mode)
        self.critic.train(mode)
        self.training = mode

    # ------------------------------------------------------------------------------ acting
    @property
    def device(self) -> th.device:
        """The parameters' device, found once (SB3's property walks the module tree at every call: every env step)."""
        if getattr(self, "_device_cache", None) is None:
            self._device_cache = super().device
        return self._device_cache

    def _apply(self, fn, *args, **kwargs):  # .to(), .cuda(), ...: the device may change
        self._device_cache = None
        return super()._apply(fn, *args, **kwargs)

    def initial_state(self, n_envs: int) -> tuple[RNNHidden, th.Tensor]:
        """Zero RNN state (cell layout: ``(n_envs, hidden)`` tensors) and previous action for ``n_envs`` environments."""
        zeros = th.zeros(n_envs, self.rnn_hidden_size, device=self.device)
        hidden: RNNHidden = (zeros, zeros.clone()) if self.rnn_type == "lstm" else zeros
        return hidden, th.zeros(n_envs, self.action_dim, device=self.device)

    def _state_from_numpy(self, state: PolicyState, n_envs: int) -> tuple[RNNHidden, th.Tensor]:
        """``predict``'s state arrays (each RNN array ``(1, n_envs, hidden)``) as tensors in the cell layout."""
        n_arrays = 3 if self.rnn_type == "lstm" else 2
        expected = [(1, n_envs, self.rnn_hidden_size)] * (n_arrays - 1) + [(n_envs, self.action_dim)]
        if not isinstance(state, (tuple, list)) or [np.shape(s) for s in state] != expected:
            got = [np.shape(s) for s in state] if isinstance(state, (tuple, list)) else type(state).__name__
            raise ValueError(
                f"Invalid recurrent state: expected arrays of shapes {expected} ({self.rnn_type.upper()} state, "
                f"then the previous action), got {got}. Pass state=None at an episode start and then the state "
                "returned by the previous predict() call."
            )
        tensors = [th.as_tensor(np.asarray(s), dtype=th.float32, device=self.device) for s in state]
        rnn = [t.reshape(n_envs, self.rnn_hidden_size) for t in tensors[:-1]]
        return (rnn[0], rnn[1]) if self.rnn_type == "lstm" else rnn[0], tensors[-1]

    @staticmethod
    def _state_to_numpy(hidden: RNNHidden, prev_action: th.Tensor) -> PolicyState:
        """The cell-layout state as ``predict`` returns it: RNN arrays ``(1, n_envs, hidden)``, then the previous action."""
        rnn = hidden if isinstance(hidden, tuple) else (hidden,)
        return (*(h[None].cpu().numpy() for h in rnn), prev_action.cpu().numpy())

    def obs_tensor(self, observation: np.ndarray) -> th.Tensor:
        """A batch of observations ``(n_envs, ...)`` as a float tensor (the rollout's fast path: no copy on a CPU)."""
        if len(self.observation_space.shape) > 1:  # images: SB3's checks and transposition
            return self.obs_to_tensor(observation)[0].float()
        return th.as_tensor(observation, device=self.device).float()

    def act(
        self,
        obs: th.Tensor,
        hidden: RNNHidden,
        prev_action: th.Tensor,
        episode_start: np.ndarray | None,
        deterministic: bool,
    ) -> tuple[th.Tensor, RNNHidden]:
        """Actions ``(n_envs, ...)`` and the next RNN state, resetting the state where ``episode_start`` is True.

        The one acting step behind ``predict`` and the rollouts of ``learn``; the given tensors are not modified.
        """
        if episode_start is not None and episode_start.any():
            starts = th.as_tensor(episode_start, device=self.device)
            hidden, prev_action = reset_state(hidden, prev_action, starts)
        with th.no_grad():
            return self.step(obs, hidden, prev_action, deterministic)

    def _check_observation(self, observation: np.ndarray) -> None:
        if len(self.observation_space.shape) > 1:  # images: SB3's obs_to_tensor checks (and transposes) them
            return
        expected = self.observation_space.shape[0]
        if isinstance(observation, dict) or np.shape(observation)[-1:] != (expected,):
            columns = self.history_columns
            fix = (
                f" This policy (history_inputs={self.history.spec!r}) expects the {len(columns)} last observation "
                f"entries to be the columns {columns!r} (previous reward/done bit) appended by HistoryWrapper. Wrap "
                "the environment with model.wrap_history(env) (or HistoryWrapper(env, history_inputs=...))."
                if columns
                else ""
            )
            raise ValueError(f"Unexpected observation shape {np.shape(observation)}: expected (..., {expected}).{fix}")

    def step(
        self, obs: PyTorchObs, hidden: RNNHidden, prev_action: th.Tensor, deterministic: bool
    ) -> tuple[th.Tensor, RNNHidden]:
        """One acting step for a batch of environments: O(1) work, one RNN cell step (cell-layout state)."""
        memory, hidden = self.actor.encoder.step(obs, prev_action, hidden)
        return self.actor.act(memory, obs, deterministic=deterministic), hidden

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray,
        state: PolicyState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, PolicyState]:
        """Action(s) and the next recurrent state for observation(s).

        :param observation: one observation or a batch ``(n_envs, obs_dim)``
        :param state: ``None`` (zero state) or the state returned by the previous call
        :param episode_start: booleans ``(n_envs,)``: True where an episode starts (the state is reset there)
        :param deterministic: deterministic actions (the mean for SAC; TD3 is always deterministic)
        :return: the actions, in the action space's bounds, and the next state
        """
        self.set_training_mode(False)
        self._check_observation(observation)
        obs_tensor, vectorized = self.obs_to_tensor(observation)
        n_envs = obs_tensor.shape[0]
        hidden, prev_action = self.initial_state(n_envs) if state is None else self._state_from_numpy(state, n_envs)
        if episode_start is not None:
            if np.size(episode_start) != n_envs:
                raise ValueError(
                    f"episode_start has {np.size(episode_start)} value(s) but the observation holds {n_envs} environment(s): "
                    f"pass one boolean per environment, shape ({n_envs},) (True where an episode starts)."
                )
            episode_start = np.asarray(episode_start, dtype=bool).reshape(n_envs)
        actions, hidden = self.act(obs_tensor.float(), hidden, prev_action, episode_start, deterministic)
        buffer_actions = actions.cpu().numpy()
        env_actions = self.to_env_action(buffer_actions)
        next_state = self._state_to_numpy(hidden, self.action_tensor(buffer_actions))
        return (env_actions if vectorized else env_actions[0]), next_state

    def to_env_action(self, buffer_actions: np.ndarray) -> np.ndarray:
        """Actions as the env takes them, from actions as the buffer stores them (in [-1, 1] for a Box).

        SB3's ``unscale_action`` with the bounds read once, at construction.
        """
        if isinstance(self.action_space, spaces.Box):
            unscaled = self._action_low + (0.5 * (buffer_actions + 1.0) * self._action_width)
            return unscaled.reshape((-1, *self.action_space.shape))
        return buffer_actions.reshape(-1)

    def action_tensor(self, buffer_actions: np.ndarray) -> th.Tensor:
        """The previous-action input the encoder reads, ``(n_envs, action_dim)``: the action, or a discrete one as one-hot."""
        if isinstance(self.action_space, spaces.Discrete):
            return th.as_tensor(one_hot(np.reshape(buffer_actions, -1), self.action_dim), device=self.device)
        return th.as_tensor(buffer_actions, dtype=th.float32, device=self.device).reshape(-1, self.action_dim)

    def action_vector(self, buffer_actions: np.ndarray) -> np.ndarray:
        """:meth:`action_tensor` as an array (the last entry of ``predict``'s state)."""
        return self.action_tensor(buffer_actions).cpu().numpy()

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        """Stateless action from a zero state (SB3's interface; use ``predict`` with ``state`` to act)."""
        hidden, prev_action = self.initial_state(observation.shape[0])
        return self.step(observation.float(), hidden, prev_action, deterministic)[0]

    def forward(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(observation, deterministic=deterministic)


#: the policy aliases of every algorithm: name -> (RNN type, CNN embedder of image observations)
POLICY_VARIANTS: dict[str, tuple[str, bool]] = {
    "MlpLstmPolicy": ("lstm", False),
    "MlpGruPolicy": ("gru", False),
    "CnnLstmPolicy": ("lstm", True),
    "CnnGruPolicy": ("gru", True),
}


def make_policy_aliases(policy: type[RecurrentOffPolicyPolicy]) -> dict[str, type[RecurrentOffPolicyPolicy]]:
    """The aliases of :data:`POLICY_VARIANTS` for ``policy`` (an algorithm's ``policy_aliases``), in that order.

    ``MlpLstmPolicy`` is ``policy`` itself; the others are subclasses that only change the default
    RNN type and the CNN flag. Assign them to their names in ``policy``'s module, so that they are
    importable from it (and pickled by reference in saved models).
    """
    aliases: dict[str, type[RecurrentOffPolicyPolicy]] = {}
    for name, (rnn_type, cnn) in POLICY_VARIANTS.items():
        if (rnn_type, cnn) == (policy.default_rnn_type, policy.cnn):
            aliases[name] = policy
            continue
        what = f"{rnn_type.upper()} encoders" + (" and CNN embedders of image observations" if cnn else "")
        attributes = {"__module__": policy.__module__, "__doc__": f":class:`{policy.__name__}` with {what}."}
        aliases[name] = type(name, (policy,), {**attributes, "default_rnn_type": rnn_type, "cnn": cnn})
    return aliases
