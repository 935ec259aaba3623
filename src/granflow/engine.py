"""The engine: the state arrays plus the compiled event loop, driven in chunks from Python.

:class:`Engine` owns the NamedTuples of :mod:`granflow.state`, calls
:func:`granflow._core.loop.run` until a stop time, hands every filled event buffer to a callback,
and turns the kernel's error bits into exceptions that name the event count, time, particles and
positions. It knows nothing of cases, files or observers (that is :mod:`granflow.simulation`).
"""
from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from . import state as st
from ._core import cells as core_cells
from ._core import codes
from ._core import loop as core_loop
from ._core import motion as core_motion
from ._core import neighbours as core_nb
from ._core import predict as core_predict
from ._core import reorder as core_reorder
from ._core.insertion import min_pair_distance2, min_scaled_distance2
from .box import make_cells, plate_heights
from .errors import ConfigError, EventLoopError, OverlapError
from .io.validate import check_state_finite


def kinetic_energy(mass: ArrayLike, v: np.ndarray, omega: np.ndarray, K: float,
                   sigma: ArrayLike) -> float:
    """Translational plus rotational kinetic energy [J] of spheres of mass ``mass`` [kg]
    and diameter ``sigma`` [m] (each a scalar or (N,)), velocities and angular velocities
    (N, 3), with I_i = K m_i σ_i²/4.
    """
    m = np.asarray(mass, dtype=float)
    if m.ndim == 0:
        m = np.full(len(v), float(m))
    inertia = K * m * np.asarray(sigma, dtype=float) ** 2 / 4
    return float(0.5 * np.sum(m * np.sum(v ** 2, axis=1))
                 + 0.5 * np.sum(inertia * np.sum(omega ** 2, axis=1)))


def check_no_overlap(r: np.ndarray, L: ArrayLike, sigma: ArrayLike, box: st.Box | None = None,
                     tol: float = 1e-9) -> None:
    """Raise :class:`OverlapError` if two spheres overlap (periodic images).

    ``sigma`` is the diameter [m] of all spheres, or (N,) diameters σ_i of a mixture: spheres
    i, j overlap when r_ij < (σ_i + σ_j)/2 (1 - tol).
    """
    # a NaN position would give the compiled search a garbage cell index
    check_state_finite(r, None, None, "positions")
    L = np.asarray(L, dtype=np.float64)
    if np.ndim(sigma) > 0:
        diam = np.asarray(sigma, dtype=np.float64)
        if diam.shape != (len(r),):
            raise ValueError(f"{diam.shape[0]} diameters for {len(r)} positions")
        ncell = np.maximum(1, np.floor(L / diam.max())).astype(np.int64)
        q, i, j = min_scaled_distance2(np.ascontiguousarray(r, dtype=np.float64), L,
                                       np.ascontiguousarray(diam / 2), ncell)
        if q < (1 - tol) ** 2:
            raise OverlapError(
                f"particles {i} and {j} overlap: centre distance "
                f"{math.sqrt(q) * (diam[i] + diam[j]) / 2:.6g} < contact distance "
                f"(σ_i + σ_j)/2 = {(diam[i] + diam[j]) / 2:.6g} (diameters {diam[i]:.6g}, "
                f"{diam[j]:.6g}; positions {r[i].tolist()} and {r[j].tolist()})")
        return
    sigma = float(sigma)  # type: ignore[arg-type]
    ncell = np.maximum(1, np.floor(L / sigma)).astype(np.int64)
    d2 = min_pair_distance2(np.ascontiguousarray(r, dtype=np.float64), L, sigma, ncell)
    if d2 < sigma * sigma * (1 - tol):
        # find the pair for the message (only on failure, so a slow search is fine)
        from scipy.spatial import cKDTree

        pos = np.mod(r, L)
        tree = cKDTree(pos, boxsize=L)
        pairs = tree.query_pairs(sigma * (1 - tol), output_type="ndarray")
        i, j = (int(pairs[0, 0]), int(pairs[0, 1])) if len(pairs) else (-1, -1)
        raise OverlapError(
            f"particles {i} and {j} overlap: centre distance {math.sqrt(d2):.6g} < diameter "
            f"{sigma:.6g} (positions {r[i].tolist() if i >= 0 else '?'} and "
            f"{r[j].tolist() if j >= 0 else '?'})")


