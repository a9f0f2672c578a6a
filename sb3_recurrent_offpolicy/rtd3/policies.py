"""Policies of RecurrentTD3: a deterministic recurrent actor, twin recurrent critics, and their targets."""

from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy
from sb3_recurrent_offpolicy.common.recurrent import DeterministicActor, HistoryEncoder


class RecurrentTD3Policy(RecurrentOffPolicyPolicy):
    """TD3 policy with recurrent actor and critic (see :class:`RecurrentOffPolicyPolicy` for the parameters)."""

    actor: DeterministicActor
    actor_target: DeterministicActor
    has_actor_target = True

    def make_actor(self, encoder: HistoryEncoder) -> DeterministicActor:
        return DeterministicActor(encoder, self.action_dim, self.pi_arch)


#: LSTM encoders (the default).
MlpLstmPolicy = RecurrentTD3Policy


class MlpGruPolicy(RecurrentTD3Policy):
    """:class:`RecurrentTD3Policy` with GRU encoders."""

    default_rnn_type = "gru"


class CnnLstmPolicy(RecurrentTD3Policy):
    """:class:`RecurrentTD3Policy` with LSTM encoders and CNN embedders of image observations."""

    cnn = True


class CnnGruPolicy(RecurrentTD3Policy):
    """:class:`RecurrentTD3Policy` with GRU encoders and CNN embedders of image observations."""

    default_rnn_type = "gru"
    cnn = True
