"""Recurrent actor and critic networks of the paper's separate-encoder architecture.

Each network owns a :class:`HistoryEncoder` (embedders for the observation, previous action and
previous reward/done bit, then a one-layer LSTM or GRU), re-embeds the current observation (and,
in the critic, the current action) as a shortcut, and feeds both to MLP heads. In training every
network runs its RNN once over a whole window; in acting it runs one step at a time from the state
it is given.

Observations are flat vectors or images ``(C, H, W)`` with values in [0, 255] (stored as uint8).
:func:`observation_features` turns either into a flat feature vector: vectors as they are, images
through :class:`CnnFeatures` (``Cnn*Policy``) or scaled and flattened (``Mlp*Policy``).
"""

from __future__ import annotations

import math

import torch as th
import torch.nn.functional as F
from torch import nn

from sb3_recurrent_offpolicy.common.history import HistoryInputs, split_history_columns
from sb3_recurrent_offpolicy.common.type_aliases import RNNHidden

RNN_TYPES = {"lstm": nn.LSTM, "gru": nn.GRU}
LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0


def check_rnn_type(rnn_type: str) -> str:
    """Validate the RNN type name."""
    if rnn_type not in RNN_TYPES:
        raise ValueError(f"rnn_type={rnn_type!r} is not supported: use one of {sorted(RNN_TYPES)}")
    return rnn_type


class CnnFeatures(nn.Module):
    """Convolutional features of images ``(..., C, H, W)`` with values in [0, 255], scaled to [0, 1].

    Tiny grids (the credit-assignment tasks' 7x7 and 5x5 views: shorter side below 36 pixels) get two
    3x3 convolutions of stride 1 (16 and 32 channels, zero-padded when the side is below 5); larger
    images get the Nature-DQN stack (8x8/4, 4x4/2, 3x3/1 with 32, 64, 64 channels).

    :param image_shape: ``(C, H, W)``
    """

    def __init__(self, image_shape: tuple[int, ...]) -> None:
        super().__init__()
        channels, height, width = image_shape
        if min(height, width) < 36:
            padding = 1 if min(height, width) < 5 else 0
            layers = [nn.Conv2d(channels, 16, 3, padding=padding), nn.ReLU(), nn.Conv2d(16, 32, 3, padding=padding)]
        else:
            layers = [nn.Conv2d(channels, 32, 8, stride=4), nn.ReLU(), nn.Conv2d(32, 64, 4, stride=2), nn.ReLU()]
            layers.append(nn.Conv2d(64, 64, 3))
        self.convs = nn.Sequential(*layers, nn.ReLU(), nn.Flatten())
        self.image_shape = tuple(image_shape)
        with th.no_grad():
            self.features_dim = int(self.convs(th.zeros(1, *image_shape)).shape[1])

    def forward(self, images: th.Tensor) -> th.Tensor:
        batch_shape = images.shape[:-3]
        features = self.convs(images.reshape(-1, *self.image_shape) / 255.0)
        return features.reshape(*batch_shape, self.features_dim)


class ScaledFlatten(nn.Module):
    """Images ``(..., C, H, W)`` in [0, 255] as flat vectors in [0, 1] (``Mlp*Policy`` on image observations)."""

    def forward(self, images: th.Tensor) -> th.Tensor:
        return images.flatten(-3) / 255.0


def observation_features(obs_shape: tuple[int, ...], cnn: bool) -> tuple[nn.Module, int]:
    """The module that turns observations ``(..., *obs_shape)`` into flat features, and their size.

    :param obs_shape: ``(obs_dim,)`` for vectors, ``(C, H, W)`` for images
    :param cnn: use :class:`CnnFeatures` for images (else :class:`ScaledFlatten`)
    """
    if len(obs_shape) == 1:
        return nn.Identity(), int(obs_shape[0])
    if cnn:
        module = CnnFeatures(obs_shape)
        return module, module.features_dim
    return ScaledFlatten(), int(math.prod(obs_shape))


def mlp(input_dim: int, net_arch: list[int], output_dim: int) -> nn.Sequential:
    """Linear+ReLU layers of sizes ``net_arch``, then a linear output layer."""
    layers: list[nn.Module] = []
    for size in net_arch:
        layers += [nn.Linear(input_dim, size), nn.ReLU()]
        input_dim = size
    layers.append(nn.Linear(input_dim, output_dim))
    return nn.Sequential(*layers)


