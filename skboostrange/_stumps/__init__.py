"""The decision-stump engine shared by every boosting estimator."""

from skboostrange._stumps._search import (
    HalflineSplits,
    SammeStump,
    StumpSearch,
    best_index,
    stumps_decision,
    stumps_sides,
)

__all__ = [
    "HalflineSplits",
    "SammeStump",
    "StumpSearch",
    "best_index",
    "stumps_decision",
    "stumps_sides",
]
