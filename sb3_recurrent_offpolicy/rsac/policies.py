"""Policies of RecurrentSAC: a squashed-Gaussian recurrent actor, twin recurrent critics and their targets."""

from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy, make_policy_aliases
from sb3_recurrent_offpolicy.common.recurrent import HistoryEncoder, SquashedGaussianActor


class RecurrentSACPolicy(RecurrentOffPolicyPolicy):
    """SAC policy with recurrent actor and critic (see :class:`RecurrentOffPolicyPolicy` for the parameters)."""

    actor: SquashedGaussianActor

    def make_actor(self, encoder: HistoryEncoder) -> SquashedGaussianActor:
        return SquashedGaussianActor(encoder, self.action_dim, self.pi_arch)


#: ``MlpLstmPolicy`` (RecurrentSACPolicy itself), ``MlpGruPolicy``, ``CnnLstmPolicy``, ``CnnGruPolicy``
POLICY_ALIASES = make_policy_aliases(RecurrentSACPolicy)
MlpLstmPolicy, MlpGruPolicy, CnnLstmPolicy, CnnGruPolicy = POLICY_ALIASES.values()
