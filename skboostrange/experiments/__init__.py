"""The papers' experiments as functions; ``python -m skboostrange.experiments`` runs them."""

from skboostrange.experiments._report import ExperimentReport

__all__ = [
    "ExperimentReport",
]
