"""Case → engine inputs: the one place below the CLI that turns a case into what the engine runs.

Everything the engine needs is derived here from a validated :class:`~granflow.config.Case`:

* :func:`intervals`: the sampling and frame intervals (about two mean free times by default);
* :func:`collision_law`: the :class:`~granflow.state.Law` (docs/physics.md §1–§2);
* :func:`simulation_box`: the :class:`~granflow.state.Box` (periodic, Lees–Edwards, or walls
  with gravity and a loaded top wall, docs/physics.md §3.5–§3.7);
* :func:`initial_state`: positions, velocities, angular velocities, inverse masses and the box,
  from the builders the case asks for;
* :func:`make_engine`: the :class:`~granflow.engine.Engine` of a case, new or restored.

Observers read their own sections in their ``from_case``; nothing else reads the case.
"""
from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .box import make_box
from .builders.initial import (
    INSERTION_PHI_MAX,
    fcc_positions,
    melt_lattice,
    random_positions,
    read_state_file,
)
from .builders.packing import mixture_between_walls, mixture_packing, packing
from .builders.shear_cell import (
    crystal_and_fluid,
    frame_time,
    packed_between_walls,
    shifted_layout,
    wall_layouts,
)
from .builders.velocities import (
    add_shear_profile,
    angular_velocities,
    maxwellian_velocities,
    mixture_velocities,
)
from .builders.walls import wall_slots
from .config import Case, read_file_sizes
from .engine import Engine, check_no_overlap
from .errors import ConfigError, OverlapError, StartError
from .state import Box, Law, new_particles

_log = logging.getLogger(__name__)

#: a recollision within this fraction of the estimated mean free time counts as "rapid"
COLLAPSE_FRACTION = 1e-7
#: the loaded wall's acceleration is updated every this fraction of the sampling interval
LOAD_UPDATE_FRACTION = 0.5
#: trajectory frames are written every this many samples unless [run] frame_interval says
FRAMES_PER_SAMPLE = 10


class Intervals(NamedTuple):
    """Simulated-time intervals [s] between samples (observers, series) and between frames."""

    sample: float
    frame: float


class StartState(NamedTuple):
    """What a run starts from: per-slot arrays over particles and wall hemispheres.

    r, v, omega : (N + M, 3) positions [m], velocities [m/s], angular velocities [1/s]
    inv_mass : (N + M,) inverse masses [1/kg], 0 for hemispheres
    box : the engine :class:`~granflow.state.Box`
    info : facts about the start for ``summary.json`` (crystal, wall hemispheres, file time)
    radius : (N + M,) radii σ_i/2 [m] of a mixture, or None (one diameter, ``case.sigma``)
    """

    r: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    inv_mass: np.ndarray
    box: Box
    info: dict
    radius: np.ndarray | None = None


def default_sample_interval(case: Case) -> float:
    """About two mean free times: 2/f_c with the Enskog collision frequency
    f_c = 4 n σ² g0 √(πT) (docs/physics.md §4.5), the Carnahan–Starling g0 and the initial
    temperature, or the kinetic-theory steady temperature of a sheared run (docs/physics.md §8.1).
    """
    from .theory import T_star, carnahan_starling

    phi = case.particles.phi
    sigma = case.sigma
    T = case.initial.temperature
    if case.lees_edwards and case.collision.e0 < 1.0:
        T = max(T, float(T_star(phi, case.collision.e0, g0="cs")) * (sigma * case.shear_rate) ** 2)
    n = case.N / float(np.prod(case.L))
    f_c = 4 * n * sigma ** 2 * float(carnahan_starling(phi)) * math.sqrt(math.pi * T)
    return 2.0 / f_c


def intervals(case: Case) -> Intervals:
    """The case's sampling and frame intervals, defaults filled."""
    sample = case.run.sample_interval or default_sample_interval(case)
    frame = case.run.frame_interval or FRAMES_PER_SAMPLE * sample
    return Intervals(sample, frame)


