"""Assembly of a bounded shear cell: the particles, two walls of hemispheres, the box.

Slots: the N particles first, then the bottom wall's hemispheres, then the top wall's
(``Box.wall_first``). The plates lie at z = 0 and z = H; a loaded top wall gets headroom above
H. The mobile centres start in [σ/2, H - σ/2]; the starting velocities are Maxwellian plus the
linear profile between the wall velocities.
"""
from __future__ import annotations

import math

import numpy as np

from ..box import make_box
from ..errors import ConfigError
from .packing import fcc_slab, packing
from .walls import layout, wall_slots

#: the loaded wall's acceleration is updated every this fraction of the sampling interval
LOAD_UPDATE_FRACTION = 0.5


def wall_layouts(case):
    """(xy_bottom, xy_top) hemisphere centres of the case's walls."""
    w = case["walls"]
    Lx, Ly, _ = case.L
    rng = np.random.default_rng(w["seed"])
    xyb = layout(w["arrangement"], w["count"], Lx, Ly, case.sigma, rng)
    xyt = layout(w["arrangement"], w["count"], Lx, Ly, case.sigma, rng)
    return xyb, xyt


def mobile_positions(case, rng, xyb, xyt, progress=None):
    """(N, 3) starting centres of the particles between the walls, and a dict of facts
    about the start (the crystal's actual solid fraction and size)."""
    ini = case["initial"]
    Lx, Ly, H = case.L
    sigma = case.sigma
    walls = {"xy_bottom": xyb, "xy_top": xyt, "z": (0.0, H)}
    z_range = (0.5 * sigma, H - 0.5 * sigma)
    info = {}
    if ini["kind"] in ("random", "packing"):
        r = packing(case.N, (Lx, Ly, H), sigma, rng, walls=walls, z_range=z_range,
                    progress=progress)
    elif ini["kind"] == "crystal-fluid":
        z0, z1 = ini["crystal_z"]
        sites, phi_c, nn = fcc_slab((Lx, Ly), sigma, z0, z1, ini["crystal_phi"],
                                    ini["crystal_orientation"])
        n_fluid = case.N - len(sites)
        if n_fluid <= 0:
            raise ConfigError(f"[initial] crystal_z = {ini['crystal_z']}: the slab holds "
                              f"{len(sites)} sites, not fewer than N = {case.N}")
        z_top_site = float(sites[:, 2].max())
        fluid = packing(n_fluid, (Lx, Ly, H), sigma, rng, walls=walls, fixed=sites,
                        z_range=z_range, excluded=[(z0 - sigma, z_top_site + sigma)],
                        progress=progress)
        r = np.concatenate([sites, fluid])
        fluid_volume = Lx * Ly * (H - (z_top_site - z0) - sigma)
        info = {"crystal_sites": len(sites), "crystal_phi": phi_c,
                "crystal_neighbour_distance": nn, "crystal_z": [float(z0), z_top_site],
                "fluid_phi": n_fluid * math.pi * sigma ** 3 / 6 / fluid_volume}
    elif ini["kind"] == "file":
        from .initial import _from_file
        from pathlib import Path

        r, _ = _from_file(Path(ini["file"]), case, wrap_z=False)
        info = {"file_time": _frame_time(Path(ini["file"]))}
    else:
        raise ConfigError(f"[initial] kind = {ini['kind']!r} is not available between walls; "
                          "use 'packing', 'random', 'crystal-fluid' or 'file'")
    return r, info


def build_shear_cell(case, rng, progress=None):
    """Everything a walled run starts from.

    Returns (r, v, omega, inv_mass, box, info): (N + M, 3) arrays over all slots, the
    :class:`~granflow.state.Box` with walls, and facts about the start.
    """
    from .initial import _angular, maxwellian_velocities

    N = case.N
    Lx, Ly, H = case.L
    xyb, xyt = wall_layouts(case)
    r_mob, info = mobile_positions(case, rng, xyb, xyt, progress)
    ub, ut = case.wall_velocities
    t_file = info.get("file_time") or 0.0
    if t_file:
        # a saved run's particles sit between walls that have moved on since t = 0
        xyb = np.c_[np.mod(xyb[:, 0] + ub * t_file, Lx), xyb[:, 1]]
        xyt = np.c_[np.mod(xyt[:, 0] + ut * t_file, Lx), xyt[:, 1]]
    r_w, v_w = wall_slots(xyb, xyt, 0.0, H, ub, ut)
    T = case["initial"]["temperature"]
    v_mob = maxwellian_velocities(N, T, rng)
    v_mob[:, 0] += ub + (ut - ub) * r_mob[:, 2] / H
    r = np.concatenate([r_mob, r_w])
    v = np.concatenate([v_mob, v_w])
    omega = np.concatenate([_angular(N, T, case, rng), np.zeros((len(r_w), 3))])
    inv_mass = np.r_[np.full(N, 1.0 / case.mass), np.zeros(len(r_w))]
    box = box_of_shear_cell(case, len(xyb), len(xyt))
    info["wall_hemispheres"] = [len(xyb), len(xyt)]
    return r, v, omega, inv_mass, box, info


def box_of_shear_cell(case, n_bottom: int, n_top: int, sample_interval: float | None = None):
    """The Box of a walled case (plates at rest at z = 0 and H at t = 0)."""
    N = case.N
    Lx, Ly, H = case.L
    load = None
    if case.loaded:
        lo = case["load"]
        mass = lo.get("wall_mass_particles", float(n_top)) * case.mass
        if sample_interval is None:
            from ..simulation import default_sample_interval

            sample_interval = case["run"].get("sample_interval") or default_sample_interval(case)
        dt = lo.get("update_interval", LOAD_UPDATE_FRACTION * sample_interval)
        load = (mass, case.load_pressure * Lx * Ly, dt)
    return make_box((Lx, Ly, case.box_height), gravity=case.gravity, load=load,
                    walls={"first": (N, N + n_bottom, N + n_bottom + n_top), "z": (0.0, H),
                           "ux": case.wall_velocities})


def _frame_time(path) -> float:
    """Time of the last frame of a saved run (H5MD), or 0 (an .npz file may hold ``time``)."""
    if path.suffix in (".h5", ".hdf5"):
        import h5py

        with h5py.File(path, "r") as f:
            t = f["particles/all/position/time"]
            return float(t[-1]) if len(t) else 0.0
    if path.suffix == ".npz":
        data = np.load(path)
        return float(data["time"]) if "time" in data else 0.0
    return 0.0
