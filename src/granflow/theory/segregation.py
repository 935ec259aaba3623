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

from .mixture import _species, mixture_moments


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


def pressure_slopes(phi, diameters, fractions, restitution: float = 1.0) -> np.ndarray:
    """q_s = (1/(x_s k T)) ∂p_s/∂n at fixed composition and temperature, (S,):

        q_s = 1 + (4π/3) ε n Σ_t x_t σ_st³ g_st + (2π/3) ε n φ Σ_t x_t σ_st³ dg_st/dφ,
        ε = (1 + e)/2

    (dimensionless; n ∂/∂n = φ ∂/∂φ at fixed composition). One species: q = d(nZ)/dn of the
    Carnahan–Starling pressure when e = 1.
    """
    phi, d, x = _species(phi, diameters, fractions)
    if phi <= 0:
        return np.ones_like(d)
    if not 0 < restitution <= 1:
        raise ValueError(f"restitution = {restitution!r}: needs 0 < e <= 1")
    eps = (1 + restitution) / 2
    n, _ = mixture_moments(phi, d, x)
    s3 = ((d[:, None] + d[None, :]) / 2) ** 3
    g, dg = _contact_and_slope(phi, d, x)
    k = 2 * np.pi / 3 * eps * n
    return 1 + 2 * k * (s3 * g) @ x + k * phi * (s3 * dg) @ x


def jenkins_yoon_mass_ratio(phi, diameters, fractions, restitution: float = 1.0) -> float:
    """M* of (4.8.2): the mass ratio m_1/m_2 below which species 1 (give the larger first) rises
    relative to species 2 in a mixed, collisional bed at solid fraction ``phi`` (dimensionless).
    """
    d = np.atleast_1d(np.asarray(diameters, dtype=float))
    if d.size != 2:
        raise ValueError("the segregation criterion is for a binary mixture (two species)")
    q = pressure_slopes(phi, diameters, fractions, restitution)
    return float(q[0] / q[1])


def predicted_direction(phi, diameters, fractions, mass_ratio: float,
                        restitution: float = 1.0) -> str:
    """"rise" or "sink" for species 1 (mass ratio m_1/m_2) by (4.8.2); "neutral" within 1e-12."""
    m_star = jenkins_yoon_mass_ratio(phi, diameters, fractions, restitution)
    if abs(mass_ratio - m_star) <= 1e-12 * m_star:
        return "neutral"
    return "rise" if mass_ratio < m_star else "sink"
