"""Transformers that turn range data into the features of the three papers."""

from skboostrange.features._leader import LeaderTrackFeatures
from skboostrange.features._place import PlaceScanFeatures

__all__ = [
    "LeaderTrackFeatures",
    "PlaceScanFeatures",
]
