"""Analyses with freud's contract: parameters in ``__init__``, ``compute(...)`` returns self,
results are properties with documented shapes (reading one before ``compute`` raises
:class:`granflow.errors.NotComputedError`)."""
from .collisions import CollisionProfiles
from .diffusion import MSD, VACF, SamplingWarning, UnwrapError, unwrap
from .profiles import LooseCicottiWarning, SliceProfiles, cap_fraction, default_slices
from .rdf import RDF
from .run import RunData
from .signals import THESIS_WAVELET, Periodicity, Scalogram, StressPDF, ridge_frequency
from .steinhardt import Steinhardt, order_series, wigner_3j
from .wall_stress import IMPULSE_DTYPE, WallStress, impulse_record

__all__ = ["CollisionProfiles", "IMPULSE_DTYPE", "LooseCicottiWarning", "MSD", "RDF", "RunData",
           "SamplingWarning", "SliceProfiles", "Steinhardt", "UnwrapError", "VACF", "WallStress",
           "cap_fraction", "default_slices", "impulse_record", "order_series", "unwrap",
           "wigner_3j",
           "Periodicity", "Scalogram", "StressPDF", "THESIS_WAVELET", "ridge_frequency"]
