"""Kinetic theory of hard-sphere mixtures (granflow.theory.mixture): Enskog collision rates per
species pair, partial cooling rates and the homogeneous-cooling temperature ratio, checked
against their one-species limits and against a Monte Carlo evaluation of the collision
integrals they come from; and the per-species analyses (pair-collision counts, partial g(r),
partial temperatures) against direct counts and the ideal gas."""
import math

import numpy as np
import pytest

from granflow.analysis import PairCollisionRates, PartialRDF, species_temperatures
from granflow.frame import Frame, FrameBox
from granflow.theory import carnahan_starling, collision_frequency
from granflow.theory.mixture import (
    bmcsl_contact_values,
    enskog_collision_rates,
    hcs_temperature_ratio,
    mixture_moments,
    partial_cooling_rates,
)

D = np.array([1.4, 1.0])
X = np.array([0.5, 0.5])
M = np.array([2.0, 1.0])


def _mc_pairs(rng, kT, m, n=2_000_000):
    """Velocities of a species-s and a species-t sphere (Maxwellians at k T_s, k T_t) and a
    uniform contact direction k; the weight 4π Θ(g·k) g·k of the collision integral."""
    vs = rng.normal(size=(n, 3)) * math.sqrt(kT[0] / m[0])
    vt = rng.normal(size=(n, 3)) * math.sqrt(kT[1] / m[1])
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    gk = np.einsum("ij,ij->i", vs - vt, k)
    return vs, k, gk, 4 * np.pi * np.clip(gk, 0, None)


def test_collision_rates_reduce_to_the_one_species_enskog_frequency():
    """One species (or two of equal size and mass): Σ_{s≤t} ν_st = n f_c/2 with
    f_c = 4 n σ² g0 √(π T) of docs/physics.md (4.5.3), to rounding."""
    for phi in (0.1, 0.3):
        n = 6 * phi / math.pi
        want = n * float(collision_frequency(phi, 1.0, 1.0, "cs")) / 2
        assert enskog_collision_rates(phi, [1.0], [1.0], [1.0], 1.0)[0, 0] == pytest.approx(
            want, rel=1e-12)
        nu = enskog_collision_rates(phi, [1.0, 1.0], [0.3, 0.7], [1.0, 1.0], 1.0)
        assert np.triu(nu).sum() == pytest.approx(want, rel=1e-12)


def test_collision_rates_match_a_monte_carlo_collision_flux():
    """ν_st/(n_s n_t χ_st σ_st²) = ∫ dk Θ(g·k) g·k averaged over the two Maxwellians (halved for
    like pairs): Monte Carlo with 2·10⁶ pairs at unequal temperatures, within 0.5 % (its
    standard error is 0.1 %)."""
    rng = np.random.default_rng(1)
    kT = np.array([1.3, 0.7])
    nu = enskog_collision_rates(0.2, D, X, M, kT)
    n, _ = mixture_moments(0.2, D, X)
    chi = bmcsl_contact_values(0.2, D, X)
    s = (D[:, None] + D[None, :]) / 2
    for a, b in ((0, 1), (0, 0), (1, 1)):
        *_, w = _mc_pairs(rng, kT[[a, b]], M[[a, b]])
        flux = w.mean() * (0.5 if a == b else 1.0)
        assert nu[a, b] / (n * n * X[a] * X[b] * chi[a, b] * s[a, b] ** 2) == pytest.approx(
            flux, rel=5e-3)
    assert np.allclose(nu, nu.T)


