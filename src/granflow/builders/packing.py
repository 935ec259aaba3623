"""Dense packings: Lubachevsky–Stillinger compression and the crystal-plus-fluid start.

Lubachevsky–Stillinger (J. Stat. Phys. 60, 561 (1990); Donev, Torquato & Stillinger,
J. Comput. Phys. 202, 737 (2005)) grows every diameter at a constant rate, σ(t) = σ0 + s t,
while the spheres move event-driven and collide elastically in the frame of their growing
surfaces. It runs on the production engine (``Law.growth``: growing contact distance in the
contact search, the surface speed in the one collision law), so it works in a periodic box and
between walls of hemispheres alike, and fixed spheres (a crystal slab, wall hemispheres) are
slots of inverse mass 0. Growth heats the spheres, so their speeds are rescaled to the
starting temperature every few collisions per particle; the compression stops at exactly the
target diameter. A fast growth rate jams below random close packing (≈ 0.64); the default
s = 0.01 √T reaches φ = 0.63. :func:`jam` compresses until the reduced pressure diverges and
estimates the jamming solid fraction φ_J (docs/physics.md §3.8).

The crystal-plus-fluid start (thesis Fig. 4.12) is an fcc slab of given orientation between
two heights, held fixed while the fluid around it is compressed to the remaining volume.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._core.insertion import insert_candidates
from ..errors import ConfigError

#: insertion reaches this solid fraction quickly; compression starts from it
START_PHI = 0.25
#: growth rate ds/dt in units of the thermal speed √T
GROWTH_RATE = 0.01
#: rescale the speeds every this many collisions per mobile particle
RESCALE_CPP = 2.0
#: give up after this many collisions per mobile particle
MAX_CPP = 5000.0


def _insert(n_new: int, L, sigma0: float, rng, obstacles: np.ndarray, z_range=None,
            excluded=None) -> np.ndarray:
    """n_new random centres of diameter σ0 clear of each other and of ``obstacles``.

    ``z_range`` (z_lo, z_hi) bounds the centres' z (between walls: no z images, emulated by
    padding the insertion box); ``excluded`` a list of (z0, z1) bands left empty (a crystal).
    """
    L = np.asarray(L, float)
    pad = 0.0 if z_range is None else 2.0 * sigma0
    Lins = L + np.array([0.0, 0.0, pad])
    ncell = np.maximum(1, np.floor(Lins / sigma0)).astype(np.int64)
    total = len(obstacles) + n_new
    pos = np.empty((total, 3))
    head = np.full(int(np.prod(ncell)), -1, np.int64)
    nxt = np.full(total, -1, np.int64)
    have = 0
    if len(obstacles):
        obs = np.array(obstacles, float)
        obs[:, :2] = np.mod(obs[:, :2], L[:2])
        obs[:, 2] += pad / 2
        if z_range is None:
            obs[:, 2] = np.mod(obs[:, 2], L[2])
        # filed without a test: the fixed spheres may touch each other
        have = insert_candidates(obs, Lins, 0.0, len(obs), pos, 0, head, nxt, ncell)
    z_lo, z_hi = (0.0, L[2]) if z_range is None else z_range
    drawn = 0
    while have < total:
        if drawn > 5000 * total:
            raise ConfigError(f"random insertion placed {have - len(obstacles)} of {n_new} "
                              f"spheres of diameter {sigma0:.4g}; lower the starting density")
        cand = rng.random((max(4096, n_new), 3))
        cand[:, :2] *= L[:2]
        cand[:, 2] = z_lo + cand[:, 2] * (z_hi - z_lo)
        if excluded:
            keep = np.ones(len(cand), bool)
            for a, b in excluded:
                keep &= ~((cand[:, 2] > a) & (cand[:, 2] < b))
            cand = cand[keep]
        drawn += len(cand)
        cand[:, 2] += pad / 2
        have = insert_candidates(np.ascontiguousarray(cand), Lins, sigma0, total, pos, have,
                                 head, nxt, ncell)
    out = pos[len(obstacles):].copy()
    out[:, 2] -= pad / 2
    return out


def compress(r_mobile: np.ndarray, sigma0: float, sigma: float, L, rng, fixed=None,
             walls=None, T: float = 1.0, growth_rate: float = GROWTH_RATE,
             progress=None, ratios: np.ndarray | None = None) -> np.ndarray:
    """Grow the diameters of spheres at ``r_mobile`` from σ0 to σ (Lubachevsky–Stillinger).

    fixed : (F, 3) centres of immobile spheres (a crystal slab), growing with the rest
    walls : None, or dict(xy_bottom, xy_top, z=(z_b, z_t)) of fixed walls of hemispheres
    T : temperature [m²/s²] the speeds are rescaled to; the growth rate is growth_rate √T
    ratios : σ_i/σ of a mixture: sphere i grows from ratios[i] σ0 to ratios[i] σ, all in
        proportion (:mod:`granflow._core.sizes`); (n,) in a periodic box, or, between walls,
        one per slot (n mobile spheres, then the bottom and the top wall's hemispheres, which
        grow with them); no fixed spheres
    Returns the mobile centres (N, 3) at diameter σ (σ_i), overlap-free.
    """
    from ..box import make_box
    from ..engine import Engine
    from ..state import elastic_law, new_particles
    from .velocities import maxwellian_velocities

    n = len(r_mobile)
    fixed = np.zeros((0, 3)) if fixed is None else np.asarray(fixed, float)
    parts = [np.asarray(r_mobile, float), fixed]
    first = None
    z = (0.0, 0.0)
    if walls is not None:
        z = walls["z"]
        xyb, xyt = walls["xy_bottom"], walls["xy_top"]
        for xy, zw in ((xyb, z[0]), (xyt, z[1])):
            parts.append(np.c_[xy, np.full(len(xy), zw)])
        n0 = n + len(fixed)
        first = (n0, n0 + len(xyb), n0 + len(xyb) + len(xyt))
    r = np.concatenate(parts)
    N = len(r)
    inv_mass = np.zeros(N)
    inv_mass[:n] = 1.0
    v = np.zeros((N, 3))
    v[:n] = maxwellian_velocities(n, T, rng)
    growth = growth_rate * math.sqrt(T)
    t_end = (sigma - sigma0) / growth
    law = elastic_law(sigma0, growth)
    box = make_box(L, walls=None if walls is None else {"first": first, "z": z, "ux": (0, 0)})
    radius = None
    if ratios is not None:
        if len(fixed) or len(ratios) != N:
            raise ConfigError(f"a mixture compression needs one size ratio per slot ({N}, got "
                              f"{len(ratios)}) and no fixed spheres ({len(fixed)} given)")
        radius = 0.5 * sigma0 * np.asarray(ratios, float)
    eng = Engine(new_particles(r, v, np.zeros((N, 3)), inv_mass, radius=radius), box, law,
                 buffer_capacity=1 << 16, max_sigma=sigma)
    chunk = max(1, int(RESCALE_CPP * n / 2))
    while eng.time < t_end:
        eng.advance(t_end, max_collisions=chunk)
        if eng.collisions > MAX_CPP * n / 2:
            phi_now = ((sigma0 + growth * eng.time) / sigma) ** 3
            raise ConfigError(f"compression jammed: after {eng.collisions} collisions the "
                              f"diameter reached only {phi_now ** (1 / 3):.4f} of the target "
                              f"(solid fraction {phi_now:.4f} of the target's)")
        eng.stream_all()
        speed2 = np.mean(np.sum(eng.p.v[:n] ** 2, axis=1)) / 3
        eng.p.v[:n] *= math.sqrt(T / speed2)
        eng.repredict()
        if progress is not None:
            progress((sigma0 + growth * eng.time - sigma0) / (sigma - sigma0))
    eng.stream_all()
    if ratios is not None:
        # slots were renumbered in cell order: sphere i's size belongs to particle i (a walled
        # box keeps its numbering, the mobile spheres first)
        return eng.in_id_order(eng.positions())[:n].copy()
    return eng.positions()[:n].copy()


def packing(N: int, L, sigma: float, rng, walls=None, fixed=None, z_range=None,
            excluded=None, start_phi: float = START_PHI, progress=None) -> np.ndarray:
    """N centres of diameter σ in box L at any solid fraction up to ≈ 0.63: random insertion
    at ``start_phi`` (diameters scaled down), then Lubachevsky–Stillinger compression.

    The solid fraction is that of the mobile spheres in the free volume; ``walls``, ``fixed``,
    ``z_range`` and ``excluded`` as in :func:`compress` and :func:`_insert`.
    """
    L = np.asarray(L, float)
    volume = float(np.prod(L))
    if z_range is not None:
        volume = L[0] * L[1] * (z_range[1] - z_range[0] + sigma)
    for a, b in excluded or ():
        volume -= L[0] * L[1] * (b - a)
    phi = N * math.pi * sigma ** 3 / 6 / volume
    sigma0 = sigma * min(1.0, (start_phi / phi) ** (1 / 3))
    obstacle_list = []
    if fixed is not None:
        obstacle_list.append(np.asarray(fixed, float))
    if walls is not None:
        for xy, zw in ((walls["xy_bottom"], walls["z"][0]), (walls["xy_top"], walls["z"][1])):
            obstacle_list.append(np.c_[xy, np.full(len(xy), zw)])
    obstacles = np.concatenate(obstacle_list) if obstacle_list else np.zeros((0, 3))
    zr = None
    if z_range is not None:
        zr = (z_range[0] + 0.5 * (sigma - sigma0), z_range[1] - 0.5 * (sigma - sigma0))
    r0 = _insert(N, L, sigma0, rng, obstacles, zr, excluded)
    if sigma0 == sigma:
        return r0
    return compress(r0, sigma0, sigma, L, rng, fixed=fixed, walls=walls, progress=progress)


def mixture_packing(diameters: np.ndarray, L, rng, start_phi: float = START_PHI,
                    progress=None) -> np.ndarray:
    """Centres of spheres of diameters σ_i (N,) [m] in the periodic box L at any fluid solid
    fraction up to ≈ 0.6: random insertion of the mixture with every diameter scaled by the
    same factor down to ``start_phi``, then a Lubachevsky–Stillinger compression that grows
    all diameters in proportion back to σ_i. Returns (N, 3), row i the centre of sphere i.
    """
    from .initial import random_positions

    L = np.asarray(L, float)
    d = np.asarray(diameters, float)
    phi = float(np.sum(math.pi * d ** 3 / 6) / np.prod(L))
    shrink = min(1.0, (start_phi / phi) ** (1 / 3))
    r0 = random_positions(len(d), L, d * shrink, rng)
    if shrink == 1.0:
        return r0
    big = float(d.max())
    return compress(r0, big * shrink, big, L, rng, progress=progress, ratios=d / big)


class Jamming(NamedTuple):
    """Result of :func:`jam`: a Lubachevsky–Stillinger compression run until its pressure
    diverges.

    positions : (N, 3) centres [m], row i the centre of sphere i; diameters : (N,) σ_i [m] at
    the end; phi : solid fraction Σ π σ_i³/6 / V reached; Z : reduced pressure PV/(N k T) of
    the last rescaling interval; phi_J : the free-volume estimate φ/(1 − 3/Z) of the jamming
    point (docs/physics.md §3.8); collisions_per_particle : collisions per sphere in all;
    history : (K, 2) rows (φ, Z), one per rescaling interval.
    """

    positions: np.ndarray
    diameters: np.ndarray
    phi: float
    Z: float
    phi_J: float
    collisions_per_particle: float
    history: np.ndarray


#: :func:`jam` stops when the reduced pressure PV/(NkT) exceeds this
JAM_PRESSURE = 1e3


def jam(diameters: np.ndarray, L, rng, growth_rate: float = GROWTH_RATE,
        z_stop: float = JAM_PRESSURE, start_phi: float = START_PHI, T: float = 1.0,
        max_cpp: float = 20000.0) -> Jamming:
    """Compress spheres of diameters σ_i (N,) [m] in the periodic box L until they jam.

    Random insertion with every diameter scaled by one factor down to ``start_phi``, then a
    Lubachevsky–Stillinger compression growing all diameters in proportion
    (σ_i(t) = σ_i⁰ (1 + s t/σ_max⁰), s = ``growth_rate`` √T for the largest sphere) and unit
    masses, the speeds rescaled to T every 2 collisions per sphere. In each rescaling
    interval Δt the reduced pressure follows from the collision virial,

        Z = PV/(N k T) = 1 + Σ_coll |J·n̂| d_ij(t) / (3 N m T Δt),

    J the impulse of a collision, n̂ its normal, d_ij(t) the contact distance then. Near
    jamming the free-volume form Z ≈ 3/(1 − φ/φ_J) holds (Salsburg & Wood 1962; Donev,
    Torquato & Stillinger, J. Comput. Phys. 202, 737 (2005)); the compression stops once
    Z > ``z_stop`` and returns φ_J = φ/(1 − 3/Z). A faster growth jams lower. Raises
    :class:`ConfigError` after ``max_cpp`` collisions per sphere.
    """
    from .._core import codes
    from ..box import make_box
    from ..engine import Engine
    from ..state import elastic_law, new_particles
    from .initial import random_positions
    from .velocities import maxwellian_velocities

    L = np.asarray(L, float)
    d = np.asarray(diameters, float)
    n = len(d)
    volume = float(np.prod(L))
    phi_d = float(np.sum(math.pi * d ** 3 / 6) / volume)
    shrink = (start_phi / phi_d) ** (1 / 3)
    r0 = random_positions(n, L, d * shrink, rng)
    big = float(d.max())
    sigma0 = big * shrink
    # an upper bound on the final size: φ = 0.76, above any jammed random packing
    sigma_max = sigma0 * (0.76 / start_phi) ** (1 / 3)
    growth = growth_rate * math.sqrt(T)
    law = elastic_law(sigma0, growth)
    v = maxwellian_velocities(n, T, rng)
    radius = 0.5 * sigma0 * d / big
    eng = Engine(new_particles(r0, v, np.zeros((n, 3)), np.ones(n), radius=radius),
                 make_box(L), law, buffer_capacity=1 << 16, max_sigma=sigma_max)
    chunk = max(1, int(RESCALE_CPP * n / 2))
    virial = [0.0]

    def on_events(buf, m):
        sel = buf.kind[:m] == codes.EVENT_PAIR
        jn = np.abs(np.sum(buf.impulse[:m][sel] * buf.normal[:m][sel], axis=1))
        rad = eng.p.radius  # type: ignore[union-attr]  # built as MixedParticles above
        dij = (rad[buf.i[:m][sel]] + rad[buf.j[:m][sel]]) * (1 + growth * buf.time[:m][sel]
                                                              / sigma0)
        virial[0] += float(np.sum(jn * dij))

    history = []
    t_end = (sigma_max - sigma0) / growth
    Z = 1.0
    while True:
        t0 = eng.time
        virial[0] = 0.0
        eng.advance(t_end, max_collisions=chunk, on_events=on_events)
        eng.stream_all()
        speed2 = float(np.mean(np.sum(eng.p.v ** 2, axis=1)) / 3)
        dt = eng.time - t0
        if dt > 0:
            Z = 1.0 + virial[0] / (3 * n * 0.5 * (T + speed2) * dt)
            scale = 1 + growth * eng.time / sigma0
            history.append((phi_d * (shrink * scale) ** 3, Z))
        eng.p.v[:] *= math.sqrt(T / speed2)
        eng.repredict()
        if Z > z_stop:
            break
        if eng.collisions > max_cpp * n / 2 or eng.time >= t_end:
            raise ConfigError(f"jamming compression: reduced pressure {Z:.4g} after "
                              f"{eng.collisions} collisions, below z_stop = {z_stop}; raise "
                              "max_cpp or lower z_stop")
    scale = 1 + growth * eng.time / sigma0
    phi = phi_d * (shrink * scale) ** 3
    return Jamming(eng.in_id_order(eng.positions()).copy(), d * shrink * scale, phi, Z,
                   phi / (1 - 3 / Z), 2 * eng.collisions / n, np.array(history))


def fcc_slab(L, sigma: float, z_min: float, z_max: float, phi: float = 0.62,
             orientation: str = "100"):
    """Sites of an fcc slab between heights z_min and z_max, periodic in x and y.

    The lattice is chosen near solid fraction ``phi`` and made commensurate with the periodic
    plate: "100" puts cube faces parallel to the walls (in-plane cells n_x × n_y with
    a = L/n), "111" close-packed planes (ABC stacking, rows of n_x sites, 2 m rows). The
    in-plane fit changes the lattice constant slightly, so the slab's actual solid fraction is
    returned too: (sites (M, 3), actual φ, nearest-neighbour distance).
    """
    Lx, Ly = float(L[0]), float(L[1])
    a_target = (4 * math.pi * sigma ** 3 / 6 / phi) ** (1 / 3)
    if orientation == "100":
        nx = max(1, round(Lx / a_target))
        ny = max(1, round(Ly / a_target))
        ax, ay = Lx / nx, Ly / ny
        az = 0.5 * (ax + ay)
        sites = []
        k = 0
        while z_min + k * az / 2 <= z_max + 1e-12:
            zk = z_min + k * az / 2
            for i in range(nx):
                for j in range(ny):
                    if k % 2 == 0:
                        sites.append((i * ax, j * ay, zk))
                        sites.append(((i + 0.5) * ax, (j + 0.5) * ay, zk))
                    else:
                        sites.append(((i + 0.5) * ax, j * ay, zk))
                        sites.append((i * ax, (j + 0.5) * ay, zk))
            k += 1
        nn = min(math.hypot(ax, ay) / 2, math.hypot(ax, az) / 2, math.hypot(ay, az) / 2)
        cell_volume = ax * ay * az / 4
    elif orientation == "111":
        d = a_target / math.sqrt(2)
        nx = max(1, round(Lx / d))
        my = max(1, round(Ly / (d * math.sqrt(3))))
        dx = Lx / nx
        h = Ly / (2 * my)  # row spacing
        dz = math.sqrt(2.0 / 3.0) * 0.5 * (dx + 2 * h / math.sqrt(3))
        shifts = ((0.0, 0.0), (dx / 2, h / 3), (0.0, 2 * h / 3))
        sites = []
        k = 0
        while z_min + k * dz <= z_max + 1e-12:
            sx, sy = shifts[k % 3]
            for row in range(2 * my):
                off = (dx / 2) * (row % 2)
                for i in range(nx):
                    sites.append((i * dx + off + sx, row * h + sy, z_min + k * dz))
            k += 1
        nn = min(dx, math.hypot(dx / 2, h), math.sqrt((dx / 2) ** 2 + (h / 3) ** 2 + dz ** 2))
        cell_volume = dx * h * dz
    else:
        raise ConfigError(f"[initial] crystal_orientation = {orientation!r}: expected '100' or "
                          "'111'")
    if nn < sigma * (1 + 1e-9):
        raise ConfigError(f"fcc slab at phi = {phi}: neighbour distance {nn:.4g} < diameter "
                          f"{sigma:.4g} after fitting the periodic plate; lower crystal_phi")
    site_array = np.array(sites)
    site_array[:, :2] = np.mod(site_array[:, :2], [Lx, Ly])
    actual_phi = math.pi * sigma ** 3 / 6 / cell_volume
    return site_array, actual_phi, nn


def mixture_between_walls(diameters: np.ndarray, L, rng, xy_bottom: np.ndarray,
                          xy_top: np.ndarray, wall_diameter: float,
                          start_phi: float = START_PHI, progress=None) -> np.ndarray:
    """Centres (N, 3) [m] of spheres of diameters σ_i (N,) [m] between two walls of
    hemispheres (diameter ``wall_diameter``, centres ``xy_bottom`` at z = 0 and ``xy_top`` at
    z = H, each (M, 2)), row i the centre of sphere i, each in [σ_i/2, H − σ_i/2].

    Random sequential insertion, largest first, clear of the hemispheres, at the case's solid
    fraction φ = Σ π σ_i³/(6 Lx Ly H) when it is at most ``start_phi``; above, insertion with
    every diameter (hemispheres included) scaled by one factor down to ``start_phi``, then a
    Lubachevsky–Stillinger compression between the walls growing all of them in proportion
    (:func:`compress`).
    """
    from .._core.insertion import insert_candidates_mixed

    Lx, Ly, H = (float(x) for x in L)
    d = np.asarray(diameters, float)
    N = len(d)
    phi = float(np.sum(math.pi * d ** 3 / 6) / (Lx * Ly * H))
    shrink = min(1.0, (start_phi / phi) ** (1 / 3))
    walls = np.concatenate([np.c_[xy_bottom, np.zeros(len(xy_bottom))],
                            np.c_[xy_top, np.full(len(xy_top), H)]])
    M = len(walls)
    big = max(float(d.max()), float(wall_diameter))
    # z is not periodic: pad the insertion box so that no sphere meets an image through z
    pad = 2.0 * big
    Lins = np.array([Lx, Ly, H + pad])
    ncell = np.maximum(1, np.floor(Lins / (big * shrink))).astype(np.int64)
    order = np.argsort(-d, kind="stable")
    # the hemispheres go in first with radius 0 (they may touch each other), then get theirs
    radius = np.r_[np.zeros(M), d[order] * shrink / 2]
    pos = np.empty((M + N, 3))
    head = np.full(int(np.prod(ncell)), -1, np.int64)
    nxt = np.full(M + N, -1, np.int64)
    obs = walls.copy()
    obs[:, :2] = np.mod(obs[:, :2], (Lx, Ly))
    obs[:, 2] += pad / 2
    have = insert_candidates_mixed(np.ascontiguousarray(obs), Lins, radius, M, pos, 0, head,
                                   nxt, ncell)
    radius[:M] = 0.5 * wall_diameter * shrink
    sizes, first = np.unique(-d[order], return_index=True)
    ends = list(first[1:] + M) + [M + N]
    for size, end in zip(-sizes, ends, strict=True):
        a = 0.5 * size * shrink
        drawn = 0
        while have < end:
            if drawn > 5000 * N:
                raise ConfigError(f"random insertion between walls placed {have - M} of {N} "
                                  f"spheres of the mixture (diameter {size:.4g} next); lower "
                                  "the solid fraction")
            cand = rng.random((max(4096, N), 3))
            cand[:, :2] *= (Lx, Ly)
            cand[:, 2] = a + cand[:, 2] * (H - 2 * a) + pad / 2
            drawn += len(cand)
            have = insert_candidates_mixed(cand, Lins, radius, end, pos, have, head, nxt, ncell)
    r = np.empty((N, 3))
    r[order] = pos[M:]
    r[:, 2] -= pad / 2
    if shrink == 1.0:
        return r
    ratios = np.r_[d, np.full(M, wall_diameter)] / big
    return compress(r, big * shrink, big, (Lx, Ly, H), rng, progress=progress, ratios=ratios,
                    walls={"xy_bottom": xy_bottom, "xy_top": xy_top, "z": (0.0, H)})
