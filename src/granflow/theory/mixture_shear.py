"""Steady simple (uniform) shear flow of a dilute binary mixture of smooth inelastic hard
spheres: the partial temperatures, their ratio γ = T_1/T_2 and the partial pressure tensors
from Grad's moment method for the Boltzmann equation (docs/physics.md §8.8).

Geometry as in the rest of granflow (docs/physics.md, conventions): the mean flow is
u = a z x̂ (x streamwise, z the gradient, y the vorticity direction), a the shear rate [1/s].
Temperatures here are k T_s [J] (energy per particle, as in :mod:`granflow.theory.mixture`);
the engine's per-unit-mass temperature of a mixture is Σ x_s k T_s/m̄ with m̄ = Σ x_s m_s.

Each species s has the Grad (13-moment, here heat-flux-free) distribution

    f_s = f_s,M [1 + m_s Π_s:V V/(2 n_s (k T_s)²)],   Π_s = P_s - n_s k T_s I  (traceless),

with f_s,M the Maxwellian at k T_s. The collisional production of m_s V V is evaluated to
linear order in the Π (docs/physics.md (8.8.2)–(8.8.4)); the steady balance of the second
moments with the shear production then closes, per species, in the temperature ratio alone
(docs/physics.md (8.8.5)–(8.8.8)). This is the method of J. M. Montanero & V. Garzó, Physica A
310, 17 (2002) ("Rheological properties in a low-density granular mixture"), who checked it
against DSMC of the Boltzmann equation; the algebra here is our own (docs/physics.md §8.8 says
how it was checked) and was not compared with their printed equations symbol by symbol.

Written with numpy and a scipy root finder: the whole model is a 2×2 linear solve inside a
one-dimensional root search in ln γ, nothing a library provides ready-made.

Low density only: no collisional transfer of momentum (the Enskog terms of order φ). A χ_st ≠ 1
just rescales the collision rates of each pair; it is not the Enskog theory.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .mixture import _pair_matrix, _per_species, _species, mixture_moments

__all__ = ["UniformShearMixture", "grad_collisional_moments", "uniform_shear_mixture",
           "uniform_shear_one_species"]

_ROOT2PI = np.sqrt(2.0 / np.pi)


def _pair_coefficients(m, kT, alpha):
    """D[s, t], E[s, t]: the coefficients of m_s Π_s:VV/(2 n_s kT_s²) and of the same for t in
    the traceless part of ∫∫ f_s f_t Θ(g·k)(g·k) Δ(m_s V V) per unit m_s σ_st² χ_st n_s n_t,
    docs/physics.md (8.8.3). (S, S) each [m⁵/s⁵].
    """
    w = kT / m  # k T_s/m_s [m²/s²]
    s2 = w[:, None] + w[None, :]  # s² = k T_s/m_s + k T_t/m_t
    c1 = w[:, None] / s2  # share of the s sphere's own velocity spread
    c2 = w[None, :] / s2
    mu = m[None, :] / (m[:, None] + m[None, :])  # μ_ts = m_t/(m_s + m_t)
    K1 = np.pi / 2 * mu * (1 + alpha)
    K2 = np.pi / 12 * mu ** 2 * (1 + alpha) ** 2
    s5 = _ROOT2PI * s2 ** 2.5
    D = s5 * c1 ** 2 * (-32 / 3 * K1 * c2 - 64 / 5 * K1 * c1 + 96 / 5 * K2)
    E = s5 * c2 ** 2 * (-32 / 15 * K1 * c1 + 96 / 5 * K2)
    return D, E


def _relaxation_matrix(n_s, d, m, kT, alpha, chi):
    """A (S, S) [1/s] with traceless collisional production −Σ_t A_st Π_t, docs/physics.md
    (8.8.4).
    """
    S = d.size
    sig2 = ((d[:, None] + d[None, :]) / 2) ** 2
    D, E = _pair_coefficients(m, kT, alpha)
    # per unit Π: m_s n_s n_t σ² χ × coefficient × m/(2 n kT²) of the species that carries Π
    pref = m[:, None] * n_s[:, None] * n_s[None, :] * sig2 * chi
    own = -(pref * D).sum(axis=1) * m / (2 * n_s * kT ** 2)
    cross = -pref * E * (m / (2 * n_s * kT ** 2))[None, :]
    A = cross.copy()
    A[np.arange(S), np.arange(S)] += own
    return A


def grad_collisional_moments(n_s, diameters, masses, kT, Pi, restitution,
                             chi: ArrayLike = 1.0) -> np.ndarray:
    """Collisional production of each species' second moment, J_s = Σ_t ∫ m_s V V J_st[f_s, f_t]
    dV, (S, 3, 3) [Pa/s], for Grad distributions to linear order in the Π (docs/physics.md
    (8.8.2)–(8.8.4)):

        J_s = −ζ_s n_s k T_s I − Σ_t A_st Π_t

    with ζ_s of :func:`granflow.theory.mixture.partial_cooling_rates` (the Maxwellian part) and
    A (S, S) [1/s] from (8.8.4). Elastic identical spheres give J = −ν Π,
    ν = (16/5) n σ² √(π k T/m) (the Grad collision frequency of the shear viscosity).

    Parameters
    ----------
    n_s : array_like, (S,)
        Number densities [1/m³].
    diameters, masses : array_like, (S,)
        σ_s [m], m_s [kg].
    kT : array_like, (S,)
        Partial temperatures k T_s [J].
    Pi : array_like, (S, 3, 3)
        Traceless parts Π_s = P_s − n_s k T_s I of the partial pressure tensors [Pa].
    restitution : float or (S, S)
        α_st. chi : float or (S, S), contact values (1: Boltzmann).
    """
    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    S = d.size
    n_s = _per_species("n_s", n_s, S)
    m = _per_species("masses", masses, S)
    kT = _per_species("kT", kT, S)
    alpha = _pair_matrix("restitution", restitution, S)
    g = _pair_matrix("chi", chi, S)
    Pi = np.asarray(Pi, dtype=float)
    if Pi.shape != (S, 3, 3):
        raise ValueError(f"Pi must have shape ({S}, 3, 3), got {Pi.shape}")
    zeta = _cooling(n_s, d, m, kT, alpha, g)
    A = _relaxation_matrix(n_s, d, m, kT, alpha, g)
    return -(zeta * n_s * kT)[:, None, None] * np.eye(3) - np.einsum("st,tkl->skl", A, Pi)


def _cooling(n_s, d, m, kT, alpha, chi):
    """Partial cooling rates ζ_s [1/s], (S,): docs/physics.md (8.7.1), as
    :func:`granflow.theory.mixture.partial_cooling_rates` but from the densities n_s directly
    (that function takes φ < 1; the collision moments are linear in n and need no bound).
    """
    sig2 = ((d[:, None] + d[None, :]) / 2) ** 2
    mu = m[None, :] / (m[:, None] + m[None, :])  # μ_ts = m_t/(m_s + m_t)
    w = kT / m
    ratio = (m[:, None] * kT[None, :]) / (m[None, :] * kT[:, None])  # m_s T_t/(m_t T_s)
    term = (8 / 3 * np.sqrt(2 * np.pi) * n_s[None, :] * chi * sig2 * mu * (1 + alpha)
            * np.sqrt(w[:, None] + w[None, :]) * (1 - 0.5 * mu * (1 + alpha) * (1 + ratio)))
    return term.sum(axis=1)


@dataclass(frozen=True)
class UniformShearMixture:
    """Steady uniform shear flow of a binary mixture in Grad's approximation
    (:func:`uniform_shear_mixture`; docs/physics.md §8.8). Axes: x flow, z gradient.

    Attributes
    ----------
    temperature_ratio : float
        γ = T_1/T_2.
    kT : ndarray, (2,)
        Partial temperatures k T_s [J] at the given shear rate.
    pressure_tensors : ndarray, (2, 3, 3)
        Partial kinetic pressure tensors P_s [Pa]; P_s,xz < 0 for a > 0.
    kT_mixture : float
        k T = Σ x_s k T_s [J].
    T_star : float
        k T/(m̄ σ_12² a²), m̄ = Σ x_s m_s, σ_12 = (σ_1 + σ_2)/2: for one species the T* =
        T/(σ a)² of docs/physics.md §8.1 (T per unit mass); dimensionless.
    a_star : float
        a/ν_0, ν_0 = (16/5) n σ_12² √(π k T/(2 μ_12)), μ_12 = m_1 m_2/(m_1 + m_2): for one species
        the Grad collision frequency of the shear viscosity; dimensionless.
    pressure_star : ndarray, (3, 3)
        The total P = P_1 + P_2 in units of n k T (so trace 3); P*_xz < 0.
    """

    temperature_ratio: float
    kT: np.ndarray
    pressure_tensors: np.ndarray
    kT_mixture: float
    T_star: float
    a_star: float
    pressure_star: np.ndarray


def _steady_a2(log_gamma, n_s, d, m, alpha, chi):
    """a² [1/s²] each species' energy balance asks for at γ = exp(log_gamma), k T_2 = 1 J:
    (2,), docs/physics.md (8.8.8); and the Π's per unit a (for the final answer).
    """
    kT = np.array([np.exp(log_gamma), 1.0])
    nT = n_s * kT
    zeta = _cooling(n_s, d, m, kT, alpha, chi)
    A = _relaxation_matrix(n_s, d, m, kT, alpha, chi)
    pi_zz = -np.linalg.solve(A, zeta * nT)  # (8.8.5); Π_yy = Π_zz, Π_xx = −2 Π_zz
    q = -np.linalg.solve(A, nT + pi_zz)  # Π_xz = a q, (8.8.6)
    with np.errstate(divide="ignore", invalid="ignore"):
        a2 = -1.5 * zeta * nT / q  # (8.8.7): 2 a Π_s,xz = −3 ζ_s n_s k T_s
    return a2, pi_zz, q, kT


def uniform_shear_mixture(phi, diameters, fractions, masses, restitution, shear_rate=1.0,
                          chi: ArrayLike = 1.0) -> UniformShearMixture:
    """Steady uniform shear flow of a dilute binary mixture of smooth inelastic spheres in
    Grad's approximation (docs/physics.md §8.8; method of Montanero & Garzó, Physica A 310, 17
    (2002)).

    The steady second-moment balances (8.8.5)–(8.8.7) of both species hold at one shear rate
    only if the temperature ratio γ solves (8.8.8), a²_1(γ) = a²_2(γ); γ is found by bracketing
    ln γ in [ln 10⁻³, ln 10³]. The overall temperature then follows from the shear rate:
    k T_s ∝ a² (the Boltzmann gas has no other scale), so T* and a* depend on φ only through
    T* ∝ 1/φ² and not at all (a*).

    Parameters
    ----------
    phi : float
        Total solid fraction (> 0; sets the number densities).
    diameters, fractions, masses : array_like, (2,)
        σ_s [m], number fractions x_s (sum 1), m_s [kg].
    restitution : float or (2, 2)
        Constant normal restitution α_st, 0 < α ≤ 1, at least one pair below 1 (all elastic
        has no steady state: nothing balances the viscous heating).
    shear_rate : float
        a [1/s], > 0.
    chi : float or (2, 2)
        Contact values multiplying each pair's collision rate; 1 (default) is the Boltzmann gas
        the model is derived for.

    Returns
    -------
    UniformShearMixture
    """
    from scipy.optimize import brentq

    phi_, d, x = _species(phi, diameters, fractions)
    if d.size != 2:
        raise ValueError(f"uniform_shear_mixture is for a binary mixture: got {d.size} species")
    if not phi_ > 0:
        raise ValueError(f"phi = {phi_:g}: steady shear needs phi > 0")
    if np.any(x <= 0):
        raise ValueError(f"fractions = {x.tolist()}: both species must be present (x_s > 0)")
    m = _per_species("masses", masses, 2)
    alpha = _pair_matrix("restitution", restitution, 2)
    if np.any(alpha <= 0) or np.any(alpha > 1) or np.all(alpha == 1):
        raise ValueError(f"restitution = {restitution!r}: steady shear needs 0 < alpha <= 1 "
                         "with at least one pair alpha < 1")
    g = _pair_matrix("chi", chi, 2)
    a = float(shear_rate)
    if not a > 0:
        raise ValueError(f"shear_rate = {shear_rate!r}: must be > 0")
    n, _ = mixture_moments(phi_, d, x)
    n_s = n * x

    def f(lg):
        a2, *_ = _steady_a2(lg, n_s, d, m, alpha, g)
        # not log(a²_1/a²_2): where ζ_1 or ζ_2 changes sign one a² passes through 0 and the
        # log would jump there, a false root; this difference is smooth in γ
        return float((a2[0] - a2[1]) / (abs(a2[0]) + abs(a2[1])))

    lo, hi = -np.log(1e3), np.log(1e3)
    if f(lo) * f(hi) > 0:
        raise ValueError("no temperature ratio in [1e-3, 1e3] balances both species")
    lg = brentq(f, lo, hi, xtol=1e-14, rtol=1e-13)
    a2, pi_zz, q, kT = _steady_a2(lg, n_s, d, m, alpha, g)
    if not np.all(a2 > 0):
        raise ValueError("the temperature ratio that balances both species needs a² <= 0: "
                         "no steady shear flow in Grad's approximation for these parameters")
    scale = a * a / a2.mean()  # k T_s ∝ a²: rescale the k T_2 = 1 J solution
    kT = kT * scale
    pi_zz = pi_zz * scale
    pi_xz = q * np.sqrt(scale) * a  # q ∝ √T; Π_xz = a q
    P = np.zeros((2, 3, 3))
    for s in range(2):
        P[s] = np.diag(n_s[s] * kT[s] + np.array([-2 * pi_zz[s], pi_zz[s], pi_zz[s]]))
        P[s, 0, 2] = P[s, 2, 0] = pi_xz[s]
    kT_mix = float(np.sum(x * kT))
    s12 = d.mean()
    mu12 = m[0] * m[1] / m.sum()
    nu0 = 16 / 5 * n * s12 ** 2 * np.sqrt(np.pi * kT_mix / (2 * mu12))
    return UniformShearMixture(
        temperature_ratio=float(kT[0] / kT[1]), kT=kT, pressure_tensors=P, kT_mixture=kT_mix,
        T_star=kT_mix / (float(np.sum(x * m)) * s12 ** 2 * a ** 2), a_star=float(a / nu0),
        pressure_star=P.sum(axis=0) / (n * kT_mix))


def uniform_shear_one_species(restitution) -> dict[str, float]:
    """Grad's steady uniform shear flow of one species of smooth inelastic spheres, closed form
    (docs/physics.md (8.8.9)): with ζ* = (5/12)(1 − α²) and β = (1 + α)(3 − α)/4 (the cooling
    rate and the shear-stress relaxation rate in units of ν = (16/5) n σ² √(π k T/m)),

        a*² = 3 ζ* β²/(2 (β − ζ*)),  P*_zz = P*_yy = 1 − ζ*/β,  P*_xx = 1 + 2ζ*/β,
        P*_xz = −a* P*_zz/β

    (P* = P/(n k T)), and T* = k T/(m σ² a²) = 25π/(9216 φ² a*²). Returns a dict with
    ``a_star``, ``P_xx``, ``P_zz``, ``P_xz`` and ``T_star_phi2`` (= φ² T*).
    """
    alpha = float(restitution)
    if not 0 < alpha < 1:
        raise ValueError(f"restitution = {restitution!r}: steady shear needs 0 < alpha < 1")
    zeta = 5 / 12 * (1 - alpha ** 2)
    beta = (1 + alpha) * (3 - alpha) / 4
    a_star = np.sqrt(1.5 * zeta * beta ** 2 / (beta - zeta))
    P_zz = 1 - zeta / beta
    return {"a_star": float(a_star), "P_xx": 1 + 2 * zeta / beta, "P_zz": P_zz,
            "P_xz": float(-a_star * P_zz / beta),
            "T_star_phi2": float(25 * np.pi / (9216 * a_star ** 2))}
