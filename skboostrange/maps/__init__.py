"""Labelled occupancy grids, simulated 360-degree scans and a floor-plan generator."""

from skboostrange.maps._floorplan import make_floor_plan
from skboostrange.maps._grid import (
    IPA_CLASS_VALUES,
    LabelledMap,
    load_labelled_map,
    read_image,
)
from skboostrange.maps._plot import plot_place_map

__all__ = [
    "IPA_CLASS_VALUES",
    "LabelledMap",
    "load_labelled_map",
    "make_floor_plan",
    "plot_place_map",
    "read_image",
]
