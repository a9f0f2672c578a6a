from sb3_recurrent_offpolicy.rtd3.policies import CnnGruPolicy, CnnLstmPolicy, MlpGruPolicy, MlpLstmPolicy, RecurrentTD3Policy
from sb3_recurrent_offpolicy.rtd3.rtd3 import RecurrentTD3

__all__ = ["CnnGruPolicy", "CnnLstmPolicy", "MlpGruPolicy", "MlpLstmPolicy", "RecurrentTD3", "RecurrentTD3Policy"]
