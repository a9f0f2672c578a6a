"""Policies of RecurrentSACD: a softmax recurrent actor and recurrent critics with one output per action."""

from gymnasium import spaces

from sb3_recurrent_offpolicy.common.policies import RecurrentOffPolicyPolicy, make_policy_aliases
from sb3_recurrent_offpolicy.common.recurrent import CategoricalActor, DiscreteCritic, HistoryEncoder


class RecurrentSACDPolicy(RecurrentOffPolicyPolicy):
    """SAC-Discrete policy with recurrent actor and critic (see :class:`RecurrentOffPolicyPolicy` for the parameters).

    The previous action enters the encoders one-hot encoded.
    """

    actor: CategoricalActor
    critic: DiscreteCritic  # type: ignore[assignment]
    critic_target: DiscreteCritic  # type: ignore[assignment]
    action_space_type = spaces.Discrete

    def make_actor(self, encoder: HistoryEncoder) -> CategoricalActor:
        return CategoricalActor(encoder, self.action_dim, self.pi_arch)

    def make_critic(self, encoder: HistoryEncoder) -> DiscreteCritic:  # type: ignore[override]
        return DiscreteCritic(encoder, self.action_dim, self.qf_arch, self.n_critics)


#: ``MlpLstmPolicy`` (RecurrentSACDPolicy itself), ``MlpGruPolicy``, ``CnnLstmPolicy``, ``CnnGruPolicy``
POLICY_ALIASES = make_policy_aliases(RecurrentSACDPolicy)
MlpLstmPolicy, MlpGruPolicy, CnnLstmPolicy, CnnGruPolicy = POLICY_ALIASES.values()
