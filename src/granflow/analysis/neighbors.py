"""Neighbour pairs in periodic, Lees–Edwards and z-bounded boxes, for g(r) and Steinhardt order.

Box conventions (granflow): positions in [0, Lx) × [0, Ly) × [0, H). Under Lees–Edwards the
periodic images of a particle sit at r + n1 a1 + n2 a2 + n3 a3 with a1 = (Lx, 0, 0),
a2 = (0, Ly, 0) and a3 = (Δx, 0, H), Δx the image offset (the ``lees_edwards_offset``
observable, SPEC §3.5). That lattice is a triclinic box, which freud writes as
``freud.box.Box(Lx, Ly, Lz, xy, xz, yz)`` with third box vector (xz Lz, yz Lz, Lz): hence
xz = Δx/H (Δx first reduced to [-Lx/2, Lx/2) so the cell is as little skewed as possible).

A box that is not periodic in z (walls) is given to freud with Lz padded by 2 r_max, so no pair is
found through the z faces (freud's queries need every axis periodic).

Two backends: "freud" (``freud-analysis``; AABB tree, C++, threads) and "scipy" (cKDTree with
ghost copies of the particles near z = 0 placed above z = H and shifted by Δx). Both return the
same pairs; separations are recomputed in float64 (freud works in float32).
"""
from __future__ import annotations

import numpy as np

try:  # optional dependency
    import freud  # noqa: F401

    HAVE_FREUD = True
except ImportError:  # pragma: no cover
    HAVE_FREUD = False


def default_backend() -> str:
    return "freud" if HAVE_FREUD else "scipy"


def reduced_offset(offset: float, Lx: float) -> float:
    """Δx reduced to [-Lx/2, Lx/2)."""
    return float((offset + 0.5 * Lx) % Lx - 0.5 * Lx)


def freud_box(L, le_offset: float = 0.0, periodic_z: bool = True, pad: float = 0.0):
    """The freud Box of a granflow box (see the module docstring)."""
    import freud

    Lx, Ly, H = map(float, L)
    if periodic_z:
        return freud.box.Box(Lx, Ly, H, 0.0, reduced_offset(le_offset, Lx) / H, 0.0)
    return freud.box.Box(Lx, Ly, H + 2.0 * pad)


def freud_points(points, L, fbox):
    """Positions shifted to freud's centred box and wrapped into its (possibly tilted) cell."""
    p = np.asarray(points, dtype=np.float64) - 0.5 * np.asarray(L, dtype=np.float64)
    return fbox.wrap(p.astype(np.float32))


def minimum_image(dr, L, le_offset: float = 0.0, periodic_z: bool = True) -> np.ndarray:
    """Nearest-image separations, (..., 3), float64."""
    dr = np.array(dr, dtype=np.float64, copy=True)
    Lx, Ly, H = map(float, L)
    if periodic_z:
        n = np.round(dr[..., 2] / H)
        dr[..., 2] -= n * H
        dr[..., 0] -= n * le_offset
    dr[..., 0] -= Lx * np.round(dr[..., 0] / Lx)
    dr[..., 1] -= Ly * np.round(dr[..., 1] / Ly)
    return dr


def pairs(points, L, r_max: float, le_offset: float = 0.0, periodic_z: bool = True,
          backend: str | None = None, vectors: bool = True):
    """Directed neighbour pairs within ``r_max``: (i, j, dr) with dr = r_j - r_i (nearest image),
    shapes (P,), (P,), (P, 3); each unordered pair appears twice, as (i, j) and (j, i).

    ``r_max`` must be below half the smallest periodic width of the box. With
    ``vectors=False`` the third array is the distance (P,) instead (from freud: float32 precision).
    """
    r = np.asarray(points, dtype=np.float64)
    L = np.asarray(L, dtype=np.float64)
    widths = L[:2] if not periodic_z else L
    if r_max >= 0.5 * float(np.min(widths)):
        raise ValueError(f"r_max = {r_max:g} must be below half the box width {np.min(widths):g}")
    backend = backend or default_backend()
    if backend == "freud":
        import freud

        fbox = freud_box(L, le_offset, periodic_z, pad=r_max)
        pts = freud_points(r, L, fbox)
        aq = freud.locality.AABBQuery(fbox, pts)
        # a small float32 margin; the exact cut is applied in float64 below
        nl = aq.query(pts, {"r_max": r_max * (1 + 1e-5), "exclude_ii": True}).toNeighborList()
        i = np.asarray(nl.query_point_indices, dtype=np.int64)
        j = np.asarray(nl.point_indices, dtype=np.int64)
        if not vectors:
            d = np.asarray(nl.distances, dtype=np.float64)
            keep = d < r_max
            return i[keep], j[keep], d[keep]
    elif backend == "scipy":
        i, j = _scipy_pairs(r, L, r_max, le_offset, periodic_z)
    else:
        raise ValueError(f"backend must be 'freud' or 'scipy', not {backend!r}")
    dr = minimum_image(r[j] - r[i], L, le_offset, periodic_z)
    d2 = np.einsum("ij,ij->i", dr, dr)
    keep = d2 < r_max * r_max
    if not vectors:
        return i[keep], j[keep], np.sqrt(d2[keep])
    return i[keep], j[keep], dr[keep]


def _scipy_pairs(r, L, r_max, le_offset, periodic_z):
    from scipy.spatial import cKDTree

    Lx, Ly, H = L
    x = np.empty_like(r)
    x[:, 0] = np.mod(r[:, 0], Lx)
    x[:, 1] = np.mod(r[:, 1], Ly)
    if periodic_z:
        z = np.mod(r[:, 2], H)
        ghost = np.nonzero(z < r_max)[0]  # their images above the top face
        g = np.empty((len(ghost), 3))
        g[:, 0] = np.mod(x[ghost, 0] + le_offset, Lx)
        g[:, 1] = x[ghost, 1]
        g[:, 2] = z[ghost] + H
        x[:, 2] = z
        allp = np.vstack([x, g])
        owner = np.concatenate([np.arange(len(r)), ghost])
        zbox = H + 4 * r_max
    else:
        x[:, 2] = r[:, 2] - r[:, 2].min()
        allp = x
        owner = np.arange(len(r))
        zbox = float(x[:, 2].max()) + 4 * r_max
    tree = cKDTree(allp, boxsize=[Lx, Ly, zbox])
    pr = tree.query_pairs(r_max * (1 + 1e-9), output_type="ndarray")
    a, b = owner[pr[:, 0]], owner[pr[:, 1]]
    n = len(r)
    # a pair of two ghosts, or of a particle with its own ghost, is not a new pair
    real = (pr[:, 0] < n) | (pr[:, 1] < n)
    real &= a != b
    a, b = a[real], b[real]
    return np.concatenate([a, b]), np.concatenate([b, a])
