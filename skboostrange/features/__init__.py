"""Transformers that turn range data into the features of the three papers."""

from skboostrange.features._leader import LeaderTrackFeatures
from skboostrange.features._segment import (
    SEGMENT_FEATURE_NAMES,
    SegmentFeatures,
    segment_features,
)
from skboostrange.features._place import PlaceScanFeatures

__all__ = [
    "LeaderTrackFeatures",
    "SEGMENT_FEATURE_NAMES",
    "SegmentFeatures",
    "segment_features",
    "PlaceScanFeatures",
]
