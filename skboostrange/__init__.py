"""skboostrange: AdaBoost for 2D laser range data, compatible with scikit-learn.

The top level holds what a user builds a model from: the estimators, the feature
transformers, the data model (scans, segments, maps), the readers and loaders, and
the generators of labelled data. Constants, the streaming readers and the helpers stay
in their subpackages (:mod:`skboostrange.scans`, :mod:`skboostrange.maps`,
:mod:`skboostrange.features`, :mod:`skboostrange.datasets`,
:mod:`skboostrange.ensemble`). The papers' experiments
(:mod:`skboostrange.experiments`) and the plots (:mod:`skboostrange.plotting`) are
imported only when used, so ``import skboostrange`` loads neither them nor matplotlib.
"""

import importlib

from skboostrange import datasets, ensemble, features, maps, model_selection, pretrained, scans
from skboostrange._detect import (PeopleDetector, beam_step_for, detect_people,
                                  iter_detect_people, thin_beams)
from skboostrange.datasets import (
    add_people_to_scans,
    get_data_home,
    load_ipa_map,
    load_leg_tracker,
    load_pedestrian_tracks,
    make_floor_plan,
    make_floor_plans,
    make_leader_tracks,
    make_people_scans,
    perturb_scans,
)
from skboostrange.ensemble import (
    AdaBoostM2,
    AutoContextClassifier,
    GentleTreeBoost,
    SequentialDecisionList,
    StumpAdaBoost,
    ViolaJonesBoost,
    contribution_ratio,
)
from skboostrange.features import LeaderTrackFeatures, PlaceScanFeatures, SegmentFeatures
from skboostrange.labelling import classify_places, iter_classify_places, label_map
from skboostrange.maps import LabelledMap, load_labelled_map
from skboostrange.model_selection import leave_one_domain_out
from skboostrange.pretrained import load_model, load_pretrained
from skboostrange.scans import (
    LaserScans,
    Segments,
    label_segments,
    read_carmen_log,
    read_rosbag,
    read_scan_csv,
    segment_scans,
    write_scan_csv,
)

__version__ = "0.1.0"

__all__ = [
    # estimators
    "StumpAdaBoost",
    "GentleTreeBoost",
    "AutoContextClassifier",
    "ViolaJonesBoost",
    "SequentialDecisionList",
    "AdaBoostM2",
    "contribution_ratio",
    # feature transformers
    "SegmentFeatures",
    "PlaceScanFeatures",
    "LeaderTrackFeatures",
    # data model and segmentation
    "LaserScans",
    "Segments",
    "segment_scans",
    "label_segments",
    "LabelledMap",
    # readers and writers
    "read_rosbag",
    "read_carmen_log",
    "read_scan_csv",
    "write_scan_csv",
    "load_labelled_map",
    # loaders of the recorded data
    "get_data_home",
    "load_leg_tracker",
    "load_ipa_map",
    "load_pedestrian_tracks",
    # generators
    "make_people_scans",
    "make_floor_plan",
    "make_floor_plans",
    "perturb_scans",
    "add_people_to_scans",
    "make_leader_tracks",
    # robot output: detections and place labels
    "detect_people",
    "iter_detect_people",
    "PeopleDetector",
    "beam_step_for",
    "thin_beams",
    "label_map",
    "classify_places",
    "iter_classify_places",
    # validation across domains and the shipped models
    "leave_one_domain_out",
    "load_pretrained",
    "load_model",
]

# imported on first use: ``skboostrange.experiments``, ``skboostrange.plotting``
_LAZY_SUBMODULES = ("experiments", "plotting")

# names the top level exported before it was slimmed down -> their subpackage; they
# still resolve, with a FutureWarning
_MOVED = {
    "ExperimentReport": "experiments",
    "run_people_experiment": "experiments",
    "run_places_experiment": "experiments",
    "run_leader_experiment": "experiments",
    "heuristic_people_detector": "experiments",
    "plot_place_map": "plotting",
    "IPA_CLASS_VALUES": "maps",
    "read_image": "maps",
    "SEGMENT_FEATURE_NAMES": "features",
    "segment_features": "features",
    "iter_rosbag": "scans",
    "rosbag_topics": "scans",
    "iter_carmen_log": "scans",
    "iter_scan_csv": "scans",
    "IPA_MAPS": "datasets",
    "LEG_TRACKER_BAGS": "datasets",
    "LEADER_SITUATIONS": "datasets",
}


def __getattr__(name):
    if name in _LAZY_SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _MOVED:
        import warnings

        where = f"{__name__}.{_MOVED[name]}"
        warnings.warn(
            f"skboostrange.{name} is no longer exported by the top level; import it from "
            f"{where} (the top-level name will be removed).", FutureWarning, stacklevel=2)
        return getattr(importlib.import_module(where), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY_SUBMODULES))
