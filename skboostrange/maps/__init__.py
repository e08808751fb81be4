"""Labelled occupancy grids and the scans ray-cast from them."""

from skboostrange.maps._grid import (
    IPA_CLASS_VALUES,
    LabelledMap,
    load_labelled_map,
    read_image,
)

__all__ = [
    "IPA_CLASS_VALUES",
    "LabelledMap",
    "load_labelled_map",
    "read_image",
]

# names that lived here before; they still resolve, with a FutureWarning
_MOVED = {
    "make_floor_plan": "skboostrange.datasets",
    "plot_place_map": "skboostrange.plotting",
}


def __getattr__(name):
    if name in _MOVED:
        import importlib
        import warnings

        warnings.warn(
            f"skboostrange.maps.{name} moved to {_MOVED[name]}.{name}; import it from "
            "there (the old name will be removed).", FutureWarning, stacklevel=2)
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
