"""Loaders for recorded range data and generators of labelled data."""

from skboostrange.datasets._base import get_data_home
from skboostrange.datasets._buildings import make_floor_plans
from skboostrange.datasets._floorplan import make_floor_plan
from skboostrange.datasets._leader import (
    LEADER_SITUATION_NAMES,
    LEADER_SITUATIONS,
    load_pedestrian_tracks,
    make_leader_tracks,
)
from skboostrange.datasets._people import (
    LEG_TRACKER_BAGS,
    PEOPLE_SENSORS,
    load_leg_tracker,
    make_people_scans,
)
from skboostrange.datasets._noise import add_people_to_scans, perturb_scans
from skboostrange.datasets._places import IPA_MAPS, load_ipa_map

__all__ = [
    "get_data_home",
    "make_floor_plans",
    "IPA_MAPS",
    "load_ipa_map",
    "make_floor_plan",
    "LEG_TRACKER_BAGS",
    "PEOPLE_SENSORS",
    "load_leg_tracker",
    "make_people_scans",
    "perturb_scans",
    "add_people_to_scans",
    "LEADER_SITUATIONS",
    "LEADER_SITUATION_NAMES",
    "load_pedestrian_tracks",
    "make_leader_tracks",
]