class HistoryEncoder(nn.Module):
    """Embed ``(o_t, a_{t-1}, [r_{t-1}, d_{t-1}])`` and run one RNN layer over the sequence.

    :param obs_shape: observation shape without the appended history columns: ``(obs_dim,)`` or ``(C, H, W)``
    :param action_dim: action size
    :param history: which history inputs to read
    :param history_columns: the columns appended to the observations (a superset of what ``history`` reads)
    :param rnn_type: ``"lstm"`` or ``"gru"``
    :param hidden_size: RNN hidden size
    :param obs_embed_dim: observation embedding size
    :param action_embed_dim: previous-action embedding size (used with ``a``)
    :param reward_embed_dim: previous-reward/done-bit embedding size (used with ``r`` or ``d``)
    :param cnn: embed image observations with :class:`CnnFeatures` (else scaled and flattened)
    """

    def __init__(
        self,
        obs_shape: tuple[int, ...],
        action_dim: int,
        history: HistoryInputs,
        history_columns: str,
        rnn_type: str = "lstm",
        hidden_size: int = 128,
        obs_embed_dim: int = 32,
        action_embed_dim: int = 16,
        reward_embed_dim: int = 16,
        cnn: bool = False,
    ) -> None:
        super().__init__()
        self.obs_shape, self.cnn = tuple(obs_shape), cnn
        self.n_columns = len(history_columns)
        self.read_columns = [history_columns.index(c) for c in history.env_columns]
        self.rnn_type = check_rnn_type(rnn_type)
        self.hidden_size = hidden_size
        self.obs_features, features_dim = observation_features(self.obs_shape, cnn)
        self.obs_embed = nn.Linear(features_dim, obs_embed_dim)
        self.action_embed = nn.Linear(action_dim, action_embed_dim) if history.action else None
        self.reward_embed = nn.Linear(len(self.read_columns), reward_embed_dim) if self.read_columns else None
        input_size = (
            obs_embed_dim + (action_embed_dim if history.action else 0) + (reward_embed_dim if self.read_columns else 0)
        )
        self.rnn = RNN_TYPES[rnn_type](input_size, hidden_size, batch_first=True)
        for name, param in self.rnn.named_parameters():
            if name.startswith("weight"):
                nn.init.orthogonal_(param)
            else:
                nn.init.zeros_(param)

    def embed(self, observations: th.Tensor, prev_actions: th.Tensor) -> th.Tensor:
        """The RNN input ``[relu(W_o o_t), relu(W_a a_{t-1}), relu(W_r [r_{t-1}, d_{t-1}])]`` (the parts it reads)."""
        obs, columns = split_history_columns(observations, self.n_columns)
        embeddings = [F.relu(self.obs_embed(self.obs_features(obs)))]
        if self.action_embed is not None:
            embeddings.append(F.relu(self.action_embed(prev_actions)))
        if self.reward_embed is not None:
            if len(self.read_columns) < self.n_columns:
                columns = columns[..., self.read_columns]
            embeddings.append(F.relu(self.reward_embed(columns)))
        return th.cat(embeddings, dim=-1)

    def forward(
        self, observations: th.Tensor, prev_actions: th.Tensor, hidden: RNNHidden | None = None
    ) -> tuple[th.Tensor, RNNHidden]:
        """RNN outputs ``(B, T, hidden)`` and the final hidden state, from a zero state if ``hidden`` is None."""
        return self.rnn(self.embed(observations, prev_actions), hidden)

    def step(self, observations: th.Tensor, prev_actions: th.Tensor, hidden: RNNHidden) -> tuple[th.Tensor, RNNHidden]:
        """One step for a batch ``(B, ...)``: the output ``h_t`` ``(B, hidden)`` and the new state.

        The acting path. It runs the RNN's own weights through the single-step cell kernel
        (``torch.lstm_cell`` / ``torch.gru_cell``), which skips the sequence machinery of
        ``nn.LSTM``/``nn.GRU`` (several times faster for one step). ``hidden`` is ``h`` or
        ``(h, c)``, each ``(B, hidden)``: the cell layout, without the RNN's layer axis.
        """
        x, rnn = self.embed(observations, prev_actions), self.rnn
        if self.rnn_type == "lstm":
            h, c = th.lstm_cell(x, hidden, rnn.weight_ih_l0, rnn.weight_hh_l0, rnn.bias_ih_l0, rnn.bias_hh_l0)
            return h, (h, c)
        h = th.gru_cell(x, hidden, rnn.weight_ih_l0, rnn.weight_hh_l0, rnn.bias_ih_l0, rnn.bias_hh_l0)
        return h, h


