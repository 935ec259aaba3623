"""Grad's theory of steady uniform shear flow of a dilute binary mixture
(granflow.theory.mixture_shear, docs/physics.md §8.8): the collisional moments against a Monte
Carlo evaluation of the Boltzmann collision integral with Grad distributions, and the steady
state against its one-species closed form, the Navier–Stokes theory of docs/physics.md §8.1,
label symmetry, the tracer limit and the weakly inelastic limit."""
import math

import numpy as np
import pytest

from granflow.theory import T_star
from granflow.theory.mixture import hcs_temperature_ratio, mixture_moments
from granflow.theory.mixture_shear import (
    grad_collisional_moments,
    uniform_shear_mixture,
    uniform_shear_one_species,
)

M = np.array([4.0, 1.0])
D = np.array([1.5, 1.0])
KT = np.array([1.5, 0.8])
N_S = np.array([0.7, 1.3])
ALPHA = np.array([[0.7, 0.8], [0.8, 0.9]])
#: traceless parts of the pressure tensors in units of n_s k T_s, with shear and normal
#: stress differences of both signs and unequal between the species
PI_STAR = np.array([[[0.10, 0.0, -0.20], [0.0, -0.05, 0.0], [-0.20, 0.0, -0.05]],
                    [[-0.06, 0.03, 0.10], [0.03, 0.08, 0.0], [0.10, 0.0, -0.02]]])


def _mc_moment_change(s, t, Pi, rng, n=500_000):
    """Per pair (s, t): samples of the Grad weight difference 4π Θ(g·k)(g·k) × [m_s Π_s:v_s v_s/(2
    n_s kT_s²) + m_t Π_t:v_t v_t/(2 n_t kT_t²)] × Δ(m_s v_s v_s) (the part linear in the Π), with
    Maxwellian velocities at k T_s, k T_t and a uniform contact direction k."""
    vs = rng.normal(size=(n, 3)) * math.sqrt(KT[s] / M[s])
    vt = rng.normal(size=(n, 3)) * math.sqrt(KT[t] / M[t])
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    gk = np.einsum("ij,ij->i", vs - vt, k)
    flux = 4 * np.pi * np.clip(gk, 0, None)
    grad = (M[s] / (2 * N_S[s] * KT[s] ** 2) * np.einsum("ik,kl,il->i", vs, Pi[s], vs)
            + M[t] / (2 * N_S[t] * KT[t] ** 2) * np.einsum("ik,kl,il->i", vt, Pi[t], vt))
    vp = vs - (M[t] / (M[s] + M[t]) * (1 + ALPHA[s, t]) * gk)[:, None] * k
    dm = M[s] * (vp[:, :, None] * vp[:, None, :] - vs[:, :, None] * vs[:, None, :])
    pre = N_S[s] * N_S[t] * ((D[s] + D[t]) / 2) ** 2
    return pre * (flux * grad)[:, None, None] * dm


def test_collisional_moments_match_a_monte_carlo_collision_integral():
    """The part of ∫ m_s V V J_st dV linear in the Π (docs/physics.md (8.8.3)–(8.8.4)) against
    Monte Carlo with 5·10⁵ collisions per pair at unequal masses, sizes, temperatures and α_st:
    every element within 4 standard errors plus 0.3 % of the largest (the standard errors are
    about 2 % of it). The Π part is large here (a third of the Maxwellian part), so a wrong
    coefficient fails."""
    rng = np.random.default_rng(7)
    Pi = PI_STAR * (N_S * KT)[:, None, None]
    J = grad_collisional_moments(N_S, D, M, KT, Pi, ALPHA)
    J0 = grad_collisional_moments(N_S, D, M, KT, np.zeros((2, 3, 3)), ALPHA)
    for s in range(2):
        samples = [_mc_moment_change(s, t, Pi, rng) for t in range(2)]
        mc = sum(x.mean(axis=0) for x in samples)
        se = np.sqrt(sum(x.var(axis=0) / len(x) for x in samples))
        want = J[s] - J0[s]
        scale = np.abs(want).max()
        assert scale > 0.3 * np.abs(J0[s]).max()
        print(s, np.round((mc - want) / scale, 4).tolist(), np.round(se / scale, 4).max())
        assert np.all(np.abs(mc - want) < 4 * se + 3e-3 * scale), (s, mc, want, se)


