"""Slice profiles along z with exact spherical-cap volume fractions (SPEC §4.1–§4.2).

Sphere i (radius R, centre z_c) has the fraction a_i = F(h(z+Δz/2)) - F(h(z-Δz/2)) of its volume
in the slab [z - Δz/2, z + Δz/2], with h(ζ) = clip(ζ - (z_c - R), 0, 2R) and F(h) = h²(3R - h)/(4R³).
Per slice:

    ū_j = Σ a_i v_ij / Σ a_i                       (3.1)
    T_j = Σ a_i (ū_j - v_ij)² / Σ a_i               (3.3),   T = (T_x + T_y + T_z)/3   (3.4)
    φ   = V_p Σ a_i / (A_xy Δz),  V_p = πσ³/6        (3.5)
    ṁ_j = ρ_s φ ū_j  (mass flux per unit area)       (3.6)
"""
from __future__ import annotations

import numpy as np

from ..errors import NotComputedError


def cap_fraction(z_centre, edges, sigma):
    """Fraction of each sphere's volume between consecutive ``edges``: shape (N, len(edges)-1)."""
    R = 0.5 * sigma
    h = np.clip(np.asarray(edges)[None, :] - (np.asarray(z_centre)[:, None] - R), 0.0, 2 * R)
    F = h * h * (3 * R - h) / (4 * R ** 3)
    return np.diff(F, axis=1)


class SliceProfiles:
    """Profiles of φ, ū, T_j and mass flux over ``n_slices`` equal slabs of [0, H).

    Parameters
    ----------
    n_slices : int
    L : (3,) box edges (Lx, Ly, H) [m]
    sigma : diameter [m]
    periodic_z : bool
        Spheres cut by z = 0 or z = H contribute to the other end (periodic and Lees–Edwards).
    shear_rate : float
        Lees–Edwards shear rate γ: the part of a sphere seen through the top (bottom) face moves
        γH slower (faster) along x, as its image does (SPEC §3.5). 0 for a plain periodic box.
    density : ρ_s [kg/m³] for the mass flux.

    ``compute(positions, velocities)`` accepts one frame, (N, 3), or several, (F, N, 3), and
    adds them to the time average; results are the mean over frames, with the standard deviation
    of the per-frame profiles as the fluctuation bar.
    """

    def __init__(self, n_slices: int, L, sigma: float, periodic_z: bool = True,
                 shear_rate: float = 0.0, density: float = 1.0):
        self.n_slices = int(n_slices)
        self.L = np.asarray(L, dtype=float)
        self.sigma = float(sigma)
        self.periodic_z = periodic_z
        self.density = density
        self.shear_rate = float(shear_rate)
        self.edges = np.linspace(0.0, self.L[2], self.n_slices + 1)
        self._frames: list[tuple] = []

    def _contributions(self, z, v):
        """(fractions, velocities) of each sphere and of its images cut by the z faces."""
        parts = [(cap_fraction(z, self.edges, self.sigma), v)]
        if self.periodic_z:
            H = self.L[2]
            jump = np.array([self.shear_rate * H, 0.0, 0.0])
            parts.append((cap_fraction(z - H, self.edges, self.sigma), v - jump))
            parts.append((cap_fraction(z + H, self.edges, self.sigma), v + jump))
        return parts

    def compute(self, positions, velocities) -> "SliceProfiles":
        r = np.asarray(positions, dtype=float)
        v = np.asarray(velocities, dtype=float)
        if r.ndim == 2:
            r, v = r[None], v[None]
        dz = self.L[2] / self.n_slices
        Vp = np.pi * self.sigma ** 3 / 6
        area = self.L[0] * self.L[1]
        for rf, vf in zip(r, v):
            z = np.mod(rf[:, 2], self.L[2]) if self.periodic_z else rf[:, 2]
            parts = self._contributions(z, vf)
            w = sum(a.sum(axis=0) for a, _ in parts)  # (n,)
            with np.errstate(invalid="ignore", divide="ignore"):
                u = sum(a.T @ vel for a, vel in parts) / w[:, None]  # (n, 3)
                Tj = sum(np.einsum("in,inj->nj", a, (vel[:, None, :] - u[None, :, :]) ** 2)
                         for a, vel in parts) / w[:, None]
            phi = Vp * w / (area * dz)
            self._frames.append((phi, u, Tj, w))
        return self

    def _stack(self, k):
        if not self._frames:
            raise NotComputedError("SliceProfiles: call compute() first")
        return np.stack([f[k] for f in self._frames])

    @property
    def z(self) -> np.ndarray:
        """Slice centres, (n_slices,) [m]."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def n_frames(self) -> int:
        return len(self._frames)

    @property
    def phi(self) -> np.ndarray:
        """Solid fraction, (n_slices,)."""
        return self._stack(0).mean(axis=0)

    @property
    def phi_std(self) -> np.ndarray:
        return self._stack(0).std(axis=0)

    @property
    def velocity(self) -> np.ndarray:
        """Mass-averaged velocity ū, (n_slices, 3) [m/s]."""
        return np.nanmean(self._stack(1), axis=0)

    @property
    def velocity_std(self) -> np.ndarray:
        return np.nanstd(self._stack(1), axis=0)

    @property
    def temperature_components(self) -> np.ndarray:
        """T_x, T_y, T_z per slice, (n_slices, 3) [m²/s²]."""
        return np.nanmean(self._stack(2), axis=0)

    @property
    def temperature(self) -> np.ndarray:
        """T = (T_x + T_y + T_z)/3, (n_slices,) [m²/s²]."""
        return self.temperature_components.mean(axis=1)

    @property
    def temperature_std(self) -> np.ndarray:
        return np.nanstd(self._stack(2).mean(axis=2), axis=0)

    @property
    def mass_flux(self) -> np.ndarray:
        """ṁ_j = ρ_s φ ū_j per unit area, (n_slices, 3) [kg/(m² s)]."""
        return self.density * self.phi[:, None] * self.velocity

    @property
    def particles_per_slice(self) -> np.ndarray:
        """Σ a_i per slice, (n_slices,): the Loose–Ciccotti criterion wants ≫ 1 (SPEC §4.3)."""
        return self._stack(3).mean(axis=0)