class RecurrentNetwork(nn.Module):
    """Base of the actors and critics: an encoder plus the current-input shortcut embedding.

    The shortcut has its own observation features (its own CNN for images), so that it is part of
    the head parameters, frozen with them (:meth:`head_parameters`). Without inputs (``observe``
    False and no ``extra_in``) there is no shortcut and the heads read ``h_t`` alone.

    :param encoder: the history encoder
    :param extra_in: size of the current inputs joined to the observation features (the action in a critic)
    :param shortcut_dim: shortcut embedding size
    :param observe: whether the shortcut reads the current observation
    """

    def __init__(self, encoder: HistoryEncoder, extra_in: int, shortcut_dim: int, observe: bool = True) -> None:
        super().__init__()
        self.encoder = encoder
        self.shortcut_features, features_dim = observation_features(encoder.obs_shape, encoder.cnn) if observe else (None, 0)
        has_shortcut = features_dim + extra_in > 0
        self.shortcut = nn.Linear(features_dim + extra_in, shortcut_dim) if has_shortcut else None
        #: size of the heads' input ``[h_t, shortcut]``
        self.head_dim = encoder.hidden_size + (shortcut_dim if has_shortcut else 0)

    def memory(self, observations: th.Tensor, prev_actions: th.Tensor) -> th.Tensor:
        """RNN outputs ``h_0 .. h_{T-1}`` over a whole window, from a zero state."""
        return self.encoder(observations, prev_actions)[0]

    def head_input(self, memory: th.Tensor, *current: th.Tensor) -> th.Tensor:
        """``[h_t, relu(W [o_t, (a_t)])]``: the RNN output joined by the shortcut of the current inputs."""
        if self.shortcut is None:
            return memory
        if self.shortcut_features is None:
            current = current[1:]
        else:
            current = (self.shortcut_features(split_history_columns(current[0], self.encoder.n_columns)[0]), *current[1:])
        return th.cat([memory, F.relu(self.shortcut(th.cat(current, dim=-1)))], dim=-1)

    def head_parameters(self) -> list[nn.Parameter]:
        """Parameters outside the encoder (frozen while another loss differentiates through the heads)."""
        encoder = {id(p) for p in self.encoder.parameters()}
        return [p for p in self.parameters() if id(p) not in encoder]


