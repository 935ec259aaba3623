"""Analyses with freud's contract: parameters in ``__init__``, ``compute(...)`` returns self,
results are properties with documented shapes."""
from .profiles import SliceProfiles, cap_fraction

__all__ = ["SliceProfiles", "cap_fraction"]
