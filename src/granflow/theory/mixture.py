"""Equation of state and contact values of hard-sphere mixtures (Boublík–Mansoori–Carnahan–
Starling–Leland, BMCSL).

A mixture of species s with diameters σ_s [m] and number fractions x_s (Σ x_s = 1) at total
solid fraction φ = (π/6) n Σ x_s σ_s³ has the moments ξ_k = (π/6) n Σ_s x_s σ_s^k [m^(k-3)]
(ξ_3 = φ). With one species every function here reduces to Carnahan–Starling.

References: T. Boublík, J. Chem. Phys. 53, 471 (1970); G. A. Mansoori, N. F. Carnahan,
K. E. Starling & T. W. Leland, J. Chem. Phys. 54, 1523 (1971); contact values E. W. Grundke &
D. Henderson, Mol. Phys. 24, 269 (1972), L. L. Lee & D. Levesque, Mol. Phys. 26, 1351 (1973).

Kinetic theory of the mixture with those contact values (docs/physics.md §4.6, §8.7): the Enskog
collision rates per species pair (Chapman & Cowling 1970, ch. 16; for inelastic spheres
V. Garzó & J. W. Dufty, Phys. Rev. E 60, 5706 (1999)) and the partial cooling rates and
temperature ratio of the homogeneous cooling state of smooth inelastic spheres with Maxwellian
distributions at the partial temperatures (Garzó & Dufty 1999).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["bmcsl_compressibility", "bmcsl_contact_values", "bmcsl_scaled_contact",
           "enskog_collision_rates",
           "enskog_tracer_diffusion", "hcs_temperature_ratio", "mixture_moments",
           "partial_cooling_rates"]


def _species(phi, diameters, fractions) -> tuple[float, np.ndarray, np.ndarray]:
    phi = float(phi)
    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    x = np.atleast_1d(np.asarray(fractions, dtype=float))
    if d.shape != x.shape:
        raise ValueError(f"{d.size} diameters but {x.size} number fractions")
    if not (0.0 <= phi < 1.0):
        raise ValueError(f"phi = {phi:g}: needs 0 <= phi < 1")
    if np.any(d <= 0) or np.any(x < 0) or not np.isclose(x.sum(), 1.0):
        raise ValueError("diameters must be > 0 and number fractions ≥ 0 summing to 1")
    return phi, d, x


def mixture_moments(phi, diameters, fractions) -> tuple[float, np.ndarray]:
    """(n, ξ) of a mixture: number density n = φ / ((π/6) Σ x_s σ_s³) [1/m³] and the moments
    ξ_k = (π/6) n Σ_s x_s σ_s^k, k = 0…3, (4,) (ξ_3 = φ).
    """
    phi, d, x = _species(phi, diameters, fractions)
    n = phi / (np.pi / 6 * np.sum(x * d ** 3))
    xi = np.array([np.pi / 6 * n * np.sum(x * d ** k) for k in range(4)])
    return float(n), xi


def bmcsl_compressibility(phi, diameters, fractions) -> float:
    """Compressibility factor Z = P/(n k T) of a hard-sphere mixture, BMCSL:

        P/(k T) = (6/π) [ξ_0/(1 - ξ_3) + 3 ξ_1 ξ_2/(1 - ξ_3)² + (3 - ξ_3) ξ_2³/(1 - ξ_3)³]

    (dimensionless; Z = (1 + φ + φ² - φ³)/(1 - φ)³ for one species). Within about 1 % of
    simulations of fluid binary mixtures of moderate size ratio.
    """
    n, xi = mixture_moments(phi, diameters, fractions)
    z3 = xi[3]
    p = 6 / np.pi * (xi[0] / (1 - z3) + 3 * xi[1] * xi[2] / (1 - z3) ** 2
                     + (3 - z3) * xi[2] ** 3 / (1 - z3) ** 3)
    return float(p / n)


def bmcsl_contact_values(phi, diameters, fractions) -> np.ndarray:
    """Pair correlations at contact g_st(σ_st⁺), (S, S), consistent with BMCSL:

        g_st = 1/(1 - ξ_3) + 3 ξ_2 q_st/(1 - ξ_3)² + 2 ξ_2² q_st²/(1 - ξ_3)³,
        q_st = σ_s σ_t/(σ_s + σ_t),

    whose virial, Z = 1 + (2π/3) n Σ_st x_s x_t σ_st³ g_st with σ_st = (σ_s + σ_t)/2, is
    :func:`bmcsl_compressibility` exactly (one species: the Carnahan–Starling g0).
    """
    _, d, _ = _species(phi, diameters, fractions)
    _, xi = mixture_moments(phi, diameters, fractions)
    z3, z2 = xi[3], xi[2]
    q = d[:, None] * d[None, :] / (d[:, None] + d[None, :])
    return 1 / (1 - z3) + 3 * z2 * q / (1 - z3) ** 2 + 2 * z2 ** 2 * q ** 2 / (1 - z3) ** 3


def bmcsl_scaled_contact(phi, diameters) -> float:
    """The contact value of the contact-scaled g(r/σ_ij) of N spheres with the diameters
    σ_i (N,) [m] (each sphere a component of fraction 1/N), BMCSL:

        ḡ = Σ_{i≠j} σ_ij³ g_ij / Σ_{i≠j} σ_ij³,   g_ij of :func:`bmcsl_contact_values`

    the σ_ij³-weighted mean of the pair contact values, the one that enters the virial
    pressure Z = 1 + (2π/3) n ⟨σ_ij³⟩ ḡ (docs/physics.md §5.2). The pair sums are products of
    the moments M_k = Σ σ_i^k (g_ij is a quadratic in q_ij = σ_i σ_j/(σ_i + σ_j) and σ_ij³ q_ij,
    σ_ij³ q_ij² are polynomials), so no N × N matrix is formed. One size: Carnahan–Starling.
    """
    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    N = d.size
    if N < 2 or np.any(d <= 0):
        raise ValueError("diameters must be ≥ 2 values > 0")
    x = np.full(N, 1.0 / N)
    _, xi = mixture_moments(phi, d, x)
    z3, z2 = xi[3], xi[2]
    M = [float(np.sum(d ** k)) for k in range(6)]
    # Σ_{i≠j} of σ_ij³, σ_ij³ q_ij, σ_ij³ q_ij² (all ordered pairs minus the diagonal)
    S0 = (2 * N * M[3] + 6 * M[1] * M[2]) / 8 - M[3]
    S1 = (2 * M[1] * M[3] + 2 * M[2] ** 2) / 8 - M[4] / 2
    S2 = M[2] * M[3] / 4 - M[5] / 4
    return float(1 / (1 - z3) + 3 * z2 / (1 - z3) ** 2 * S1 / S0
                 + 2 * z2 ** 2 / (1 - z3) ** 3 * S2 / S0)


def _per_species(name: str, value, S: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    a = np.full(S, float(a)) if a.ndim == 0 else a
    if a.shape != (S,) or np.any(a <= 0):
        raise ValueError(f"{name} must be > 0, one value or one per species ({S}), got {value!r}")
    return a


def _pair_matrix(name: str, value, S: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    a = np.full((S, S), float(a)) if a.ndim == 0 else a
    if a.shape != (S, S) or not np.allclose(a, a.T):
        raise ValueError(f"{name} must be one value or a symmetric ({S}, {S}) matrix")
    return a


def _contact(phi, diameters, fractions, chi) -> np.ndarray:
    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    if chi is None:
        return bmcsl_contact_values(phi, diameters, fractions)
    return _pair_matrix("chi", chi, d.size)


def enskog_collision_rates(phi, diameters, fractions, masses, kT,
                           chi: ArrayLike | None = None) -> np.ndarray:
    """Collisions per unit volume and time between species s and t, (S, S) symmetric
    [1/(m³ s)] (docs/physics.md (4.6.1)).

    Enskog's rate (Chapman & Cowling 1970, ch. 16) for Maxwellian species at temperatures T_s
    (k T_s [J]; equal in equilibrium) is the flux of pairs at contact, n_s n_t χ_st σ_st²
    ∫ dk̂ Θ(g·k̂) (g·k̂) = n_s n_t χ_st σ_st² π ⟨g⟩, with ⟨g⟩ = √(8 (k T_s/m_s + k T_t/m_t)/π):

        ν_st = n_s n_t σ_st² χ_st √(8π (k T_s/m_s + k T_t/m_t))          (s ≠ t)
        ν_ss = ½ n_s² σ_s² χ_ss √(16π k T_s/m_s) = 2 n_s² σ_s² χ_ss √(π k T_s/m_s)

    The ½ counts each like pair once. In equilibrium k T_s/m_s + k T_t/m_t = k T/μ_st with
    μ_st = m_s m_t/(m_s + m_t). Every collision is one entry: the total rate is Σ_{s≤t} ν_st, and
    a sphere of species s collides (1 + δ_st) ν_st/n_s times per unit time with species t. One
    species: n ν/2 per particle gives (4.5.3).

    Parameters
    ----------
    phi : float
        Total solid fraction.
    diameters, fractions : array_like, (S,)
        σ_s [m] and number fractions x_s (Σ x_s = 1); σ_st = (σ_s + σ_t)/2.
    masses : array_like, (S,)
        m_s [kg].
    kT : float or array_like (S,)
        k T [J], one value or the partial temperatures k T_s.
    chi : float or (S, S), optional
        Contact values χ_st; default :func:`bmcsl_contact_values` (χ = 1: the Boltzmann gas).
    """
    _, d, x = _species(phi, diameters, fractions)
    S = d.size
    m = _per_species("masses", masses, S)
    kTs = _per_species("kT", kT, S)
    n, _ = mixture_moments(phi, d, x)
    ns = n * x
    s = (d[:, None] + d[None, :]) / 2
    g = _contact(phi, d, x, chi)
    w = kTs / m
    nu = ns[:, None] * ns[None, :] * s ** 2 * g * np.sqrt(8 * np.pi * (w[:, None] + w[None, :]))
    return nu * np.where(np.eye(S, dtype=bool), 0.5, 1.0)


def enskog_tracer_diffusion(phi, diameters, fractions, masses, kT,
                            chi: ArrayLike | None = None) -> np.ndarray:
    """Self-diffusion coefficient D_s [m²/s] of a tagged sphere of each species s in an
    elastic mixture, (S,), Chapman–Enskog first approximation (docs/physics.md §7.3):

        1/D_s = Σ_t x_t / 𝒟_st,     n 𝒟_st = 3/(8 σ_st² χ_st) · √(k T/(2π μ_st)),

    μ_st = m_s m_t/(m_s + m_t), σ_st = (σ_s + σ_t)/2, n the total number density. 𝒟_st is the
    binary diffusion coefficient of rigid elastic spheres (Chapman & Cowling 1970, ch. 10;
    ch. 16 for Enskog's χ_st); a tagged s sphere collides with each species t as a tracer
    would, so its resistances add (Blanc's law, exact in the first approximation). One
    species: D = 3 √(kT/(π m))/(8 n σ² χ) (the Enskog D_E of docs/physics.md §7.1). Higher Sonine
    approximations raise D by a few per cent.

    Parameters as for :func:`enskog_collision_rates`; ``kT`` one value [J].
    """
    _, d, x = _species(phi, diameters, fractions)
    S = d.size
    m = _per_species("masses", masses, S)
    kT = float(kT)
    n, _ = mixture_moments(phi, d, x)
    s = (d[:, None] + d[None, :]) / 2
    g = _contact(phi, d, x, chi)
    mu = m[:, None] * m[None, :] / (m[:, None] + m[None, :])
    nD = 3.0 / (8.0 * s ** 2 * g) * np.sqrt(kT / (2 * np.pi * mu))
    return 1.0 / (n * np.sum(x[None, :] / nD, axis=1))


def partial_cooling_rates(phi, diameters, fractions, masses, kT, restitution,
                          chi: ArrayLike | None = None) -> np.ndarray:
    """Partial cooling rates ζ_s = -(d ln T_s/dt)_coll of smooth inelastic spheres, (S,) [1/s]
    (docs/physics.md (8.7.1)).

    With Maxwellians at the partial temperatures T_s (Garzó & Dufty 1999, Phys. Rev. E 60, 5706, in
    their leading Sonine approximation) and v_s² = 2 k T_s/m_s,

        ζ_s = Σ_t (8/3) √(2π) n_t χ_st σ_st² μ_ts (1 + α_st) √(k T_s/m_s + k T_t/m_t)
                  × [1 - (μ_ts/2) (1 + α_st) (1 + m_s T_t/(m_t T_s))],   μ_ts = m_t/(m_s + m_t)

    (derived in docs/physics.md §8.7). One species: ζ = (4/3)√π n χ σ² (1 - α²) √(kT/m) =
    (1 - α²) f_c/3, the cooling rate of Haff's law (docs/physics.md §8.4). At α = 1 and equal
    temperatures every ζ_s vanishes.

    Parameters
    ----------
    phi, diameters, fractions, masses, kT, chi : as :func:`enskog_collision_rates`
        (phi = 0 with chi = 1 is not allowed: give a small phi; ζ ∝ n).
    restitution : float or (S, S)
        Normal restitution α_st (constant).
    """
    _, d, x = _species(phi, diameters, fractions)
    S = d.size
    m = _per_species("masses", masses, S)
    kTs = _per_species("kT", kT, S)
    alpha = _pair_matrix("restitution", restitution, S)
    n, _ = mixture_moments(phi, d, x)
    ns = n * x
    s = (d[:, None] + d[None, :]) / 2
    g = _contact(phi, d, x, chi)
    mu_ts = m[None, :] / (m[:, None] + m[None, :])  # [s, t] = m_t/(m_s + m_t)
    w = kTs / m
    ratio = (m[:, None] * kTs[None, :]) / (m[None, :] * kTs[:, None])  # m_s T_t/(m_t T_s)
    term = (8 / 3 * np.sqrt(2 * np.pi) * ns[None, :] * g * s ** 2 * mu_ts * (1 + alpha)
            * np.sqrt(w[:, None] + w[None, :]) * (1 - 0.5 * mu_ts * (1 + alpha) * (1 + ratio)))
    return term.sum(axis=1)


def hcs_temperature_ratio(phi, diameters, fractions, masses, restitution,
                          chi: ArrayLike | None = None) -> float:
    """γ = T_1/T_2 of a binary mixture in the homogeneous cooling state (docs/physics.md
    (8.7.2)): the root of ζ_1(γ) = ζ_2(γ) (:func:`partial_cooling_rates`), the condition that
    the ratio stays constant while both temperatures decay (Garzó & Dufty 1999). Dimensionless;
    independent of the overall temperature.

    ``phi`` sets the densities and the BMCSL χ_st; as φ → 0 the ratio tends to the Boltzmann
    (low-density) value, which ``chi=1`` gives at any φ. Equal species, or α = 1, give γ = 1.
    """
    from scipy.optimize import brentq

    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    if d.size != 2:
        raise ValueError("the temperature ratio is for a binary mixture (two species)")

    def f(log_gamma: float) -> float:
        z = partial_cooling_rates(phi, diameters, fractions, masses,
                                  [np.exp(log_gamma), 1.0], restitution, chi)
        return float(z[0] - z[1])

    a, b = -np.log(1e3), np.log(1e3)
    if f(a) * f(b) > 0:
        raise ValueError("no temperature ratio in [1e-3, 1e3] makes the cooling rates equal")
    return float(np.exp(brentq(f, a, b, xtol=1e-14, rtol=1e-13)))