class RecurrentCritic(RecurrentNetwork):
    """``n_critics`` Q heads on one encoder: ``Q_i(h_t, a_t)``."""

    def __init__(
        self,
        encoder: HistoryEncoder,
        action_dim: int,
        net_arch: list[int],
        n_critics: int = 2,
        shortcut_dim: int = 64,
    ) -> None:
        super().__init__(encoder, action_dim, shortcut_dim)
        self.q_heads = nn.ModuleList(mlp(self.head_dim, net_arch, 1) for _ in range(n_critics))

    def q_values(self, memory: th.Tensor, observations: th.Tensor, actions: th.Tensor) -> list[th.Tensor]:
        """Every head's ``Q(h_t, a_t)``, each ``(B, T)``."""
        x = self.head_input(memory, observations, actions)
        return [head(x).squeeze(-1) for head in self.q_heads]

    def q1(self, memory: th.Tensor, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """The first head only (TD3's actor loss)."""
        return self.q_heads[0](self.head_input(memory, observations, actions)).squeeze(-1)


class DeterministicActor(RecurrentNetwork):
    """TD3 actor: ``a_t = tanh(MLP(h_t, o_t))``."""

    def __init__(self, encoder: HistoryEncoder, action_dim: int, net_arch: list[int], shortcut_dim: int = 32) -> None:
        super().__init__(encoder, 0, shortcut_dim)
        self.head = mlp(self.head_dim, net_arch, action_dim)

    def act(self, memory: th.Tensor, observations: th.Tensor, deterministic: bool = True) -> th.Tensor:
        """Actions in [-1, 1] from RNN outputs and current observations."""
        return th.tanh(self.head(self.head_input(memory, observations)))

    def forward(self, observations: th.Tensor, prev_actions: th.Tensor) -> th.Tensor:
        return self.act(self.memory(observations, prev_actions), observations)


class SquashedGaussianActor(RecurrentNetwork):
    """SAC actor: ``a_t = tanh(u)``, ``u ~ N(mu(h_t, o_t), sigma(h_t, o_t))``, with its log-probability."""

    def __init__(self, encoder: HistoryEncoder, action_dim: int, net_arch: list[int], shortcut_dim: int = 32) -> None:
        super().__init__(encoder, 0, shortcut_dim)
        self.latent = mlp(self.head_dim, net_arch[:-1], net_arch[-1]) if net_arch else nn.Identity()
        latent_dim = net_arch[-1] if net_arch else self.head_dim
        self.mu = nn.Linear(latent_dim, action_dim)
        self.log_std = nn.Linear(latent_dim, action_dim)

    def _gaussian(self, memory: th.Tensor, observations: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """Mean and log-std of the pre-tanh Gaussian."""
        latent = F.relu(self.latent(self.head_input(memory, observations)))
        return self.mu(latent), self.log_std(latent).clamp(LOG_STD_MIN, LOG_STD_MAX)

    def act_with_log_prob(
        self, memory: th.Tensor, observations: th.Tensor, deterministic: bool = False
    ) -> tuple[th.Tensor, th.Tensor]:
        """Reparameterised actions in [-1, 1] and ``log pi(a_t | h_t)`` of shape ``(B, T)``."""
        mean, log_std = self._gaussian(memory, observations)
        noise = th.zeros_like(mean) if deterministic else th.randn_like(mean)
        pre_tanh = mean + log_std.exp() * noise
        # log N(u; mu, sigma) - log |d tanh(u)/du|, with log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u))
        gaussian = -0.5 * noise.pow(2) - log_std - 0.5 * math.log(2 * math.pi)
        squash = 2.0 * (math.log(2.0) - pre_tanh - F.softplus(-2.0 * pre_tanh))
        return th.tanh(pre_tanh), (gaussian - squash).sum(dim=-1)

    def act(self, memory: th.Tensor, observations: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """Actions in [-1, 1]: the mean's tanh if deterministic, else a sample (no log-probability: acting path)."""
        mean, log_std = self._gaussian(memory, observations)
        return th.tanh(mean if deterministic else mean + log_std.exp() * th.randn_like(mean))


class CategoricalActor(RecurrentNetwork):
    """SAC-Discrete actor: a softmax policy ``pi(.|h_t) = softmax(MLP(h_t, o_t))``."""

    def __init__(self, encoder: HistoryEncoder, n_actions: int, net_arch: list[int], shortcut_dim: int = 32) -> None:
        super().__init__(encoder, 0, shortcut_dim)
        self.head = mlp(self.head_dim, net_arch, n_actions)

    def log_probs(self, memory: th.Tensor, observations: th.Tensor) -> th.Tensor:
        """``log pi(a | h_t)`` for every action, ``(B, T, n_actions)``."""
        return F.log_softmax(self.head(self.head_input(memory, observations)), dim=-1)

    def act(self, memory: th.Tensor, observations: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """Action indices: the most likely action if deterministic, else a sample."""
        log_probs = self.log_probs(memory, observations)
        if deterministic:
            return log_probs.argmax(dim=-1)
        # a draw by the inverse of the cumulative distribution: exact, and one tenth of the cost of building a
        # Categorical and sampling it (torch.multinomial), which dominated the acting step
        cdf = log_probs.exp().cumsum(dim=-1)
        uniform = th.rand_like(cdf[..., :1]) * cdf[..., -1:]
        return th.searchsorted(cdf, uniform, right=True).squeeze(-1).clamp_(max=log_probs.shape[-1] - 1)


class DiscreteCritic(RecurrentNetwork):
    """``n_critics`` heads giving ``Q_i(h_t, a)`` for every action at once (the action is not an input).

    On image observations it has no shortcut (the heads read ``h_t`` only): the paper's
    credit-assignment architecture, which also saves the critic's second CNN pass.
    """

    def __init__(
        self,
        encoder: HistoryEncoder,
        n_actions: int,
        net_arch: list[int],
        n_critics: int = 2,
        shortcut_dim: int = 32,
    ) -> None:
        super().__init__(encoder, 0, shortcut_dim, observe=len(encoder.obs_shape) == 1)
        self.q_heads = nn.ModuleList(mlp(self.head_dim, net_arch, n_actions) for _ in range(n_critics))

    def q_values(self, memory: th.Tensor, observations: th.Tensor) -> list[th.Tensor]:
        """Every head's ``Q(h_t, .)``, each ``(B, T, n_actions)``."""
        x = self.head_input(memory, observations)
        return [head(x) for head in self.q_heads]