def list_capacity(n: float, sigma: float, skin: float) -> int:
    """Room per neighbour list: 1.5 × the mean number of centres within σ + δ at number density
    n, plus 8. A list that overflows anyway is reallocated twice as long (Engine.advance).

    Measured with δ = 0.4 σ (benchmarks/README.md): the longest list stays within mean + 7 over
    30 collisions per particle (N = 32 000 at φ = 0.40–0.55, 256 000 at 0.45; DB7's crystal
    and fluid: 16 against a mean of 11.3), so 1.5 × mean + 8 leaves room at every φ ≥ 0.4 while
    the lists take 4 bytes per entry of every particle's row (2.5 × mean + 8 made DB7 402 B per
    particle).
    """
    mean = n * (4 * math.pi / 3) * (sigma + skin) ** 3
    return int(math.ceil(1.5 * mean)) + 8


def new_neighbours(N: int, sigma: float, skin: float, capacity: int,
                   walled: bool = False) -> st.Neighbours:
    """Empty neighbour lists for N particles of diameter ``sigma`` [m] with skin δ = ``skin`` [m].

    Every list has room for ``capacity`` neighbours (see :func:`list_capacity`); lists are filled
    by :meth:`Engine.build_neighbours`. ``reach2`` = (σ + δ)², ``exit_radius`` = δ/2.
    """
    kind = st.WalledNeighbours if walled else st.Neighbours
    return kind(centre=np.zeros((N, 3)), list=np.full((N, capacity), -1, np.int32),
                         count=np.zeros(N, np.int64), reach2=(sigma + skin) ** 2,
                         exit_radius=skin / 2, enabled=1)


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """Insert two zero bits between the low 21 bits of x (for a 3D Morton key)."""
    x = x.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        x = (x | (x << np.uint64(shift))) & np.uint64(mask)
    return x


