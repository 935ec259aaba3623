"""Kinetic theory of granular flows: g0 forms, steady simple shear, self-diffusion.

Pure numpy functions, each documenting its formula, units and reference
(SPEC.md §4.4–4.5, §5, §8). T is the granular temperature per unit mass;
starred quantities are dimensionless (T* = T/(sigma gamma)², D* = D/(sigma² gamma),
S* = S/(rho_s sigma² gamma²)).

Note: ``granflow.theory.g0`` is the dispatcher function; the individual forms
live in the submodule, importable as ``from granflow.theory.g0 import goldshtein``.
"""

from .g0 import (
    G0_MODELS,
    carnahan_starling,
    g0,
    goldshtein,
    lun_savage,
    ma_ahmadi,
    torquato,
)
from .shear import (
    D_star,
    Gamma_star,
    S_xz_star,
    T_star,
    bulk_viscosity,
    collision_frequency,
    compressibility_factor,
    dissipation_rate,
    haff_temperature,
    haff_time,
    kinetic_viscosity,
    mean_free_time,
    number_density,
    p_star,
    pressure,
    self_diffusion,
    shear_viscosity,
    sigma_from_N,
    vacf_decay_rate,
    viscosity_ratio,
)
from .table import format_theory_table, theory_table

__all__ = [
    "G0_MODELS",
    "D_star",
    "Gamma_star",
    "S_xz_star",
    "T_star",
    "bulk_viscosity",
    "carnahan_starling",
    "collision_frequency",
    "compressibility_factor",
    "dissipation_rate",
    "format_theory_table",
    "g0",
    "goldshtein",
    "haff_temperature",
    "haff_time",
    "kinetic_viscosity",
    "lun_savage",
    "ma_ahmadi",
    "mean_free_time",
    "number_density",
    "p_star",
    "pressure",
    "self_diffusion",
    "shear_viscosity",
    "sigma_from_N",
    "theory_table",
    "torquato",
    "vacf_decay_rate",
    "viscosity_ratio",
]
