"""The decision-stump engine shared by every boosting estimator.

``_search.StumpSearch`` drives the compiled kernels, one job per module:

- ``_presort``: the presorted layout of the exact search (and its restriction to a
  child's rows, and the side of every row at a split);
- ``_binning``: feature values to bin indices for the histogram search;
- ``_split_search``: the best threshold per feature, exact or by histogram, for the
  halfline (one or more weight columns) and SAMME (multi-class) criteria;
- ``_confidence_search``: the best confidence-rated split per feature (the Real and
  Gentle AdaBoost criteria), exact or by histogram;
- ``_predict``: summed leaf values and sides of a list of fitted stumps.
"""

from skboostrange._stumps._search import (
    ConfidenceSplits,
    HalflineSplits,
    SammeStump,
    StumpSearch,
    best_index,
    leaf_table,
    stumps_decision,
    stumps_sides,
)

__all__ = [
    "ConfidenceSplits",
    "HalflineSplits",
    "SammeStump",
    "StumpSearch",
    "best_index",
    "leaf_table",
    "stumps_decision",
    "stumps_sides",
]
