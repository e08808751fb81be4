"""Loader for the labelled floor plans of ipa_room_segmentation (place classification)."""

from __future__ import annotations

from os import PathLike

from skboostrange.datasets._base import get_data_home
from skboostrange.maps import LabelledMap, load_labelled_map

__all__ = ["IPA_MAPS", "load_ipa_map"]

#: Map name -> (label image, occupancy image), relative to ``places/ipa_maps``.
IPA_MAPS = {
    "Fr52": ("labels/training_Fr52.png", "occupancy/Fr52_original.png"),
    "NLB_furniture": ("labels/training_NLB_furniture.png", "occupancy/NLB_original.png"),
    "lab_c_furnitures": ("labels/training_lab_c_furnitures.png",
                         "occupancy/lab_c_furnitures_original.png"),
    "lab_d_furniture": ("labels/training_lab_d_furniture.png",
                        "occupancy/lab_d_furnitures_original.png"),
    "lab_ipa": ("labels/training_lab_ipa.png", "occupancy/lab_ipa_original.png"),
    "office_e": ("labels/training_office_e.png", "occupancy/office_e_original.png"),
}


def load_ipa_map(name: str,
                 data_home: str | PathLike[str] | None = None) -> LabelledMap:
    """Load one labelled floor plan of ipa_room_segmentation as a labelled map.

    The maps (0.05 m per pixel) come from Fraunhofer IPA's ``ipa_room_segmentation``
    (Bormann et al., "Room segmentation: survey, implementation, and analysis", ICRA
    2016). Label images encode 0 obstacle, 77 room, 115 corridor (ipa's "hallway"),
    179 doorway; every free pixel is labelled. The occupancy image (0 occupied, 255
    free) is read too, and a cell is occupied when either image says so.

    Parameters
    ----------
    name : str
        One of :data:`IPA_MAPS`: ``"Fr52"``, ``"NLB_furniture"``, ``"lab_c_furnitures"``,
        ``"lab_d_furniture"``, ``"lab_ipa"``, ``"office_e"``.
    data_home : str or path-like, default=None
        The data folder (see :func:`get_data_home`); it must hold
        ``places/ipa_maps``.

    Returns
    -------
    grid : skboostrange.LabelledMap
        The map with classes ``["room", "corridor", "doorway"]``, origin ``(0, 0)``.

    See Also
    --------
    make_floor_plan : A generated floor plan of the same format.

    Examples
    --------
    >>> from skboostrange.datasets import get_data_home, load_ipa_map
    >>> if get_data_home() is not None:  # doctest: +SKIP
    ...     grid = load_ipa_map("Fr52")
    """
    if name not in IPA_MAPS:
        raise ValueError(f"name must be one of {sorted(IPA_MAPS)}, got {name!r}.")
    home = get_data_home(data_home, required=True)
    folder = home / "places" / "ipa_maps"
    labels, occupancy = (folder / p for p in IPA_MAPS[name])
    for path in (labels, occupancy):
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing from the data folder {home}.")
    return load_labelled_map(occupancy, labels, resolution=0.05, origin=(0.0, 0.0, 0.0))
