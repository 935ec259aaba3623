"""The dense study's second calibration: the mean φ at which the crystal-plus-fluid start has its
fluid at the thesis's φ ≈ 0.50 (Fig. 4.12c), found from the start's geometry."""
from __future__ import annotations

import math

import pytest

from granflow.builders.packing import fcc_slab
from granflow.builders.shear_cell import start_fluid_phi
from granflow.config import load_case
from granflow.reproduction.dense import fluid_density_phi


def _fluid_phi_by_hand(phi_mean: float) -> float:
    """The DB7 start's fluid φ counted directly: N − (slab sites) spheres of the σ of the mean
    φ, over the gap less the slab's centre span and one diameter."""
    N, L, H = 9679, 1.0, 0.5
    sigma = (6 * phi_mean * L * L * H / (math.pi * N)) ** (1 / 3)
    sites, _, _ = fcc_slab((L, L), sigma, 0.26, 0.45, 0.62, "100")
    span = sites[:, 2].max() - sites[:, 2].min()
    return (N - len(sites)) * math.pi * sigma ** 3 / 6 / (L * L * (H - span - sigma))


def test_the_calibrated_start_has_its_fluid_at_the_thesis_density():
    phi = fluid_density_phi()
    assert 0.547 < phi < 0.56
    assert _fluid_phi_by_hand(phi) == pytest.approx(0.50, abs=2e-4)
    # between the hard-sphere freezing (0.494) and melting (0.545) densities: a fluid that can
    # coexist with the crystal, which the case files' φ 0.547 (fluid 0.4917) does not give
    assert _fluid_phi_by_hand(0.547) == pytest.approx(0.4917, abs=5e-4)


def test_the_calibration_follows_its_target():
    # the case files' mean φ is recovered from the fluid φ its start reports
    assert fluid_density_phi(target=_fluid_phi_by_hand(0.547)) == pytest.approx(0.547, abs=1e-4)
    case = load_case("DB7").with_overrides([f"particles.phi={fluid_density_phi()!r}"])
    ini = case.initial
    assert start_fluid_phi(case.N, case.L, case.sigma, ini.crystal_z, ini.crystal_phi,
                           ini.crystal_orientation) == pytest.approx(0.50, abs=2e-4)