def collision_law(case: Case) -> Law:
    """The collision parameters of a case (docs/physics.md §1–§2).

    ``collapse_time`` flags a recollision faster than :data:`COLLAPSE_FRACTION` of the mean
    free time as inelastic collapse; a smooth case (μ = 0) gets β0 = −1 (no tangential change).
    """
    c = case.collision
    return Law(sigma=case.sigma, K=c.K, restitution=0 if c.restitution == "constant" else 1,
               e0=c.e0, V0=c.V0, alpha=c.alpha, mu=c.mu, beta0=c.beta0 if c.mu > 0 else -1.0,
               tc=c.tc, overlap_tol=1e-9,
               collapse_time=COLLAPSE_FRACTION * 0.5 * default_sample_interval(case))


def simulation_box(case: Case, n_bottom: int = 0, n_top: int = 0,
                   sample_interval: float | None = None) -> Box:
    """The engine box of a case: periodic or Lees–Edwards edges, or, for a walled case with
    ``n_bottom`` and ``n_top`` hemispheres, the plates at rest at z = 0 and H at t = 0, gravity
    and the top wall's load (mass, normal force, update interval).
    """
    if not case.walled:
        return make_box(case.L, case.shear_rate, case.lees_edwards)
    N = case.N
    Lx, Ly, H = case.L
    load = None
    if case.load is not None:
        lo = case.load
        mass = (lo.wall_mass_particles if lo.wall_mass_particles is not None
                else float(n_top)) * case.mass
        if sample_interval is None:
            sample_interval = intervals(case).sample
        dt = lo.update_interval if lo.update_interval is not None else (
            LOAD_UPDATE_FRACTION * sample_interval)
        load = (mass, case.load_pressure * Lx * Ly, dt)
    return make_box((Lx, Ly, case.box_height), gravity=case.gravity_z, load=load,
                    walls={"first": (N, N + n_bottom, N + n_bottom + n_top), "z": (0.0, H),
                           "ux": case.wall_velocities})


def z_planes(case: Case) -> tuple[float, ...]:
    """Heights whose crossings the engine records: the faces of a labelling slab."""
    lab = case.labelling
    return (lab.z0, lab.z0 + lab.thickness) if lab is not None else ()


def _rough_omega(case: Case, N: int, rng: np.random.Generator) -> np.ndarray:
    c = case.collision
    return angular_velocities(N, case.initial.temperature, case.sigma, c.K, c.mu > 0, rng)


def _periodic_positions(case: Case, rng: np.random.Generator, progress=None
                        ) -> tuple[np.ndarray, np.ndarray | None]:
    ini = case.initial
    N, L, sigma, phi = case.N, case.L, case.sigma, case.particles.phi
    if ini.kind == "packing":
        return packing(N, L, sigma, rng, progress=progress), None
    if ini.kind == "random":
        if phi <= INSERTION_PHI_MAX:
            return random_positions(N, L, sigma, rng), None
        return melt_lattice(fcc_positions(N, L, sigma, rng), L, sigma,
                            ini.melt_collisions_per_particle, rng), None
    if ini.kind == "fcc":
        return fcc_positions(N, L, sigma, rng), None
    if ini.kind == "file" and ini.file is not None:
        return read_state_file(Path(ini.file), N, L)
    raise ConfigError(f"[initial] kind = {ini.kind!r} is not available in a periodic box; use "
                      "'random', 'fcc', 'packing' or 'file'")


def _mixture_positions(case: Case, rng: np.random.Generator, progress=None
                       ) -> tuple[np.ndarray, np.ndarray | None]:
    """A mixture's centres (row i: particle i, of diameter ``case.diameters()[i]``): random
    insertion, largest first, up to φ = 0.25, above that (and for 'packing') a
    Lubachevsky–Stillinger compression of the mixture; or a saved state.
    """
    ini = case.initial
    diam = case.diameters()
    if ini.kind == "random" and case.particles.phi <= INSERTION_PHI_MAX:
        return random_positions(case.N, case.L, diam, rng), None
    if ini.kind in ("random", "packing"):
        return mixture_packing(diam, case.L, rng, progress=progress), None
    if ini.kind == "file" and ini.file is not None:
        _check_file_diameters(case, diam)
        return read_state_file(Path(ini.file), case.N, case.L)
    raise ConfigError(f"[initial] kind = {ini.kind!r} is not available for a mixture; use "
                      "'random', 'packing' or 'file'")