def morton_key(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """Z-curve index of cells (ix, iy, iz), as uint64."""
    return _spread_bits(ix) | (_spread_bits(iy) << np.uint64(1)) | (_spread_bits(iz) << np.uint64(2))


class Engine:
    """Event-driven hard-sphere dynamics on flat arrays.

    Parameters
    ----------
    particles : :class:`granflow.state.Particles` or :class:`granflow.state.MixedParticles`
    box : :class:`granflow.state.Box`
    law : :class:`granflow.state.Law`
    buffer_capacity : int
        Collisions recorded before control returns to Python.
    cells, calendar, control, neighbours : optional
        Given when restoring a checkpoint; otherwise built, and every particle predicted.
    skin : float or None
        Neighbour-list skin δ [m] (bounding spheres of radius δ/2, :mod:`granflow._core.neighbours`);
        None searches cell stencils directly. Lists need a periodic box or walls without a load
        (not Lees–Edwards, not growing spheres).
    max_sigma : float, optional
        The largest diameter a packing compression (``law.growth`` > 0) will reach: cells are
        made at least that wide. In a mixture it is the reference diameter ``law.sigma`` grown
        to, and every σ_i grows in proportion.
    z_planes : sequence of float
        Up to two heights whose crossings are recorded in the event buffer (kind CELL, j = -1):
        the cell grid is built with faces there (see :func:`granflow.box.make_cells`).
    layers_per_slab : int, optional
        Sheared Lees–Edwards boxes: cell grids slide with the mean flow in slabs of at least
        this many z layers (default :attr:`layers_per_slab`; 0 keeps the grid at rest). Fewer
        cell crossings; the dynamics are the same (:mod:`granflow._core.cells`).
    ids : (N,) int64, optional
        Particle identity of each slot (restored from a checkpoint); slots are renumbered in cell
        order every ``reorder_every`` collisions per particle for memory locality, and
        ``ids[slot]`` follows them. The event buffer's i, j are slots.
    """

    #: renumber slots in cell order after this many collisions per particle (0 = never)
    reorder_every = 10.0
    #: Lees–Edwards cell grids slide with the flow in slabs of at least this many z layers
    #: (0 = a grid at rest); see :mod:`granflow._core.cells`
    layers_per_slab = 5

    def __init__(self, particles: st.AnyParticles, box: st.Box, law: st.Law, buffer_capacity: int = 65536,
                 cells: st.Cells | None = None, calendar: st.Calendar | None = None,
                 control: st.Control | None = None, skin: float | None = None,
                 neighbours: st.Neighbours | None = None, ids: np.ndarray | None = None,
                 max_sigma: float | None = None, z_planes: Sequence[float] = (),
                 layers_per_slab: int | None = None) -> None:
        if calendar is None:
            # a NaN position gives a garbage cell index, and the cell build writes through it
            # before any kernel check could run; the compiled loop catches what becomes
            # non-finite later (ERROR_NONFINITE)
            check_state_finite(particles.r, particles.v, particles.omega, "engine state")
        self.p = particles
        self.box = box
        self.law = law
        self.buf = st.new_buffer(buffer_capacity)
        N = particles.r.shape[0]
        self.ctl = control if control is not None else st.new_control()
        if skin is not None and neighbours is None:
            if box.lees_edwards:
                raise ConfigError("neighbour lists need a plain periodic box; Lees–Edwards runs "
                                  "search cells directly (skin = None)")
            if box.load[codes.L_MASS] != 0.0 or law.growth != 0.0:
                raise ConfigError("neighbour lists need walls at constant velocity and fixed "
                                  "diameters; runs with a loaded wall or growing spheres "
                                  "search cells directly (skin = None)")
            if box.gravity != 0.0 and not box.walls:
                raise ConfigError(f"neighbour lists under gravity = {box.gravity!r} m/s² need "
                                  "walls (a periodic box's lists are for free flight); search "
                                  "cells directly (skin = None)")
            if not skin > 0:
                raise ConfigError(f"neighbour-list skin = {skin!r}: must be > 0")
        if len(z_planes) > 2:
            raise ConfigError(f"at most two recorded z planes, got {list(z_planes)}")
        if neighbours is not None:
            self.nb = neighbours
        elif skin is not None:
            n = N / float(np.prod(box.L))
            self.nb = new_neighbours(N, law.sigma, skin,
                                     list_capacity(n, self.largest_diameter, skin),
                                     walled=bool(box.walls))
        else:
            self.nb = st.no_neighbours()
        # growing spheres (a packing) need cells as wide as the largest diameter they reach;
        # in a mixture the largest pair contact distance is at most twice the largest radius
        sigma = law.sigma if max_sigma is None else max(law.sigma, max_sigma)
        if self.mixed:
            sigma = self.largest_diameter * sigma / law.sigma
        reach = sigma + (2 * self.nb.exit_radius if self.nb.enabled else 0.0)
        if cells is None:
            if z_planes and skin is not None:
                raise ConfigError("recorded z planes need cell search (skin = None)")
            sheared = bool(box.lees_edwards) and box.shear_rate > 0
            if layers_per_slab is None:
                layers_per_slab = self.layers_per_slab
            self.cells = make_cells(box.L, reach, N, z_planes,
                                    layers_per_slab=layers_per_slab if sheared else 0,
                                    shear_rate=box.shear_rate)
            if not self.nb.enabled:
                core_cells.build(self.p, self.cells, self.box)
        else:
            self.cells = cells
        if len(z_planes) and control is None:
            k = [int(round(z / self.cells.width[2])) for z in z_planes]
            self.ctl.ints[codes.C_PLANE_LO] = k[0]
            self.ctl.ints[codes.C_PLANE_HI] = k[-1]
        if calendar is None:  # a fresh start, not a restored checkpoint
            if box.lees_edwards and box.shear_rate > 0:
                self.ctl.ints[codes.C_LE_K] = int(math.floor(
                    box.shear_rate * box.L[2] / self.cells.slabs * self.time
                    / self.cells.width[0]))
            self.cal = st.new_calendar(N)
            if self.nb.enabled:
                self._build_lists(self.nb.list.shape[1])
            else:
                core_predict.predict_all(self.p, self.cal, self.cells, self.box, self.law,
                                         self.ctl, self.time)
            self._raise_if_error()
        else:
            self.cal = calendar
        self.wall_seconds = 0.0
        self.ids = np.arange(N, dtype=np.int64) if ids is None else np.asarray(ids, np.int64)

    # --- sizes ---------------------------------------------------------------------------------
    @property
    def mixed(self) -> bool:
        """Whether the particles have diameters of their own (:class:`granflow.state.MixedParticles`)."""
        return isinstance(self.p, st.MixedParticles)

    @property
    def diameters(self) -> np.ndarray:
        """Diameter σ_i of every slot [m], (N,) (a copy; all ``law.sigma`` with one diameter)."""
        if isinstance(self.p, st.MixedParticles):
            return 2.0 * self.p.radius
        return np.full(self.N, self.law.sigma)

    @property
    def largest_diameter(self) -> float:
        """The largest diameter [m]: with it every pair contact distance (σ_i + σ_j)/2 is below."""
        if isinstance(self.p, st.MixedParticles):
            return float(2.0 * self.p.radius.max())
        return float(self.law.sigma)

    # --- compilation ----------------------------------------------------------------------------
    def kernel_calls(self) -> list[tuple[Callable, tuple]]:
        """Every compiled kernel this engine can call from Python, each with arguments of the
        exact types it will pass (its own state tuples, a float time, an int64 count).

        numba compiles one machine-code version per distinct tuple of argument types (a sliding
        cell grid, for instance, is a type of its own), so these are the versions this engine
        needs and no others.
        """
        p, cal, cells, box, law, nb, ctl = (self.p, self.cal, self.cells, self.box, self.law,
                                            self.nb, self.ctl)
        t = self.time
        calls: list[tuple[Callable, tuple]] = [
            (core_loop.run, (p, cal, cells, box, law, nb, self.buf, ctl, t, 1)),
            (core_motion.stream_all, (p, box, t)),
        ]
        if nb.enabled:
            calls += [(core_nb.build_lists, (p, cells, box, nb, ctl, t)),
                      (core_nb.predict_all_nl, (p, cal, box, law, nb, ctl, t))]
        else:
            calls += [(core_cells.build, (p, cells, box)),
                      (core_predict.predict_all, (p, cal, cells, box, law, ctl, t))]
        if not box.walls:
            calls.append((core_reorder.permute, (p, cal, cells, nb, np.zeros(0, np.int64))))
        return calls

    def warm_up(self) -> float:
        """Compile (or load from numba's on-disk cache) every kernel version this engine will
        run, without running any of them; returns the seconds it took.

        Called before a run's clock starts, so that no compilation is timed as simulation.
        With ``NUMBA_DISABLE_JIT=1`` there is nothing to compile (0 s).
        """
        import numba

        t0 = _time.perf_counter()
        for kernel, args in self.kernel_calls():
            compile_for = getattr(kernel, "compile", None)
            if compile_for is None:  # numba's JIT is disabled: plain Python functions
                continue
            compile_for(tuple(numba.typeof(a) for a in args))
        return _time.perf_counter() - t0

    # --- clock and counters -------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time of the engine's clock [s]: every particle's delayed state is valid up to it."""
        return float(self.ctl.floats[codes.F_TIME])

    @property
    def N(self) -> int:
        """Number of slots (mobile particles and wall hemispheres)."""
        return self.p.r.shape[0]

    @property
    def events(self) -> int:
        """Events executed so far (collisions, crossings, Lees–Edwards shifts, load updates, stale pops)."""
        return int(self.ctl.ints[codes.C_EVENTS])

    @property
    def collisions(self) -> int:
        """Collisions executed so far: pair and plate contacts, interior and with walls."""
        return int(self.ctl.ints[codes.C_COLLISIONS])

    def counters(self) -> dict[str, int]:
        """The loop's counters by name: events, collisions, cell crossings, stale pops, Lees–Edwards
        shifts, wall and plate collisions, load updates and box-edge wraps of sliding cells.
        """
        c = self.ctl.ints
        return {"events": int(c[codes.C_EVENTS]), "collisions": int(c[codes.C_COLLISIONS]),
                "cell_crossings": int(c[codes.C_CELL_CROSSINGS]), "stale": int(c[codes.C_STALE]),
                "le_shifts": int(c[codes.C_LE_SHIFTS]),
                "wall_collisions": int(c[codes.C_WALL_COLLISIONS]),
                "plate_collisions": int(c[codes.C_PLATE_COLLISIONS]),
                "load_updates": int(c[codes.C_LOAD_UPDATES]),
                "edge_wraps": int(c[codes.C_EDGE_WRAPS])}

    # --- running ----------------------------------------------------------------------------------
    def advance(self, t_stop: float, max_collisions: int | None = None,
                on_events: Callable | None = None) -> int:
        """Run until ``t_stop`` or until ``max_collisions`` more collisions were executed.

        ``on_events(buffer, n)`` is called with the event buffer whenever it holds records.
        Returns the last status code (``STATUS_TIME`` or ``STATUS_COLLISIONS``).
        """
        remaining = np.iinfo(np.int64).max if max_collisions is None else int(max_collisions)
        self._maybe_reorder()
        self.buf.n[1] = on_events is not None
        while True:
            before = self.collisions
            t0 = _time.perf_counter()
            status = core_loop.run(self.p, self.cal, self.cells, self.box, self.law, self.nb,
                                   self.buf, self.ctl, float(t_stop), remaining)
            self.wall_seconds += _time.perf_counter() - t0
            remaining -= self.collisions - before
            n = int(self.buf.n[0])
            if n and on_events is not None:
                on_events(self.buf, n)
            self.buf.n[0] = 0
            if self.nb.enabled:
                self._check_finite_lists()
            if status == codes.STATUS_ERROR:
                if int(self.ctl.ints[codes.C_ERROR]) == codes.ERROR_LIST_FULL:
                    self._grow_lists()
                    continue
                self._raise_if_error()
            if status in (codes.STATUS_TIME, codes.STATUS_COLLISIONS):
                return status
            if remaining <= 0:
                return codes.STATUS_COLLISIONS

    def _check_finite_lists(self) -> None:
        """Neighbour-list runs: a non-finite position or velocity, once per kernel call.

        The cell-list kernels test each predicted particle (``ERROR_NONFINITE``); on the list
        path that per-prediction test cost 16 % of the event rate at N = 32 000, φ = 0.45
        (interleaved runs), while this O(N) vectorised look after each call costs ~1e-4 of it.
        A NaN there would drop the particle from the calendar silently (its times compare
        false), so it is caught here with the kernel's error bit and message.
        """
        ok = np.isfinite(self.p.hot[:, :6]).all(axis=1)
        if ok.all():
            return
        i = int(np.argmin(ok))
        ints, floats = self.ctl.ints, self.ctl.floats
        ints[codes.C_ERROR] |= codes.ERROR_NONFINITE
        ints[codes.C_ERROR_I] = i
        ints[codes.C_ERROR_J] = -1
        floats[codes.F_ERROR_TIME] = float(self.time)
        floats[codes.F_ERROR_VALUE] = math.nan
        self._raise_if_error()

    def repredict(self) -> None:
        """Predict every particle's next event again from the current time (after velocities
        were changed from Python, e.g. by a thermostat).
        """
        if self.nb.enabled:
            core_nb.predict_all_nl(self.p, self.cal, self.box, self.law, self.nb, self.ctl,
                                   self.time)
            self._check_finite_lists()
        else:
            core_predict.predict_all(self.p, self.cal, self.cells, self.box, self.law,
                                     self.ctl, self.time)
        self._raise_if_error()

    def _build_lists(self, capacity: int) -> None:
        """Build every neighbour list at the current time (doubling the room until they fit)
        and predict everyone.
        """
        skin = 2 * self.nb.exit_radius
        while True:
            self.nb = new_neighbours(self.N, self.law.sigma, skin, capacity,
                                     walled=bool(self.box.walls))
            core_nb.build_lists(self.p, self.cells, self.box, self.nb, self.ctl, self.time)
            if int(self.ctl.ints[codes.C_ERROR]) != codes.ERROR_LIST_FULL:
                break
            self.ctl.ints[codes.C_ERROR] = 0
            self.ctl.ints[codes.C_LIST_GROWTHS] += 1
            capacity *= 2
        self._raise_if_error()
        core_nb.predict_all_nl(self.p, self.cal, self.box, self.law, self.nb, self.ctl,
                               self.time)
        self._raise_if_error()

    def _grow_lists(self) -> None:
        """A neighbour list overflowed mid-rebuild: rebuild all lists, twice as long, at the
        current time and predict everyone again (the dynamics are unaffected).
        """
        self.ctl.ints[codes.C_ERROR] = 0
        self.ctl.ints[codes.C_LIST_GROWTHS] += 1
        self._build_lists(2 * self.nb.list.shape[1])

    def _maybe_reorder(self) -> None:
        # decided only at the start of advance(), so a resumed run reorders at the same events
        last = int(self.ctl.ints[codes.C_LAST_REORDER])
        # wall slots stay contiguous (Box.wall_first), so a walled box keeps its numbering
        if (self.reorder_every and not self.box.walls
                and self.collisions - last >= self.reorder_every * self.N / 2):
            self.reorder()

    def reorder(self) -> None:
        """Renumber slots in Morton (Z-curve) order of their cells, keeping ``ids`` in step.

        A Z-curve keeps cells that are neighbours along any axis close in memory, where a plain
        x-fastest order puts z-neighbours n_x n_y cells apart. A walled box keeps its numbering
        (its wall slots must stay contiguous, ``Box.wall_first``): a no-op there.
        """
        if self.box.walls:
            return
        n = self.cells.n
        c = self.p.cell
        key = morton_key(c % n[0], (c // n[0]) % n[1], c // (n[0] * n[1]))
        perm = np.argsort(key, kind="stable").astype(np.int64)
        core_reorder.permute(self.p, self.cal, self.cells, self.nb, perm)
        self.ids = self.ids[perm]
        self.ctl.ints[codes.C_LAST_REORDER] = self.collisions

    def in_id_order(self, a: np.ndarray) -> np.ndarray:
        """A per-slot array rearranged by particle id (a copy)."""
        out = np.empty_like(a)
        out[self.ids] = a
        return out

    def stream_all(self, t: float | None = None) -> None:
        """Bring every particle's stored state to time ``t`` (default: now)."""
        core_motion.stream_all(self.p, self.box, self.time if t is None else t)

    def accelerations_z(self) -> np.ndarray:
        """Vertical acceleration of every slot [m/s²], (N,): gravity on mobile particles, the
        plate's a_z on wall hemispheres.
        """
        a = np.where(self.p.inv_mass > 0, self.box.gravity, 0.0)
        if self.box.walls:
            f = self.box.wall_first
            a[f[0]:f[1]] = self.box.wall[0, codes.W_AZ]
            a[f[1]:f[2]] = self.box.wall[1, codes.W_AZ]
        return a

    def positions(self) -> np.ndarray:
        """Positions at the current time, (N, 3), wrapped into the box (a copy; z is not
        wrapped between walls).
        """
        dt = self.time - self.p.t_last
        r = self.p.r + self.p.v * dt[:, None]
        r[:, 2] += 0.5 * self.accelerations_z() * dt * dt
        if self.box.walls:
            r[:, :2] = np.mod(r[:, :2], self.box.L[:2])
            return r
        return np.mod(r, self.box.L)

    def plate_heights(self) -> np.ndarray:
        """z of the bottom and top plate planes at the current time [m], (2,)."""
        return plate_heights(self.box, self.time)

    def potential_energy(self) -> float:
        """Σ m |g| z of the mobile particles [J] (0 without gravity)."""
        if self.box.gravity == 0.0:
            return 0.0
        mob = self.p.inv_mass > 0
        z = self.positions()[mob, 2]
        return float(-self.box.gravity * np.sum(z / self.p.inv_mass[mob]))

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy of the mobile particles [J]."""
        mob = self.p.inv_mass > 0
        return kinetic_energy(1.0 / self.p.inv_mass[mob], self.p.v[mob], self.p.omega[mob],
                              self.law.K, self.diameters[mob])

    # --- errors -----------------------------------------------------------------------------------
    def _raise_if_error(self) -> None:
        bits = int(self.ctl.ints[codes.C_ERROR])
        if not bits:
            return
        i = int(self.ctl.ints[codes.C_ERROR_I])
        j = int(self.ctl.ints[codes.C_ERROR_J])
        t = float(self.ctl.floats[codes.F_ERROR_TIME])
        where = (f"after {self.events} events ({self.collisions} collisions) at t = {t:.9g}")

        def pos(k: int) -> str | list[float]:
            if k < 0:
                return "?"
            return np.round(self.p.r[k] + self.p.v[k] * (t - self.p.t_last[k]), 9).tolist()

        if bits & codes.ERROR_OVERLAP:
            raise OverlapError(
                f"particles {i} and {j} overlap {where}: (r² - σ²)/σ² = "
                f"{self.ctl.floats[codes.F_ERROR_VALUE]:.3g}; positions {pos(i)} and {pos(j)}")
        if bits & codes.ERROR_COLLAPSE:
            raise EventLoopError(
                f"inelastic collapse {where}: more than {core_loop.COLLAPSE_LIMIT} consecutive "
                f"collisions each within {self.law.collapse_time:.3g} s of the particle's "
                f"previous one, last between particles {i} and {j} at {pos(i)}; use a "
                f"velocity-dependent restitution or the TC model ([collision] tc > 0)")
        if bits & codes.ERROR_STALLED:
            raise EventLoopError(f"event loop stalled {where}: more than {core_loop.STALL_LIMIT} "
                                 f"consecutive events without advance of time (particle {i} at "
                                 f"{pos(i)})")
        if bits & codes.ERROR_NONFINITE:
            value = float(self.ctl.floats[codes.F_ERROR_VALUE])
            state = (f"r = {self.p.r[i].tolist()}, v = {self.p.v[i].tolist()}, omega = "
                     f"{self.p.omega[i].tolist()} at its own time t_last = "
                     f"{float(self.p.t_last[i])!r}" if 0 <= i < self.N else "")
            finite = 0 <= i < self.N and bool(np.isfinite(self.p.hot[i, :6]).all())
            what = (f"its next event time is {value!r}" if finite else
                    "its position or velocity is not finite")
            raise EventLoopError(
                f"non-finite number {where}: particle {i}, {what} ({state}). A NaN "
                f"or infinite position or velocity came from the initial state, a checkpoint, "
                f"or velocities set from Python; check them with "
                f"granflow.io.validate.check_state_finite")
        if bits & codes.ERROR_NO_PROGRESS:
            window = (core_loop.PROGRESS_WINDOW_PER_PARTICLE * self.N
                      + core_loop.PROGRESS_WINDOW_MIN)
            raise EventLoopError(
                f"no progress in simulated time {where}: {window} events moved the clock by "
                f"only {float(self.ctl.floats[codes.F_ERROR_VALUE]):.3g} s (last particle {i} "
                f"at {pos(i)}); the particles are trapped in a cycle of events at one instant "
                f"(inelastic collapse or round-off at contact)")
        if bits & codes.ERROR_NO_EVENT:
            raise EventLoopError(f"no event left {where}: nothing moves")
        raise EventLoopError(f"kernel error bits {bits} {where}")