def test_cooling_rates_match_a_monte_carlo_energy_loss():
    """ζ_s = -2/(3 n_s k T_s) dE_s/dt, with dE_s/dt = Σ_t n_s n_t χ_st σ_st² ⟨∫ dk Θ(g·k) g·k
    ΔE_s⟩ and ΔE_s = ½ m_s (|v_s - μ_ts (1 + α_st)(g·k) k|² - |v_s|²): Monte Carlo over pairs at
    unequal temperatures, sizes, masses and restitutions (2·10⁶ pairs for each of the four pair
    terms) against the closed form, within 4 Monte Carlo standard errors (about 1 % of ζ)."""
    rng = np.random.default_rng(2)
    phi, kT = 0.15, np.array([1.4, 0.8])
    alpha = np.array([[0.7, 0.85], [0.85, 0.95]])
    n, _ = mixture_moments(phi, D, X)
    chi = bmcsl_contact_values(phi, D, X)
    s = (D[:, None] + D[None, :]) / 2
    zeta = partial_cooling_rates(phi, D, X, M, kT, alpha)
    total, var = np.zeros(2), np.zeros(2)
    for a in (0, 1):
        for b in (0, 1):
            vs, k, gk, w = _mc_pairs(rng, kT[[a, b]], M[[a, b]])
            mu = M[b] / (M[a] + M[b])
            dv = -(mu * (1 + alpha[a, b]) * gk)[:, None] * k
            dE = 0.5 * M[a] * np.sum((vs + dv) ** 2 - vs ** 2, axis=1)
            c = -2 * n * X[b] * chi[a, b] * s[a, b] ** 2 / (3 * kT[a])  # per sphere of a
            total[a] += c * np.mean(w * dE)
            var[a] += (c * np.std(w * dE)) ** 2 / len(w)
    assert np.all(np.abs(zeta - total) < 4 * np.sqrt(var)), (zeta, total, np.sqrt(var))
    assert np.all(np.sqrt(var) < 0.01 * np.abs(zeta))


def test_cooling_rate_of_one_species_is_haffs():
    """One species: ζ = (1 - α²) f_c/3 = (4/3)√π n g0 σ² (1 - α²)√(kT/m) (docs/physics.md §8.4),
    to rounding; and no cooling of an elastic mixture at equal temperatures."""
    for phi, a in ((0.1, 0.9), (0.3, 0.7)):
        f_c = float(collision_frequency(phi, 1.0, 1.0, "cs"))
        assert partial_cooling_rates(phi, [1.0], [1.0], [1.0], 1.0, a)[0] == pytest.approx(
            (1 - a * a) * f_c / 3, rel=1e-12)
        n = 6 * phi / math.pi
        assert (1 - a * a) * f_c / 3 == pytest.approx(
            4 / 3 * math.sqrt(math.pi) * n * float(carnahan_starling(phi)) * (1 - a * a),
            rel=1e-12)
    z = partial_cooling_rates(0.3, D, X, M, 1.0, 1.0)
    assert np.allclose(z, 0.0, atol=1e-12)


def test_temperature_ratio_limits():
    """γ = T_1/T_2 in the homogeneous cooling state: 1 for mechanically equal species at any α,
    1 for elastic collisions whatever the masses and sizes, 1/γ when the labels are swapped,
    above 1 and rising with the mass ratio for equal sizes (the heavy species is hotter), the
    low-density value with χ = 1 as φ → 0, and ζ_1 = ζ_2 at the root."""
    assert hcs_temperature_ratio(0.2, [1.0, 1.0], X, [1.0, 1.0], 0.7) == pytest.approx(1.0, abs=1e-9)
    assert hcs_temperature_ratio(0.2, D, [0.3, 0.7], [5.0, 1.0], 1.0) == pytest.approx(1.0, abs=1e-9)
    g = hcs_temperature_ratio(0.1, D, [0.3, 0.7], [3.0, 1.0], 0.8)
    assert hcs_temperature_ratio(0.1, D[::-1], [0.7, 0.3], [1.0, 3.0], 0.8) == pytest.approx(
        1 / g, rel=1e-9)
    ratios = [hcs_temperature_ratio(0.1, [1.0, 1.0], X, [mr, 1.0], 0.8) for mr in (1.5, 2, 4, 10)]
    assert ratios[0] > 1 and np.all(np.diff(ratios) > 0)
    low = hcs_temperature_ratio(1e-8, [2.0, 1.0], X, [8.0, 1.0], 0.8)
    assert low == pytest.approx(hcs_temperature_ratio(0.1, [2.0, 1.0], X, [8.0, 1.0], 0.8,
                                                      chi=1.0), rel=1e-6)
    z = partial_cooling_rates(0.1, D, [0.3, 0.7], [3.0, 1.0], [g, 1.0], 0.8)
    assert z[0] == pytest.approx(z[1], rel=1e-9)
    # nearly elastic: the departure from equipartition is linear in 1 - α
    d1 = hcs_temperature_ratio(0.1, [1.0, 1.0], X, [4.0, 1.0], 0.99) - 1
    d2 = hcs_temperature_ratio(0.1, [1.0, 1.0], X, [4.0, 1.0], 0.98) - 1
    assert d2 / d1 == pytest.approx(2.0, rel=0.03)


