"""Kinetic theory of granular flows: g0 forms, steady simple shear, self-diffusion.

Pure numpy functions, each documenting its formula, units and reference
(docs/physics.md §4.4–4.5, §5, §8; uniform shear of a dilute binary mixture in §8.8; the
effective restitution of the velocity-dependent law in docs/physics.md §8.6). T is the
granular temperature per unit mass; starred quantities are dimensionless
(T* = T/(sigma gamma)², D* = D/(sigma² gamma), S* = S/(rho_s sigma² gamma²)).

Note: ``granflow.theory.g0`` is the dispatcher function; the individual forms
live in the submodule, importable as ``from granflow.theory.g0 import goldshtein``.
"""

from .effective import (
    EffectiveRestitution,
    collision_averages,
    effective_restitution,
    effective_restitution_at,
)
from .g0 import (
    G0_MODELS,
    carnahan_starling,
    g0,
    goldshtein,
    lun_savage,
    ma_ahmadi,
    torquato,
)
from .hard_sphere import (
    YEH_HUMMER_XI,
    enskog_correction,
    hard_sphere_self_diffusion,
    speedy_ratio,
    yeh_hummer_shift,
)
from .mixture import (
    bmcsl_compressibility,
    bmcsl_contact_values,
    bmcsl_scaled_contact,
    enskog_collision_rates,
    enskog_tracer_diffusion,
    hcs_temperature_ratio,
    mixture_moments,
    partial_cooling_rates,
)
from .mixture_shear import (
    UniformShearMixture,
    grad_collisional_moments,
    uniform_shear_mixture,
    uniform_shear_one_species,
)
from .segregation import jenkins_yoon_mass_ratio, predicted_direction, pressure_slopes
from .shear import *  # noqa: F403 -- the shear-flow functions, listed once in shear.__all__
from .shear import __all__ as _SHEAR_NAMES
from .table import format_theory_table, theory_table

# The shear-flow names are listed once, in shear.__all__, and appended here.
__all__ = [
    "EffectiveRestitution",
    "UniformShearMixture",
    "G0_MODELS",
    "YEH_HUMMER_XI",
    "bmcsl_compressibility",
    "bmcsl_contact_values",
    "bmcsl_scaled_contact",
    "carnahan_starling",
    "collision_averages",
    "effective_restitution",
    "effective_restitution_at",
    "enskog_collision_rates",
    "enskog_tracer_diffusion",
    "jenkins_yoon_mass_ratio",
    "enskog_correction",
    "format_theory_table",
    "g0",
    "goldshtein",
    "grad_collisional_moments",
    "hard_sphere_self_diffusion",
    "hcs_temperature_ratio",
    "lun_savage",
    "ma_ahmadi",
    "mixture_moments",
    "partial_cooling_rates",
    "predicted_direction",
    "pressure_slopes",
    "speedy_ratio",
    "theory_table",
    "torquato",
    "uniform_shear_mixture",
    "uniform_shear_one_species",
    "yeh_hummer_shift",
]
__all__ += _SHEAR_NAMES