def _check_file_diameters(case: Case, diam: np.ndarray) -> None:
    """A start file's own diameters (if it has them) must be the case's σ_i, particle by
    particle (to 1e-12 relative).
    """
    sizes = read_file_sizes(str(case.initial.file))
    if sizes is None:
        return
    have = np.broadcast_to(np.asarray(sizes[0], float), diam.shape) if np.ndim(sizes[0]) == 0 \
        else sizes[0]
    if have.shape != diam.shape or not np.allclose(have, diam, rtol=1e-12, atol=0):
        bad = "shape" if have.shape != diam.shape else (
            f"particle {int(np.argmax(~np.isclose(have, diam, rtol=1e-12, atol=0)))}")
        raise ConfigError(f"[initial] file = {case.initial.file!r}: its diameters differ from "
                          f"the case's ({bad}); drop [particles] species / size_distribution "
                          "to take the file's sizes, or start from a file of this case")


def _mixture_start(case: Case, rng: np.random.Generator, progress=None) -> StartState:
    L = case.L
    r, v = _mixture_positions(case, rng, progress)
    diam = case.diameters()
    try:
        check_no_overlap(r, L, diam)
    except OverlapError as exc:
        raise OverlapError(f"initial state of case {case.name!r}: {exc}") from None
    mass = case.masses()
    c = case.collision
    v_th, omega = mixture_velocities(mass, case.initial.temperature, c.K, diam, c.mu > 0, rng)
    if v is None:
        v = add_shear_profile(v_th, r[:, 2], case.shear_rate, L[2])
    return StartState(r, v, omega, 1.0 / mass, simulation_box(case), {}, radius=diam / 2)


def _periodic_start(case: Case, rng: np.random.Generator, progress=None) -> StartState:
    if case.sized:
        return _mixture_start(case, rng, progress)
    N, L = case.N, case.L
    r, v = _periodic_positions(case, rng, progress)
    try:
        check_no_overlap(r, L, case.sigma)
    except OverlapError as exc:
        raise OverlapError(f"initial state of case {case.name!r}: {exc}") from None
    if v is None:
        v = add_shear_profile(maxwellian_velocities(N, case.initial.temperature, rng), r[:, 2],
                              case.shear_rate, L[2])
    omega = _rough_omega(case, N, rng)
    return StartState(r, v, omega, np.full(N, 1.0 / case.mass), simulation_box(case), {})


