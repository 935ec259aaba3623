"""Starting configurations of a bounded shear cell: wall layouts and the particles between.

Slots: the N particles first, then the bottom wall's hemispheres, then the top wall's. The plates
lie at z = 0 and z = H. The mobile centres start in [σ/2, H - σ/2]: a Lubachevsky–Stillinger
packing between the walls, or an fcc slab (the crystal) with a packed fluid around it
(docs/physics.md §3.6). :mod:`granflow.assembly` reads the case and calls these.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .packing import fcc_slab, packing
from .walls import layout


def wall_layouts(arrangement: str, count: int, seed: int, Lx: float, Ly: float,
                 sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """(xy_bottom, xy_top): (count, 2) hemisphere centres of the two walls [m], the top
    layout drawn after the bottom one from one generator seeded with ``seed``.
    """
    rng = np.random.default_rng(seed)
    xyb = layout(arrangement, count, Lx, Ly, sigma, rng)
    xyt = layout(arrangement, count, Lx, Ly, sigma, rng)
    return xyb, xyt


def _walls(xyb: np.ndarray, xyt: np.ndarray, H: float) -> dict:
    return {"xy_bottom": xyb, "xy_top": xyt, "z": (0.0, H)}


def packed_between_walls(N: int, L, sigma: float, rng: np.random.Generator, xyb: np.ndarray,
                         xyt: np.ndarray, progress=None) -> np.ndarray:
    """(N, 3) centres of a random packing between the walls (centres in [σ/2, H − σ/2])."""
    Lx, Ly, H = L
    return packing(N, (Lx, Ly, H), sigma, rng, walls=_walls(xyb, xyt, H),
                   z_range=(0.5 * sigma, H - 0.5 * sigma), progress=progress)


def crystal_and_fluid(N: int, L, sigma: float, rng: np.random.Generator, xyb: np.ndarray,
                      xyt: np.ndarray, crystal_z: tuple[float, float], crystal_phi: float,
                      orientation: str, progress=None) -> tuple[np.ndarray, dict]:
    """(N, 3) centres: an fcc slab between heights ``crystal_z`` (sites first) and a packed fluid
    filling the rest of the gap; and facts about the start (the crystal's actual solid fraction,
    site count, neighbour distance, z extent, and the fluid's solid fraction).
    """
    Lx, Ly, H = L
    z0, z1 = crystal_z
    sites, phi_c, nn = fcc_slab((Lx, Ly), sigma, z0, z1, crystal_phi, orientation)
    n_fluid = N - len(sites)
    if n_fluid <= 0:
        raise ConfigError(f"[initial] crystal_z = {list(crystal_z)}: the slab holds "
                          f"{len(sites)} sites, not fewer than N = {N}")
    z_top_site = float(sites[:, 2].max())
    fluid = packing(n_fluid, (Lx, Ly, H), sigma, rng, walls=_walls(xyb, xyt, H), fixed=sites,
                    z_range=(0.5 * sigma, H - 0.5 * sigma),
                    excluded=[(z0 - sigma, z_top_site + sigma)], progress=progress)
    r = np.concatenate([sites, fluid])
    info = {"crystal_sites": len(sites), "crystal_phi": phi_c,
            "crystal_neighbour_distance": nn, "crystal_z": [float(z0), z_top_site],
            "fluid_phi": _fluid_phi(N, L, sigma, sites, z0)}
    return r, info


def _fluid_phi(N: int, L, sigma: float, sites: np.ndarray, z0: float) -> float:
    """Solid fraction of the fluid around a slab whose sites start at height z0: the N − M
    particles that are not sites over L_x L_y (H − slab thickness − σ), the gap less the slab's
    centre span and one diameter (half a diameter of slab surface on each side).
    """
    Lx, Ly, H = L
    z_top_site = float(sites[:, 2].max())
    fluid_volume = Lx * Ly * (H - (z_top_site - z0) - sigma)
    return (N - len(sites)) * math.pi * sigma ** 3 / 6 / fluid_volume


def start_fluid_phi(N: int, L, sigma: float, crystal_z: tuple[float, float], crystal_phi: float,
                    orientation: str) -> float:
    """The fluid's solid fraction in the start :func:`crystal_and_fluid` builds, from the slab's
    geometry alone (no packing): the ``fluid_phi`` it reports.
    """
    sites, _, _ = fcc_slab((L[0], L[1]), sigma, crystal_z[0], crystal_z[1], crystal_phi,
                           orientation)
    return _fluid_phi(N, L, sigma, sites, crystal_z[0])


def shifted_layout(xy: np.ndarray, u: float, t: float, Lx: float) -> np.ndarray:
    """A wall layout moved along x by u t (periodic in Lx): where a wall is at time t."""
    return np.c_[np.mod(xy[:, 0] + u * t, Lx), xy[:, 1]]


def frame_time(path: Path) -> float:
    """Time of the last frame of a saved run (H5MD), or 0 (an .npz file may hold ``time``)."""
    try:
        if path.suffix in (".h5", ".hdf5"):
            import h5py

            with h5py.File(path, "r") as f:
                t = f["particles/all/position/time"]
                return float(t[-1]) if len(t) else 0.0
        if path.suffix == ".npz":
            with np.load(path) as data:
                return float(data["time"]) if "time" in data else 0.0
    except Exception as exc:  # damaged file: say so, naming it
        raise ConfigError(f"[initial] file = {str(path)!r}: cannot read its time "
                          f"({type(exc).__name__}: {exc})") from None
    return 0.0
