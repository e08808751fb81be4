"""Transformers that turn range data into the features of the three papers."""

from skboostrange.features._leader import LeaderTrackFeatures
from skboostrange.features._segment import (
    CONTEXT_FEATURE_NAMES,
    SEGMENT_FEATURE_NAMES,
    SegmentFeatures,
    segment_context_features,
    segment_features,
)
from skboostrange.features._place import PlaceScanFeatures

__all__ = [
    "CONTEXT_FEATURE_NAMES",
    "LeaderTrackFeatures",
    "SEGMENT_FEATURE_NAMES",
    "SegmentFeatures",
    "segment_context_features",
    "segment_features",
    "PlaceScanFeatures",
]
