"""Analyses with one contract (:mod:`granflow.analysis.base`): parameters in ``__init__``,
``compute(...)`` returns self, results are properties with documented shapes (reading one before
``compute`` raises :class:`granflow.errors.NotComputedError`); frame analyses take one
:class:`~granflow.frame.Frame`, trajectory analyses a sequence of them, signal analyses signals
or records; accumulating analyses average over ``compute`` calls until ``reset()``.

Run folders are read by :class:`granflow.io.run_folder.RunFolder`, whose ``frames()`` feed the
frame analyses (:func:`feed`, :func:`series`).
"""
from .base import Analysis, feed, series
from .collisions import CollisionProfiles, PairCollisionRates
from .diffusion import MSD, VACF, SamplingWarning, UnwrapError, unwrap
from .labelling import Labelling
from .mixture import ContactScaledRDF, PartialRDF, species_temperatures
from .profiles import (
    LocalTemperature,
    LooseCiccottiWarning,
    SliceProfiles,
    cap_fraction,
    local_temperature,
    slice_count,
)
from .rdf import RDF
from .segregation import SegregationIndex
from .signals import THESIS_WAVELET, Periodicity, Scalogram, StressPDF, ridge_frequency
from .steinhardt import Steinhardt, order_series, wigner_3j
from .wall_stress import (
    IMPULSE_DTYPE,
    SensorStress,
    WallStress,
    compound_poisson_moments,
    expected_impacts,
    impulse_record,
    sensor_area_for,
)

__all__ = ["Analysis", "CollisionProfiles", "ContactScaledRDF", "IMPULSE_DTYPE", "Labelling",
           "LocalTemperature", "LooseCiccottiWarning", "MSD", "PairCollisionRates", "PartialRDF", "RDF",
           "SamplingWarning", "SegregationIndex", "SensorStress", "SliceProfiles",
           "Steinhardt", "UnwrapError", "VACF", "WallStress", "cap_fraction",
           "compound_poisson_moments", "expected_impacts", "feed", "impulse_record",
           "local_temperature", "order_series", "sensor_area_for", "series", "slice_count",
           "unwrap", "wigner_3j", "Periodicity", "Scalogram", "StressPDF", "THESIS_WAVELET",
           "ridge_frequency", "species_temperatures"]
