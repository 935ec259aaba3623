"""Axisymmetric (ring) kernels of the Laplace and modified-Helmholtz operators.

Notation: target x = (r_x, z_x) in the meridian plane, source point y = (r_y, z_y) on the
generating curve with unit normal n = (n_r, n_z).  The 3-D free-space Green functions are

    Laplace:             G(R) = 1 / (4 pi R)
    modified Helmholtz:  G(R) = exp(-kappa R) / (4 pi R),   (lap - kappa^2) G = -delta,

and the *ring kernels* are their integrals over the source ring, including the ring's
circumference factor r_y (so that  int_Gamma f dGamma = int f(s) G_ring ds  along the meridian):

    G_ring(x, y) = int_0^{2 pi} G(R(phi)) r_y dphi,
    H_ring(x, y) = int_0^{2 pi} dG/dn_y (R(phi)) r_y dphi,
    R(phi)^2 = A - B cos phi,  A = r_x^2 + r_y^2 + (z_x - z_y)^2,  B = 2 r_x r_y.

Laplace (closed form, complete elliptic integrals with parameter m = 2B/(A+B),
m1 = 1 - m = d^2/(A+B), d^2 = (r_x - r_y)^2 + (z_x - z_y)^2 the squared meridian distance):

    G_ring = r_y K(m) / (pi sqrt(A+B))
    H_ring = -1/(pi sqrt(A+B)) * [ E(m)/d^2 * ( n_r (r_y^2 - r_x^2 - dz^2)/2 + n_z r_y dz ) + n_r K(m)/2 ],
    dz = z_y - z_x.

K is evaluated with ``scipy.special.ellipkm1(m1)`` so that it stays accurate at the
logarithmic singularity (m -> 1).  The formula is regular on the axis (B = 0).

Modified Helmholtz: there is no closed form.  We write G = G_Laplace + (G - G_Laplace); the
difference kernels

    dG(R) = (exp(-kappa R) - 1) / (4 pi R)                      (bounded, -> -kappa/(4 pi))
    dH(R) = -((y - x).n) [(1 + kappa R) exp(-kappa R) - 1] / (4 pi R^3)  (bounded)

have no singularity, so the logarithmic singularity of the ring kernel is carried entirely by the
analytic Laplace part, and the difference is integrated over the azimuth by composite Gauss
quadrature on [0, pi] graded toward phi = 0 (where the source ring passes closest to the target);
the number of graded levels is chosen per pair from d, r_x r_y and kappa.  Pairs with
kappa d > 40 have exp(-kappa R) < 4e-18 and get the Helmholtz kernel 0 exactly.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.special import ellipe, ellipkm1

from .quadrature import gauss01

__all__ = ["laplace_ring", "helmholtz_ring_difference", "helmholtz_ring"]

_PHI_N = 8  # Gauss points per graded azimuthal piece
_PHI_SIGMA = 0.35
_PHI_LMAX = 24
_CUTOFF = 40.0


def laplace_ring(xr, xz, yr, yz, nr=None, nz=None, dr=None, dz=None):
    """Laplace ring kernels (G, H) for broadcastable arrays; H is None if no normal is given.

    ``dr = yr - xr`` and ``dz = yz - xz`` may be passed when they are known more accurately than
    the difference of the coordinates (targets on the curve itself: the double-layer numerator is
    O(d^2) and would otherwise lose all digits as d -> 0).
    """
    xr, yr = np.broadcast_arrays(np.asarray(xr, dtype=float), np.asarray(yr, dtype=float))
    if dz is None:
        dz = np.asarray(yz, dtype=float) - np.asarray(xz, dtype=float)
    if dr is None:
        dr = yr - xr
    d2 = dr * dr + dz * dz
    apb = (xr + yr) ** 2 + dz * dz
    m1 = d2 / apb
    sq = np.sqrt(apb)
    K = ellipkm1(m1)
    G = yr * K / (np.pi * sq)
    if nr is None:
        return G, None
    E = ellipe(1.0 - m1)
    num = nr * (dr * (yr + xr) - dz * dz) * 0.5 + nz * yr * dz
    H = -(E * num / d2 + 0.5 * nr * K) / (np.pi * sq)
    return G, H


@njit(cache=True, error_model="numpy", parallel=True)
def _helm_diff_kernel(xr, yr, dr, dz, nr, nz, kappa, gx, gw, sigma, lmax, want_h, dG, dH):
    npair = xr.shape[0]
    nq = gx.shape[0]
    inv4pi = 1.0 / (4.0 * np.pi)
    for p in prange(npair):
        rx = xr[p]
        ry = yr[p]
        dzp = dz[p]
        drp = dr[p]
        d2 = drp * drp + dzp * dzp
        b = 2.0 * rx * ry
        d = np.sqrt(d2)
        if kappa * d > 40.0:
            dG[p] = np.nan  # flag: total Helmholtz kernel is zero
            dH[p] = np.nan
            continue
        # angular scale on which the integrand varies near phi = 0
        c = np.sqrt(rx * ry)
        if c <= 0.0:
            nlev = 0
        else:
            scale = d / c / (2.0 * np.sqrt(1.0 + kappa * d))
            scale = min(scale, 1.0 / (kappa * c + 1e-300))
            if scale >= np.pi:
                nlev = 0
            else:
                nlev = int(np.ceil(np.log(scale / np.pi) / np.log(sigma)))
                if nlev > lmax:
                    nlev = lmax
                if nlev < 0:
                    nlev = 0
        sg = 0.0
        sh = 0.0
        hi = np.pi
        for lev in range(nlev + 1):
            if lev == nlev:
                lo = 0.0
            else:
                lo = hi * sigma
            width = hi - lo
            for k in range(nq):
                phi = lo + width * gx[k]
                w = width * gw[k]
                sh2 = np.sin(0.5 * phi)
                sh2 = sh2 * sh2
                rho2 = d2 + 2.0 * b * sh2
                rho = np.sqrt(rho2)
                x = kappa * rho
                em = np.exp(-x)
                sg += w * (np.expm1(-x) / rho)
                if want_h:
                    if x < 1e-3:
                        x2 = x * x
                        f = x2 * (-0.5 + x * (1.0 / 3.0 + x * (-0.125 + x / 30.0)))
                    else:
                        f = np.expm1(-x) + x * em
                    ydn = nr[p] * (drp + 2.0 * rx * sh2) + nz[p] * dzp
                    sh += w * (-ydn * f / (rho2 * rho))
            hi = lo
        # 2 * int_0^pi ... * r_y / (4 pi)
        dG[p] = 2.0 * ry * inv4pi * sg
        dH[p] = 2.0 * ry * inv4pi * sh


def helmholtz_ring_difference(kappa, xr, xz, yr, yz, nr=None, nz=None, dr=None, dz=None):
    """Difference kernels (dG, dH) = Helmholtz ring kernel - Laplace ring kernel.

    Returns arrays of the broadcast shape; entries where the full Helmholtz kernel vanishes to
    machine precision (kappa d > 40) are NaN and must be replaced by -Laplace (see
    :func:`helmholtz_ring`).  ``dr``, ``dz`` as in :func:`laplace_ring`.
    """
    if dz is None:
        dz = np.asarray(yz, dtype=float) - np.asarray(xz, dtype=float)
    if dr is None:
        dr = np.asarray(yr, dtype=float) - np.asarray(xr, dtype=float)
    arrs = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (xr, yr, dr, dz)))
    shape = arrs[0].shape
    flat = [np.ascontiguousarray(v).ravel() for v in arrs]
    want_h = nr is not None
    if want_h:
        nrb = np.ascontiguousarray(np.broadcast_to(np.asarray(nr, float), shape)).ravel()
        nzb = np.ascontiguousarray(np.broadcast_to(np.asarray(nz, float), shape)).ravel()
    else:
        nrb = np.zeros(1)
        nzb = np.zeros(1)
    gx, gw = gauss01(_PHI_N)
    dG = np.empty(flat[0].size)
    dH = np.empty(flat[0].size)
    _helm_diff_kernel(flat[0], flat[1], flat[2], flat[3], nrb, nzb, float(kappa), gx, gw,
                      _PHI_SIGMA, _PHI_LMAX, want_h, dG, dH)
    return dG.reshape(shape), (dH.reshape(shape) if want_h else None)


def helmholtz_ring(kappa, xr, xz, yr, yz, nr=None, nz=None, dr=None, dz=None):
    """Modified-Helmholtz ring kernels (G, H); kappa = 0 gives the Laplace kernels."""
    GL, HL = laplace_ring(xr, xz, yr, yz, nr, nz, dr, dz)
    if kappa == 0.0:
        return GL, HL
    dG, dH = helmholtz_ring_difference(kappa, xr, xz, yr, yz, nr, nz, dr, dz)
    zero = np.isnan(dG)
    G = np.where(zero, 0.0, GL + np.where(zero, 0.0, dG))
    H = None
    if HL is not None:
        H = np.where(zero, 0.0, HL + np.where(zero, 0.0, dH))
    return G, H
