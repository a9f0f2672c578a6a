from sb3_recurrent_offpolicy.rsac.policies import MlpGruPolicy, MlpLstmPolicy, RecurrentSACPolicy
from sb3_recurrent_offpolicy.rsac.rsac import RecurrentSAC

__all__ = ["MlpGruPolicy", "MlpLstmPolicy", "RecurrentSAC", "RecurrentSACPolicy"]
