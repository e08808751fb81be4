"""The boosting estimators and the contribution ratio."""

from skboostrange.ensemble._stump_adaboost import StumpAdaBoost
from skboostrange.ensemble._adaboost_m2 import AdaBoostM2
from skboostrange.ensemble._auto_context import (AutoContextClassifier, scan_blocks,
                                                 score_context, temporal_score_context)
from skboostrange.ensemble._decision_list import SequentialDecisionList
from skboostrange.ensemble._gentle_trees import GentleTreeBoost
from skboostrange.ensemble._importance import contribution_ratio
from skboostrange.ensemble._viola_jones import ViolaJonesBoost

__all__ = [
    "StumpAdaBoost",
    "AdaBoostM2",
    "SequentialDecisionList",
    "GentleTreeBoost",
    "AutoContextClassifier",
    "score_context",
    "temporal_score_context",
    "scan_blocks",
    "ViolaJonesBoost",
    "contribution_ratio",
]