def test_elastic_identical_spheres_relax_with_the_viscosity_frequency():
    """One species at α = 1: J = −ν Π with ν = (16/5) n σ² √(π k T/m), to rounding."""
    Pi = np.array([0.4 * PI_STAR[0], 0.6 * PI_STAR[0]])  # the same shape for both: Π_s ∝ n_s
    J = grad_collisional_moments([0.4, 0.6], [1.0, 1.0], [2.0, 2.0], [1.3, 1.3], Pi, 1.0)
    nu = 16 / 5 * 1.0 * math.sqrt(math.pi * 1.3 / 2.0)
    np.testing.assert_allclose(J, -nu * Pi, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("alpha", [0.5, 0.8, 0.9, 0.99])
@pytest.mark.parametrize("x1", [0.5, 0.2])
def test_equal_species_give_the_one_species_closed_form(alpha, x1):
    """Two mechanically equal species (any fractions): γ = 1 and T*, a*, P* of the closed form
    (8.8.9), to rounding; and T* φ² independent of φ (the Boltzmann scaling)."""
    one = uniform_shear_one_species(alpha)
    for phi in (0.01, 0.05):
        r = uniform_shear_mixture(phi, [1.0, 1.0], [x1, 1 - x1], [1.0, 1.0], alpha, 2.0)
        assert r.temperature_ratio == pytest.approx(1.0, abs=1e-10)
        assert r.a_star == pytest.approx(one["a_star"], rel=1e-10)
        assert r.T_star * phi ** 2 == pytest.approx(one["T_star_phi2"], rel=1e-10)
        np.testing.assert_allclose(np.diag(r.pressure_star),
                                   [one["P_xx"], one["P_zz"], one["P_zz"]], rtol=1e-10)
        assert r.pressure_star[0, 2] == pytest.approx(one["P_xz"], rel=1e-10)


@pytest.mark.parametrize("alpha", [0.6, 0.8, 0.9, 0.99])
def test_one_species_grad_versus_navier_stokes(alpha):
    """Grad's T* against the Navier–Stokes T* of docs/physics.md §8.1 (Lun et al. 1984) in the
    dilute limit (φ = 10⁻⁶, g0 = 1): their ratio is (β − ζ*)/β exactly, the nonlinear
    (Burnett and beyond) shear-thinning Grad keeps, which → 1 as α → 1 and is 8 % at α = 0.9."""
    phi = 1e-6
    one = uniform_shear_one_species(alpha)
    zeta, beta = 5 / 12 * (1 - alpha ** 2), (1 + alpha) * (3 - alpha) / 4
    lun = float(T_star(phi, alpha, g0=1.0)) * phi ** 2
    assert one["T_star_phi2"] / lun == pytest.approx((beta - zeta) / beta, rel=1e-5)
    assert abs(one["T_star_phi2"] / lun - 1) < 0.9 * (1 - alpha)


def test_swapping_the_labels_inverts_the_ratio():
    """Labels 1 ↔ 2 swapped: γ → 1/γ, the same T*, a* and total pressure tensor; the partial tensors
    swap."""
    a = uniform_shear_mixture(0.02, [2.0, 1.0], [0.3, 0.7], [8.0, 1.0], [[0.8, 0.85], [0.85, 0.9]])
    b = uniform_shear_mixture(0.02, [1.0, 2.0], [0.7, 0.3], [1.0, 8.0], [[0.9, 0.85], [0.85, 0.8]])
    assert a.temperature_ratio * b.temperature_ratio == pytest.approx(1.0, rel=1e-10)
    assert a.T_star == pytest.approx(b.T_star, rel=1e-10)
    assert a.a_star == pytest.approx(b.a_star, rel=1e-10)
    np.testing.assert_allclose(a.pressure_tensors, b.pressure_tensors[::-1], rtol=1e-9, atol=1e-12)
    assert a.temperature_ratio > 1.3  # far from 1, so the check is not trivial


def test_tracer_limit_leaves_the_host_gas_alone():
    """x_1 → 0: species 2 is a one-species gas in uniform shear, k T_2 = m_2 σ_2² a² T*_one
    (8.8.9) at its own density, within 10⁻⁴ at x_1 = 10⁻⁶; the tracer's γ stays finite and
    differs from the homogeneous cooling value (the shear heats the tracer directly)."""
    phi, a, alpha = 0.01, 3.0, 0.8
    r = uniform_shear_mixture(phi, [1.5, 1.0], [1e-6, 1 - 1e-6], [3.0, 1.0], alpha, a)
    one = uniform_shear_one_species(alpha)
    n, _ = mixture_moments(phi, [1.5, 1.0], [1e-6, 1 - 1e-6])
    phi2 = math.pi / 6 * n * (1 - 1e-6)  # the host's own solid fraction
    assert r.kT[1] == pytest.approx(1.0 * 1.0 * a ** 2 * one["T_star_phi2"] / phi2 ** 2, rel=1e-4)
    hcs = hcs_temperature_ratio(phi, [1.5, 1.0], [1e-6, 1 - 1e-6], [3.0, 1.0], alpha, chi=1.0)
    assert r.temperature_ratio > hcs + 0.05 > 1.05


def test_weak_dissipation_limit():
    """α → 1: γ → 1 with γ − 1 linear in 1 − α (slope about 2.6 for equal sizes and m_1/m_2 = 4,
    larger than the 1.4 of homogeneous cooling), and a* → 0 as √(1 − α)."""
    slopes, ratios = [], []
    for alpha in (0.999, 0.9999):
        r = uniform_shear_mixture(0.01, [1.0, 1.0], [0.5, 0.5], [4.0, 1.0], alpha)
        slopes.append((r.temperature_ratio - 1) / (1 - alpha))
        ratios.append(r.a_star / math.sqrt(1 - alpha))
    assert slopes[0] == pytest.approx(slopes[1], rel=2e-3)
    assert 2.0 < slopes[1] < 3.5
    assert ratios[0] == pytest.approx(ratios[1], rel=2e-3)


def test_elastic_like_pairs_with_inelastic_unlike_pairs_have_a_steady_state():
    """α_11 = α_22 = 1 with α_12 = 0.8: only unlike collisions dissipate, and the steady state
    exists (γ finite, a* > 0); its γ differs from that of α = 0.8 for every pair."""
    r = uniform_shear_mixture(0.01, [1.0, 1.0], [0.5, 0.5], [4.0, 1.0], [[1.0, 0.8], [0.8, 1.0]])
    full = uniform_shear_mixture(0.01, [1.0, 1.0], [0.5, 0.5], [4.0, 1.0], 0.8)
    assert r.a_star > 0 and r.temperature_ratio > 1
    assert abs(r.temperature_ratio / full.temperature_ratio - 1) > 0.02


def test_steady_state_satisfies_every_moment_balance():
    """The returned partial pressure tensors make a(δ_kx P_zl + δ_lx P_zk) = J_kl for every
    element of both species (docs/physics.md (8.8.1)), to rounding, at unequal α_st."""
    phi, a = 0.03, 1.7
    d, x, m = [2.0, 1.0], [0.4, 0.6], [5.0, 1.0]
    alpha = [[0.7, 0.8], [0.8, 0.95]]
    r = uniform_shear_mixture(phi, d, x, m, alpha, a)
    n, _ = mixture_moments(phi, d, x)
    ns = n * np.asarray(x)
    Pi = r.pressure_tensors - (ns * r.kT)[:, None, None] * np.eye(3)
    J = grad_collisional_moments(ns, d, m, r.kT, Pi, alpha)
    for s in range(2):
        P = r.pressure_tensors[s]
        lhs = np.zeros((3, 3))
        lhs[0, :] += a * P[2, :]
        lhs[:, 0] += a * P[:, 2]
        np.testing.assert_allclose(lhs, J[s], atol=1e-9 * np.abs(J[s]).max())
    assert r.pressure_star[0, 2] < 0 and r.pressure_star[0, 0] > 1 > r.pressure_star[2, 2]


@pytest.mark.parametrize("kwargs, match", [
    ({"restitution": 1.0}, "alpha < 1"),
    ({"restitution": [[0.9, 1.1], [1.1, 0.9]]}, "alpha <= 1"),
    ({"shear_rate": 0.0}, "shear_rate"),
    ({"fractions": [1.0, 0.0]}, "both species"),
    ({"phi": 0.0}, "phi"),
    ({"diameters": [1.0, 1.0, 1.0], "fractions": [0.3, 0.3, 0.4]}, "binary"),
])
def test_bad_input_is_named(kwargs, match):
    args = {"phi": 0.01, "diameters": [1.0, 1.0], "fractions": [0.5, 0.5],
            "masses": [2.0, 1.0], "restitution": 0.9}
    args.update(kwargs)
    masses = args.pop("masses")
    with pytest.raises(ValueError, match=match):
        uniform_shear_mixture(masses=masses if len(args["diameters"]) == 2 else [1.0] * 3,
                              **args)
