"""Policies of RecurrentSAC: a squashed-Gaussian recurrent actor, twin recurrent critics and their targets."""

from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy
from sb3_recurrent_offpolicy.common.recurrent import HistoryEncoder, SquashedGaussianActor


class RecurrentSACPolicy(RecurrentOffPolicyPolicy):
    """SAC policy with recurrent actor and critic (see :class:`RecurrentOffPolicyPolicy` for the parameters)."""

    actor: SquashedGaussianActor

    def make_actor(self, encoder: HistoryEncoder) -> SquashedGaussianActor:
        return SquashedGaussianActor(encoder, self.action_dim, self.pi_arch)


#: LSTM encoders (the default).
MlpLstmPolicy = RecurrentSACPolicy


class MlpGruPolicy(RecurrentSACPolicy):
    """:class:`RecurrentSACPolicy` with GRU encoders."""

    default_rnn_type = "gru"


class CnnLstmPolicy(RecurrentSACPolicy):
    """:class:`RecurrentSACPolicy` with LSTM encoders and CNN embedders of image observations."""

    cnn = True


class CnnGruPolicy(RecurrentSACPolicy):
    """:class:`RecurrentSACPolicy` with GRU encoders and CNN embedders of image observations."""

    default_rnn_type = "gru"
    cnn = True
