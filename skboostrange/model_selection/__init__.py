"""Validation across domains: recordings, sensors, buildings, scenes."""

from skboostrange.model_selection._domain import leave_one_domain_out

__all__ = ["leave_one_domain_out"]
