"""Policies of RecurrentTD3: a deterministic recurrent actor, twin recurrent critics, and their targets."""

from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy, make_policy_aliases
from sb3_recurrent_offpolicy.common.recurrent import DeterministicActor, HistoryEncoder


class RecurrentTD3Policy(RecurrentOffPolicyPolicy):
    """TD3 policy with recurrent actor and critic (see :class:`RecurrentOffPolicyPolicy` for the parameters)."""

    actor: DeterministicActor
    actor_target: DeterministicActor
    has_actor_target = True

    def make_actor(self, encoder: HistoryEncoder) -> DeterministicActor:
        return DeterministicActor(encoder, self.action_dim, self.pi_arch)


#: ``MlpLstmPolicy`` (RecurrentTD3Policy itself), ``MlpGruPolicy``, ``CnnLstmPolicy``, ``CnnGruPolicy``
POLICY_ALIASES = make_policy_aliases(RecurrentTD3Policy)
MlpLstmPolicy, MlpGruPolicy, CnnLstmPolicy, CnnGruPolicy = POLICY_ALIASES.values()
