"""Which species of a bidisperse mixture rises under gravity: the kinetic-theory criterion of
Jenkins & Yoon (Phys. Rev. Lett. 88, 194301 (2002)) for nearly elastic, collisional mixtures at a
common temperature, with the BMCSL contact values of :mod:`granflow.theory.mixture`
(docs/physics.md §4.8).

At the onset of segregation the bed is mixed (uniform number fractions x_s), at one temperature
T, and its weight is carried by the pressure: ∂p/∂z = −ρ g. Each species' own momentum balance
leaves an unbalanced force per particle

    f_s = g [ρ q_s / (n Σ_t x_t q_t) − m_s],    q_s = (1/(x_s k T)) ∂p_s/∂n |_{x, T}

where p_s is the species' partial pressure (kinetic plus collisional transfer, Enskog),

    p_s = n_s T [1 + (2π/3) ((1 + e)/2) n Σ_t x_t σ_st³ χ_st],   σ_st = (σ_s + σ_t)/2    (4.8.1)

(the mass factors of the momentum exchange cancel at equal temperatures). The drag between the
species makes the relative velocity follow f_L − f_S, so the large spheres rise when

    m_L/m_S < M* = q_L/q_S                                                            (4.8.2)

Limits (tested): M* → 1 as φ → 0 (the heavier species sinks, whatever its size); for a dilute
concentration of large spheres in a dense bed with one χ for every pair, M* → ((1 + r)/2)³ with
r = σ_L/σ_S. Spheres of equal material density (m_L/m_S = r³) lie above M* in a dense bed, so the
criterion predicts that they sink (the "reverse Brazil-nut" outcome of a purely collisional
bed); enduring contacts, friction and percolation of the small spheres through the large
(kinetic sieving, Savage & Lun 1988) are outside it.
"""
from __future__ import annotations

import numpy as np

from .mixture import _per_species, _species, mixture_moments


def _contact_and_slope(phi: float, d: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """BMCSL g_st(φ) and its derivative dg_st/dφ at fixed composition, both (S, S).

    With ξ_k = c_k φ (c_k = ξ_k/φ fixed by the composition) and q_st = σ_s σ_t/(σ_s + σ_t),
    g = 1/(1 − ξ3) + 3 ξ2 q/(1 − ξ3)² + 2 ξ2² q²/(1 − ξ3)³ differentiates term by term.
    """
    _, xi = mixture_moments(phi, d, x)
    z2, z3 = xi[2], xi[3]
    c2, c3 = z2 / phi, z3 / phi
    q = d[:, None] * d[None, :] / (d[:, None] + d[None, :])
    w = 1 - z3
    g = 1 / w + 3 * z2 * q / w ** 2 + 2 * z2 ** 2 * q ** 2 / w ** 3
    dg = (c3 / w ** 2 + 3 * q * (c2 / w ** 2 + 2 * z2 * c3 / w ** 3)
          + 2 * q ** 2 * (2 * z2 * c2 / w ** 3 + 3 * z2 ** 2 * c3 / w ** 4))
    return g, dg


def pressure_slopes(phi, diameters, fractions, restitution: float = 1.0,
                    temperatures=None, masses=None) -> np.ndarray:
    """q_s = (1/(x_s k T)) ∂p_s/∂n at fixed composition and temperatures, (S,):

        q_s = τ_s + (4π/3) ε n Σ_t x_t σ_st³ g_st τ_st + (2π/3) ε n φ Σ_t x_t σ_st³ dg_st/dφ τ_st,
        ε = (1 + e)/2,   τ_st = (m_t τ_s + m_s τ_t)/(m_s + m_t)

    (dimensionless; n ∂/∂n = φ ∂/∂φ at fixed composition). τ_s = T_s/T are the species'
    temperatures relative to a reference T (``temperatures``; default all 1, the criterion of
    Jenkins & Yoon) and τ_st the pair's, μ_st⟨g²⟩/3 of two Maxwellians, which sets the momentum a
    pair exchanges (docs/physics.md (4.8.3)); ``masses`` matter only through τ_st. One species
    at τ = 1: q = d(nZ)/dn of the Carnahan–Starling pressure when e = 1.
    """
    phi, d, x = _species(phi, diameters, fractions)
    S = d.size
    tau = np.ones(S) if temperatures is None else _per_species("temperatures", temperatures, S)
    m = np.ones(S) if masses is None else _per_species("masses", masses, S)
    if phi <= 0:
        return tau.copy()
    if not 0 < restitution <= 1:
        raise ValueError(f"restitution = {restitution!r}: needs 0 < e <= 1")
    eps = (1 + restitution) / 2
    n, _ = mixture_moments(phi, d, x)
    s3 = ((d[:, None] + d[None, :]) / 2) ** 3
    g, dg = _contact_and_slope(phi, d, x)
    tau_pair = (m[None, :] * tau[:, None] + m[:, None] * tau[None, :]) / (m[:, None] + m[None, :])
    k = 2 * np.pi / 3 * eps * n
    return tau + 2 * k * (s3 * g * tau_pair) @ x + k * phi * (s3 * dg * tau_pair) @ x


def _binary(diameters) -> None:
    if np.atleast_1d(np.asarray(diameters, dtype=float)).size != 2:
        raise ValueError("the segregation criterion is for a binary mixture (two species)")


def jenkins_yoon_mass_ratio(phi, diameters, fractions, restitution: float = 1.0,
                            temperature_ratio: float = 1.0) -> float:
    """M* of (4.8.2): the mass ratio m_1/m_2 below which species 1 (give the larger first) rises
    relative to species 2 in a mixed, collisional bed at solid fraction ``phi`` (dimensionless).

    ``temperature_ratio`` T_1/T_2 ≠ 1 (our extension, docs/physics.md (4.8.3)): M* then solves
    M* = q_1/q_2 with the pair temperatures at that mass ratio (a root in [1e-3, 1e3]).
    """
    from scipy.optimize import brentq

    _binary(diameters)
    if temperature_ratio == 1.0:
        q = pressure_slopes(phi, diameters, fractions, restitution)
        return float(q[0] / q[1])
    if not temperature_ratio > 0:
        raise ValueError(f"temperature_ratio = {temperature_ratio!r}: needs T_1/T_2 > 0")

    def f(log_m: float) -> float:
        q = pressure_slopes(phi, diameters, fractions, restitution, [temperature_ratio, 1.0],
                            [np.exp(log_m), 1.0])
        return log_m - float(np.log(q[0] / q[1]))

    return float(np.exp(brentq(f, np.log(1e-3), np.log(1e3), xtol=1e-13)))


def predicted_direction(phi, diameters, fractions, mass_ratio: float,
                        restitution: float = 1.0, temperature_ratio: float = 1.0) -> str:
    """"rise" or "sink" for species 1 (mass ratio m_1/m_2, temperature ratio T_1/T_2) by
    (4.8.2); "neutral" within 1e-12.
    """
    m_star = jenkins_yoon_mass_ratio(phi, diameters, fractions, restitution, temperature_ratio)
    if abs(mass_ratio - m_star) <= 1e-12 * m_star:
        return "neutral"
    return "rise" if mass_ratio < m_star else "sink"