def test_pair_collision_counts_and_rates():
    """Counts per unordered species pair equal a direct count; ν = N/(V Δt); the per-particle
    frequency doubles like pairs; windows accumulate and survive a state_dict round trip."""
    rng = np.random.default_rng(3)
    si, sj = rng.integers(0, 3, 500), rng.integers(0, 3, 500)
    pc = PairCollisionRates(3, 8.0).compute(si, sj, 2.0).compute(sj[:100], si[:100], 0.5)
    direct = np.zeros((3, 3))
    for a, b in zip(np.r_[si, sj[:100]], np.r_[sj, si[:100]], strict=True):
        direct[min(a, b), max(a, b)] += 1
    direct = direct + np.triu(direct, 1).T
    np.testing.assert_array_equal(pc.counts, direct)
    np.testing.assert_allclose(pc.rates, direct / (8.0 * 2.5))
    f = pc.frequency_per_particle([10, 20, 30])
    assert f[1, 1] == pytest.approx(2 * direct[1, 1] / (20 * 2.5))
    assert f[0, 2] == pytest.approx(direct[0, 2] / (10 * 2.5))
    again = PairCollisionRates.from_state_dict(pc.state_dict())
    np.testing.assert_array_equal(again.rates, pc.rates)
    with pytest.raises(ValueError, match="species indices"):
        pc.compute([0, 3], [1, 1], 1.0)


def test_species_temperatures():
    """k T_s = m_s ⟨|v - u|²⟩_s/3 about the centre-of-mass velocity u, per species."""
    rng = np.random.default_rng(4)
    sp = np.repeat([0, 1], [300, 500])
    m = np.where(sp == 0, 3.0, 1.0)
    v = rng.normal(size=(800, 3)) / np.sqrt(m)[:, None] + [0.5, -1.0, 2.0]
    T = species_temperatures(v, m, sp)
    u = np.sum(m[:, None] * v, 0) / m.sum()
    for s in (0, 1):
        c = v[sp == s] - u
        assert T[s] == pytest.approx(np.mean(m[sp == s] * np.sum(c * c, 1)) / 3, rel=1e-12)
    assert T == pytest.approx([1.0, 1.0], rel=0.12)  # 900 and 1500 squares


def test_partial_rdf_of_an_ideal_gas_is_one():
    """Uncorrelated points: every g_st(r) is 1 within its Poisson error, like and unlike pairs
    normalised by N_s(N_s - 1) and N_s N_t (six frames of 3000 points, bins of 0.5 from r = 1:
    at least 3700 independent pairs a bin, a standard error below 1.7 %; 8 % is 5 of them)."""
    rng = np.random.default_rng(5)
    L = np.full(3, 20.0)
    sp = np.repeat([0, 1], [1000, 2000])
    p = PartialRDF([1.4, 1.0], sp, r_max=6.0, bins=12)
    for _ in range(6):
        p.compute(Frame(FrameBox(L), rng.random((3000, 3)) * L))
    g = p.rdf[:, :, 2:]
    assert np.allclose(g, 1.0, atol=0.08), g
    assert np.abs(np.mean(g) - 1) < 0.01
    np.testing.assert_array_equal(p.rdf[0, 1], p.rdf[1, 0])
