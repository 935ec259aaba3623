"""Consumers of the event buffer and of periodic samples."""
from .thermo import ThermoObserver

__all__ = ["ThermoObserver"]
