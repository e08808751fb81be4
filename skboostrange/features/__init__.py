"""Transformers that turn range data into the features of the three papers."""

from skboostrange.features._leader import LeaderTrackFeatures

__all__ = [
    "LeaderTrackFeatures",
]
