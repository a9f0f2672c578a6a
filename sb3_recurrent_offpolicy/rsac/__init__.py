from sb3_recurrent_offpolicy.rsac.policies import CnnGruPolicy, CnnLstmPolicy, MlpGruPolicy, MlpLstmPolicy, RecurrentSACPolicy
from sb3_recurrent_offpolicy.rsac.rsac import RecurrentSAC

__all__ = ["CnnGruPolicy", "CnnLstmPolicy", "MlpGruPolicy", "MlpLstmPolicy", "RecurrentSAC", "RecurrentSACPolicy"]