def _walled_start(case: Case, rng: np.random.Generator, progress=None) -> StartState:
    ini, walls = case.initial, case.walls
    assert walls is not None  # a walled case always has its [walls] section
    N = case.N
    Lx, Ly, H = case.L
    sigma = case.sigma
    xyb, xyt = wall_layouts(walls.arrangement, walls.count, walls.seed, Lx, Ly, sigma)
    if case.sized:
        return _walled_mixture_start(case, rng, xyb, xyt, progress)
    info: dict[str, Any] = {}
    if ini.kind in ("random", "packing"):
        r_mob = packed_between_walls(N, case.L, sigma, rng, xyb, xyt, progress)
    elif ini.kind == "crystal-fluid" and ini.crystal_z is not None:
        r_mob, info = crystal_and_fluid(N, case.L, sigma, rng, xyb, xyt,
                                        (ini.crystal_z[0], ini.crystal_z[1]), ini.crystal_phi,
                                        ini.crystal_orientation, progress)
    elif ini.kind == "file" and ini.file is not None:
        r_mob, _ = read_state_file(Path(ini.file), N, case.L, wrap_z=False)
        info = {"file_time": frame_time(Path(ini.file))}
    elif ini.kind == "sheared-packing":
        return _sheared_packing(case, rng, xyb, xyt, progress)
    else:
        raise ConfigError(f"[initial] kind = {ini.kind!r} is not available between walls; "
                          "use 'packing', 'random', 'crystal-fluid', 'sheared-packing' or 'file'")
    ub, ut = case.wall_velocities
    t_file = info.get("file_time") or 0.0
    if t_file:
        # a saved run's particles sit between walls that have moved on since t = 0
        xyb, xyt = shifted_layout(xyb, ub, t_file, Lx), shifted_layout(xyt, ut, t_file, Lx)
    r_w, v_w = wall_slots(xyb, xyt, 0.0, H, ub, ut)
    T = ini.temperature
    v_mob = maxwellian_velocities(N, T, rng)
    v_mob[:, 0] += ub + (ut - ub) * r_mob[:, 2] / H
    r = np.concatenate([r_mob, r_w])
    v = np.concatenate([v_mob, v_w])
    omega = np.concatenate([_rough_omega(case, N, rng), np.zeros((len(r_w), 3))])
    inv_mass = np.r_[np.full(N, 1.0 / case.mass), np.zeros(len(r_w))]
    box = simulation_box(case, len(xyb), len(xyt))
    info["wall_hemispheres"] = [len(xyb), len(xyt)]
    return StartState(r, v, omega, inv_mass, box, info)


def _walled_mixture_start(case: Case, rng: np.random.Generator, xyb: np.ndarray,
                          xyt: np.ndarray, progress=None) -> StartState:
    """A mixture between walls of hemispheres of the number-mean diameter σ̄ = Σ x_s σ_s
    (``case.sigma``; docs/physics.md §3.6): random insertion largest first, compressed
    (Lubachevsky–Stillinger, all diameters in proportion) above φ = 0.25, or a saved state;
    equipartition velocities and spins about the linear profile between the wall velocities.
    """
    ini = case.initial
    N = case.N
    Lx, Ly, H = case.L
    diam = case.diameters()
    info: dict[str, Any] = {}
    v_file = None
    if ini.kind in ("random", "packing"):
        r_mob = mixture_between_walls(diam, case.L, rng, xyb, xyt, case.sigma, progress=progress)
    elif ini.kind == "file" and ini.file is not None:
        _check_file_diameters(case, diam)
        r_mob, v_file = read_state_file(Path(ini.file), N, case.L, wrap_z=False)
        info = {"file_time": frame_time(Path(ini.file))}
    else:
        raise ConfigError(f"[initial] kind = {ini.kind!r} is not available for a mixture "
                          "between walls; use 'random', 'packing' or 'file'")
    ub, ut = case.wall_velocities
    t_file = info.get("file_time") or 0.0
    if t_file:
        xyb, xyt = shifted_layout(xyb, ub, t_file, Lx), shifted_layout(xyt, ut, t_file, Lx)
    r_w, v_w = wall_slots(xyb, xyt, 0.0, H, ub, ut)
    radius = np.r_[diam, np.full(len(r_w), case.sigma)] / 2
    r = np.concatenate([r_mob, r_w])
    try:
        # the mobile spheres among themselves in a box too tall for contacts through z, then
        # against the hemispheres
        check_no_overlap(r_mob, (Lx, Ly, 4.0 * H + 4.0 * float(diam.max())), diam)
    except OverlapError as exc:
        raise OverlapError(f"initial state of case {case.name!r}: {exc}") from None
    _check_wall_clearance(r_mob, r_w, diam, (Lx, Ly), wall_sigma=case.sigma)
    mass = case.masses()
    c = case.collision
    v_mob, omega = mixture_velocities(mass, ini.temperature, c.K, diam, c.mu > 0, rng)
    v_mob[:, 0] += ub + (ut - ub) * r_mob[:, 2] / H
    if v_file is not None:
        v_mob = v_file
    v = np.concatenate([v_mob, v_w])
    omega = np.concatenate([omega, np.zeros((len(r_w), 3))])
    inv_mass = np.r_[1.0 / mass, np.zeros(len(r_w))]
    box = simulation_box(case, len(xyb), len(xyt))
    info["wall_hemispheres"] = [len(xyb), len(xyt)]
    return StartState(r, v, omega, inv_mass, box, info, radius=radius)


