from sb3_recurrent_offpolicy.rsacd.policies import MlpGruPolicy, MlpLstmPolicy, RecurrentSACDPolicy
from sb3_recurrent_offpolicy.rsacd.rsacd import RecurrentSACD

__all__ = ["MlpGruPolicy", "MlpLstmPolicy", "RecurrentSACD", "RecurrentSACDPolicy"]
