"""The papers' experiments as functions; ``python -m skboostrange.experiments`` runs them."""

from skboostrange.experiments._report import ExperimentReport
from skboostrange.experiments._leader import run_leader_experiment
from skboostrange.experiments._places import run_places_experiment
from skboostrange.experiments._people import (
    heuristic_people_detector,
    run_people_experiment,
)

__all__ = [
    "ExperimentReport",
    "run_leader_experiment",
    "run_places_experiment",
    "heuristic_people_detector",
    "run_people_experiment",
]
