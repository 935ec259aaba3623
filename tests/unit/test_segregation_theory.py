"""The Jenkins–Yoon segregation criterion (granflow.theory.segregation): its limits, its
derivative against a finite difference of the partial pressures, and one species against the
Carnahan–Starling equation of state."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.theory import (
    bmcsl_contact_values,
    jenkins_yoon_mass_ratio,
    mixture_moments,
    predicted_direction,
    pressure_slopes,
)


def _partial_pressures(phi, d, x, e=1.0):
    """p_s/(kT) of the Enskog mixture, the quantity (4.8.1) differentiates, (S,)."""
    d, x = np.asarray(d, float), np.asarray(x, float)
    n, _ = mixture_moments(phi, d, x)
    s3 = ((d[:, None] + d[None, :]) / 2) ** 3
    g = bmcsl_contact_values(phi, d, x)
    return n * x * (1 + 2 * np.pi / 3 * (1 + e) / 2 * n * (s3 * g) @ x), n


@pytest.mark.parametrize("phi", [0.05, 0.3, 0.55])
@pytest.mark.parametrize("e", [1.0, 0.8])
def test_slopes_are_the_derivative_of_the_partial_pressures(phi, e):
    """q_s = (1/x_s) ∂(p_s/kT)/∂n against a central difference in φ at fixed composition (relative
    step 1e-5: truncation error ~1e-10), to 1e-7."""
    d, x = [1.7, 1.0], [0.3, 0.7]
    h = 1e-5
    p1, n1 = _partial_pressures(phi * (1 + h), d, x, e)
    p0, n0 = _partial_pressures(phi * (1 - h), d, x, e)
    numeric = (p1 - p0) / (n1 - n0) / np.asarray(x)
    assert pressure_slopes(phi, d, x, e) == pytest.approx(numeric, rel=1e-7)


def test_one_species_is_the_carnahan_starling_slope():
    """Equal species: q = d(n Z_CS)/dn = 1 + 8φ − 2φ²... in closed form,
    (1 + 4φ + 4φ² − 4φ³ + φ⁴)/(1 − φ)⁴, and M* = 1."""
    for phi in (0.1, 0.4, 0.5):
        closed = (1 + 4 * phi + 4 * phi ** 2 - 4 * phi ** 3 + phi ** 4) / (1 - phi) ** 4
        q = pressure_slopes(phi, [1.0, 1.0], [0.5, 0.5])
        assert q == pytest.approx([closed, closed], rel=1e-12)
        assert jenkins_yoon_mass_ratio(phi, [1.0, 1.0], [0.5, 0.5]) == pytest.approx(1.0)


def test_dilute_limit_is_the_mass_ratio_one():
    """φ → 0: no collisional pressure, M* → 1. The correction is linear in φ:
    M* − 1 ≈ (4π/3) n Σ_t x_t (σ_Lt³ − σ_St³) = 6.2 φ at r = 2, 50:50."""
    for phi in (1e-4, 1e-3):
        m = jenkins_yoon_mass_ratio(phi, [2.0, 1.0], [0.5, 0.5])
        slope = 8 / 4.5 * (0.5 * 8 + 0.5 * 1.5 ** 3 - 0.5 * 1.5 ** 3 - 0.5)
        assert m - 1 == pytest.approx(slope * phi, rel=0.02)
    assert jenkins_yoon_mass_ratio(0.0, [2.0, 1.0], [0.5, 0.5]) == 1.0


def test_dense_intruder_limit():
    """A few large spheres (x_L → 0) in a dense bed: the contact terms dominate and
    M* tends to ((1 + r)/2)³ × the ratio of the pair's slope terms; with the BMCSL χ the
    unlike pair's contact value is larger than the like one's, so M* exceeds ((1 + r)/2)³ but
    stays below r³ (equal density sinks). Checked at r = 2, x_L = 1e-4, φ = 0.6."""
    r = 2.0
    m = jenkins_yoon_mass_ratio(0.6, [r, 1.0], [1e-4, 1 - 1e-4])
    assert ((1 + r) / 2) ** 3 < m < r ** 3


def test_directions():
    """Equal mass rises and equal density sinks at r = 1.5 in a dense bed; the order of the
    species matters (the second of a pair sinks where the first rises)."""
    d, x = [1.5, 1.0], [0.5, 0.5]
    assert predicted_direction(0.55, d, x, 1.0) == "rise"
    assert predicted_direction(0.55, d, x, 1.5 ** 3) == "sink"
    m = jenkins_yoon_mass_ratio(0.55, d, x)
    assert jenkins_yoon_mass_ratio(0.55, d[::-1], x) == pytest.approx(1 / m, rel=1e-12)
    with pytest.raises(ValueError, match="binary"):
        jenkins_yoon_mass_ratio(0.3, [1.0, 2.0, 3.0], [0.2, 0.3, 0.5])


def test_values_quoted_in_the_physics_notes():
    """docs/physics.md §4.8 quotes M* for 50:50 mixtures; they are these numbers (3 digits)."""
    quoted = {(1.5, 0.2): 1.67, (1.5, 0.5): 2.18, (1.5, 0.55): 2.24,
              (2.0, 0.2): 2.21, (2.0, 0.5): 3.55, (2.0, 0.55): 3.73}
    for (r, phi), value in quoted.items():
        assert jenkins_yoon_mass_ratio(phi, [r, 1.0], [0.5, 0.5]) == pytest.approx(value, abs=5e-3)
    assert jenkins_yoon_mass_ratio(0.55, [1.5, 1.0], [0.5, 0.5],
                                   temperature_ratio=1.59) == pytest.approx(2.95, abs=5e-3)


def test_unequal_temperatures():
    """The pair temperature (4.8.3): T_L/T_S = 1 is the one-temperature M*; hotter large
    spheres raise M*; in the dilute limit q_s = τ_s, so M* = T_L/T_S exactly (the kinetic
    pressures alone balance the weights); M* solves M* = q_L/q_S at its own masses."""
    d, x = [1.5, 1.0], [0.5, 0.5]
    m1 = jenkins_yoon_mass_ratio(0.4, d, x)
    assert jenkins_yoon_mass_ratio(0.4, d, x, temperature_ratio=1.0 + 1e-12) == pytest.approx(m1)
    assert jenkins_yoon_mass_ratio(0.4, d, x, temperature_ratio=1.5) > m1
    assert jenkins_yoon_mass_ratio(1e-9, d, x, temperature_ratio=1.7) == pytest.approx(1.7, rel=1e-6)
    m = jenkins_yoon_mass_ratio(0.5, d, x, temperature_ratio=2.0)
    q = pressure_slopes(0.5, d, x, temperatures=[2.0, 1.0], masses=[m, 1.0])
    assert q[0] / q[1] == pytest.approx(m, rel=1e-10)
    assert predicted_direction(0.5, d, x, 0.99 * m, temperature_ratio=2.0) == "rise"
    assert predicted_direction(0.5, d, x, 1.01 * m, temperature_ratio=2.0) == "sink"
