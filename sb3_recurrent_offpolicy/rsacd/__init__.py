from sb3_recurrent_offpolicy.rsacd.policies import (
    CnnGruPolicy,
    CnnLstmPolicy,
    MlpGruPolicy,
    MlpLstmPolicy,
    RecurrentSACDPolicy,
)
from sb3_recurrent_offpolicy.rsacd.rsacd import RecurrentSACD

__all__ = ["CnnGruPolicy", "CnnLstmPolicy", "MlpGruPolicy", "MlpLstmPolicy", "RecurrentSACD", "RecurrentSACDPolicy"]