def _sheared_packing(case: Case, rng: np.random.Generator, xyb: np.ndarray, xyt: np.ndarray,
                     progress=None) -> StartState:
    """A crystal grown by the shear itself (the thesis's §4.2 start; docs/physics.md §3.6).

    A Lubachevsky–Stillinger packing is sheared between irregular walls of the case's count and
    seed, with the case's collision law and wall speeds, one unit of strain γt at a time, until
    the global Q6 (thesis eq. 3.16) of the region ``[initial] crystal_z`` reaches
    ``q6_threshold``; the particles then keep their positions, velocities and spins, and the
    case's own walls take over at the places they have moved to. The shear, not the builder,
    chooses the crystal's orientation. A region that is still below the threshold at
    ``max_strain`` is a :class:`~granflow.errors.StartError` with its Q6 history.
    """
    from .analysis.steinhardt import Steinhardt
    from .frame import Frame, FrameBox

    ini, walls = case.initial, case.walls
    assert walls is not None and ini.crystal_z is not None  # checked by the config rules
    # irregular walls at the case's count, or at most 45 % cover (random placement jams near
    # 55 %) when the case's own walls are a denser regular array
    cover = walls.count * math.pi * case.sigma ** 2 / 4 / (case.L[0] * case.L[1])
    count = walls.count if cover <= 0.45 else int(walls.count * 0.45 / cover)
    # the cell search, whatever the case's: the trajectory is chaotic, so the search (lists give
    # the same dynamics to round-off) would change at which strain, if any, the region first
    # orders, and the dense study's sheared-packing outcomes were found with cells
    shear = case.with_overrides(["initial.kind='packing'", "walls.arrangement='irregular'",
                                 f"walls.count={count}", "engine.neighbour_search='cells'"])
    eng = make_engine(shear, _walled_start(shear, rng, progress))
    N, (Lx, Ly, H) = case.N, case.L
    gamma = case.apparent_shear_rate
    q6 = Steinhardt(case.sigma, l=(6,), z_range=ini.crystal_z)
    history: list[tuple[float, float]] = []
    strain = 0.0
    while True:
        eng.stream_all()
        r = eng.p.r[:N].copy()  # walled slots keep their order: the first N are the particles
        r[:, :2] = np.mod(r[:, :2], (Lx, Ly))
        q = float(q6.compute(Frame(FrameBox.from_state(eng.box, eng.time), r)).Q[0])
        history.append((strain, q))
        _log.info("sheared packing: strain %g, Q6 of z in %s = %.3f", strain, list(ini.crystal_z), q)
        if q >= ini.q6_threshold:
            break
        if strain >= ini.max_strain:
            raise StartError(
                f"case {case.name!r}: [initial] kind = 'sheared-packing' did not order the region "
                f"z in {list(ini.crystal_z)}: Q6 = {q:.3f} < q6_threshold = {ini.q6_threshold} "
                f"after a strain of {strain:g} (max_strain); Q6 by strain: "
                + ", ".join(f"{s:g}: {x:.3f}" for s, x in history[:: max(1, len(history) // 8)]))
        eng.advance(eng.time + 1.0 / gamma)
        strain += 1.0
    t_shear = eng.time
    ub, ut = case.wall_velocities
    xyb, xyt = shifted_layout(xyb, ub, t_shear, Lx), shifted_layout(xyt, ut, t_shear, Lx)
    r_w, v_w = wall_slots(xyb, xyt, 0.0, H, ub, ut)
    _check_wall_clearance(r, r_w, case.sigma, (Lx, Ly))
    r_all = np.concatenate([r, r_w])
    v_all = np.concatenate([eng.p.v[:N], v_w])
    omega = np.concatenate([eng.p.omega[:N], np.zeros((len(r_w), 3))])
    inv_mass = np.r_[np.full(N, 1.0 / case.mass), np.zeros(len(r_w))]
    info = {"wall_hemispheres": [len(xyb), len(xyt)], "crystal_z": list(ini.crystal_z),
            "sheared_packing": {"strain": strain, "time": t_shear, "q6": history[-1][1],
                                "q6_history": [list(h) for h in history]}}
    return StartState(r_all, v_all, omega, inv_mass, simulation_box(case, len(xyb), len(xyt)),
                      info)


def _check_wall_clearance(r: np.ndarray, r_wall: np.ndarray, sigma, Lxy,
                          wall_sigma: float | None = None) -> None:
    """Raise :class:`StartError` if a particle overlaps a hemisphere of the new walls.

    ``sigma``: the particles' diameter [m], or (N,) diameters of a mixture; ``wall_sigma``
    the hemispheres' (default ``sigma``). Sphere i overlaps a hemisphere closer than
    (σ_i + σ_w)/2; the nearest hemisphere is the one to check.
    """
    from scipy.spatial import cKDTree

    if not len(r_wall):
        return
    contact = 0.5 * (np.asarray(sigma, float) + (sigma if wall_sigma is None else wall_sigma))
    reach = float(np.max(contact))
    lo = min(r[:, 2].min(), r_wall[:, 2].min())
    span = 4.0 * (max(r[:, 2].max(), r_wall[:, 2].max()) - lo) + 1.0
    box = (Lxy[0], Lxy[1], span)  # z never wraps: the box is far taller than the cell
    shift = np.array([0.0, 0.0, -lo + 0.25 * span])
    b = cKDTree(np.mod(r_wall + shift, box), boxsize=box)
    d, _ = b.query(np.mod(r + shift, box), distance_upper_bound=reach)
    bad = np.flatnonzero(d < contact * (1 - 1e-9))
    if len(bad):
        raise StartError(f"start between walls: particle {int(bad[0])} at {r[bad[0]].tolist()} "
                         f"overlaps a hemisphere of the case's walls ({len(bad)} particles do); "
                         "use the same wall arrangement for the shear and the run")


def initial_state(case: Case, rng: np.random.Generator | None = None,
                  progress=None) -> StartState:
    """The starting state of a case, drawn from ``rng`` (default: seeded with [initial] seed).

    Periodic boxes: random insertion (φ ≤ 0.25) or a melted fcc lattice, an fcc lattice, a
    Lubachevsky–Stillinger packing, or a saved state; Maxwellian velocities at the initial
    temperature plus the Lees–Edwards shear profile. Walled cells: two hemisphere layouts, a
    packing or a crystal slab with fluid between them, the linear profile between the wall
    velocities. An overlapping supplied state is an :class:`~granflow.errors.OverlapError`.
    """
    rng = rng if rng is not None else np.random.default_rng(case.initial.seed)
    if case.walled:
        return _walled_start(case, rng, progress)
    return _periodic_start(case, rng, progress)


def make_engine(case: Case, start: StartState | None = None, restored: dict | None = None
                ) -> Engine:
    """The engine of a case: from a :class:`StartState`, or from the state tuples of a
    checkpoint (``restored``: particles, box, cells, calendar, control, neighbours, ids).
    """
    law = collision_law(case)
    capacity = case.run.buffer_size
    if restored is not None:
        return Engine(restored["particles"], restored["box"], law, buffer_capacity=capacity,
                      cells=restored["cells"], calendar=restored["calendar"],
                      control=restored["control"], neighbours=restored["neighbours"],
                      ids=restored["ids"])
    if start is None:
        start = initial_state(case)
    p = new_particles(start.r, start.v, start.omega, start.inv_mass, radius=start.radius)
    return Engine(p, start.box, law, buffer_capacity=capacity, skin=case.skin,
                  z_planes=z_planes(case))
