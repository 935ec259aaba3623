"""The simulation state: a few flat arrays grouped in NamedTuples (as JAX-MD does).

Kernels in :mod:`granflow._core` take these tuples and read or update the arrays in place. Every
array is indexed by particle slot ``i`` (0 ≤ i < N) unless its docstring says otherwise. Wall
particles (next to come: hemispheres of a shear cell) are ordinary slots with ``inv_mass = 0``.

Delayed states
--------------
A particle's ``r`` and ``v`` hold its state at its own time ``t_last[i]``; it is streamed to a
later time only when it takes part in an event or when everyone is sampled. Position at time t
(free flight): ``r[i] + v[i] * (t - t_last[i])``.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, DTypeLike


class Particles(NamedTuple):
    """Per-particle arrays of spheres of one diameter, ``Law.sigma`` (a mixture:
    :class:`MixedParticles`).

    r, v, omega : (N, 3) float64
        Position [m] at ``t_last``, velocity [m/s], angular velocity [1/s].
    t_last : (N,) float64
        Time [s] at which r, v were last brought up to date.
    inv_mass : (N,) float64
        1/m [1/kg]; 0 for an infinite-mass (wall) particle, which also does not rotate.
    counter : (N,) int64
        Number of collisions the particle has taken part in. A scheduled event with partner j
        is valid only while ``counter[j]`` equals the value stored when it was predicted.
    t_coll : (N,) float64
        Time of the particle's last collision (for the TC model); -inf before the first.
    cell : (N,) int64
        Linear index of the cell the particle is filed in (authoritative, not recomputed
        from ``r``, so round-off at cell faces cannot misfile it).
    hot : (N, 8) float64
        The record the contact search reads for every neighbour, x, y, z, vx, vy, vz, t_last,
        inv_mass, in one 64-byte cache line; ``r``, ``v``, ``t_last`` and ``inv_mass`` are views
        of it. (At N = 10^6 the search is bound by cache misses: one line per neighbour instead
        of three.)
    """

    r: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    t_last: np.ndarray
    inv_mass: np.ndarray
    counter: np.ndarray
    t_coll: np.ndarray
    cell: np.ndarray
    hot: np.ndarray


class MixedParticles(NamedTuple):
    """Particles of several diameters: the fields of :class:`Particles` and

    radius : (N,) float64
        Radius a_i = σ_i/2 [m] of each slot (wall hemispheres included). Two spheres touch at
        centre distance a_i + a_j; sphere i has the moment of inertia I_i = K m_i σ_i²/4
        (:func:`moments_of_inertia`).

    A NamedTuple of its own, not a subclass with one more field: numba compiles the kernels
    once per kind of tuple, and the one-diameter tuple stays exactly as it was, so its kernels
    pass no radius array between calls and keep the constant contact distance ``Law.sigma``
    (:mod:`granflow._core.sizes`).
    """

    r: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    t_last: np.ndarray
    inv_mass: np.ndarray
    counter: np.ndarray
    t_coll: np.ndarray
    cell: np.ndarray
    hot: np.ndarray
    radius: np.ndarray


# Read by numba's type dispatch (`_core.sizes`), not a field (as Cells.SLIDING); set outside the
# class body, where mypy would count it as a field without a default.
setattr(MixedParticles, "MIXED", True)  # noqa: B010

#: either kind of particle tuple
AnyParticles = Particles | MixedParticles


def moments_of_inertia(inv_mass: np.ndarray, diameter: ArrayLike, K: float) -> np.ndarray:
    """I_i = K m_i σ_i²/4 [kg m²] of uniform-density spheres (K = 2/5), (N,); 0 for a slot of
    infinite mass (a wall hemisphere, which does not rotate). ``diameter`` is σ_i [m], (N,) or
    a scalar.
    """
    w = np.asarray(inv_mass, dtype=float)
    m = np.divide(1.0, w, out=np.zeros_like(w), where=w > 0)
    return K * m * np.asarray(diameter, dtype=float) ** 2 / 4


class Calendar(NamedTuple):
    """One soonest event per particle, in a small heap of near events over a ring of time blocks
    (:mod:`granflow._core.queue`).

    time : (N,) float64      absolute time of particle i's next event (inf = none)
    kind : (N,) int64        :data:`granflow._core.codes.EVENT_PAIR` or ``EVENT_CELL``
    pair_time : (N,) float64  earliest predicted contact of i, kept while a cell crossing comes
                             first, so that a crossing needs to scan only the cells it adds
    partner : (N,) int64     the other particle of that contact (-1 if none)
    partner_counter : (N,) int64   ``counter[partner]`` when the contact was predicted
    face : (N,) int64        for a cell event: 2*axis + (1 if leaving upwards else 0); 6, 7: the
                             box edge x = 0, L_x passed inside a sliding cell (only x is wrapped)
    heap : (N,) int64        the first ``tally[0]`` entries: an 8-ary min-heap of the particles
                             with near events (heap[0] the earliest of all once
                             ``queue.settle`` ran); the entries after them mean nothing
    heap_key : (N,) float64  event time of heap[k], stored inline for cache locality
    heap_pos : (N,) int64    position in ``heap`` of a particle that is in it
    filed : (N, 3) int64     a particle filed in a list of later events: the next and previous
                             particle of its list (-1 = none) and the list (0..B-1 a ring
                             block, B the overflow list); -1 in the last column = in the heap
    ring : (B + 1,) int64    first particle of each list (-1 = empty)
    tally : (5,) int64       heap size, current block, events in the ring, in the overflow
                             list, the block of the next filing of the overflow list
    span : (3,) float64      block base time, block width, end of the current block

    The last four are None in a checkpoint written before the ring of blocks; loading one builds
    them (:func:`granflow.io.checkpoint.load`).
    """

    time: np.ndarray
    kind: np.ndarray
    pair_time: np.ndarray
    partner: np.ndarray
    partner_counter: np.ndarray
    face: np.ndarray
    heap: np.ndarray
    heap_key: np.ndarray
    heap_pos: np.ndarray
    filed: np.ndarray | None = None
    ring: np.ndarray | None = None
    tally: np.ndarray | None = None
    span: np.ndarray | None = None


class Cells(NamedTuple):
    """Cell list as doubly linked lists (O(1) move of one particle).

    n : (3,) int64        number of cells along x, y, z
    width : (3,) float64  cell widths [m], each ≥ the particle diameter
    head : (n_x n_y n_z,) int64   first particle of each cell, -1 if empty
    next, prev : (N,) int64       neighbours in the cell's list, -1 at the ends
    coords : (n_x n_y n_z, 3) int32   (ix, iy, iz) of each cell: a lookup instead of three
                                  integer divisions, which cost more than the rest of a crossing
    slabs : int           Lees–Edwards sliding slabs K (1 = a grid at rest): the z layers form
                          K slabs of n_z/K layers whose grids move along x with their slab's
                          mean flow (see :mod:`granflow._core.cells`)
    slab_layers : int     n_z/K, z layers per slab
    layer_u : (n_z,) float64   x velocity of each z layer's grid [m/s] (0 at rest)
    layer_edge : (n_z,) int64  1 if the layer is the lowest of its slab, + 2 if the highest
                               (Lees–Edwards: its stencil has a sheared row below / above;
                               with one slab the box's bottom and top layers). slab_layers and
                               layer_edge follow from slabs and n_z; they are lookups because
                               an integer division per stencil cost the loop several per cent
    """

    n: np.ndarray
    width: np.ndarray
    head: np.ndarray
    next: np.ndarray
    prev: np.ndarray
    coords: np.ndarray
    slabs: int = 1
    slab_layers: int = 0
    layer_u: np.ndarray | None = None
    layer_edge: np.ndarray | None = None

    # Read by numba's type dispatch (`_core.cells`), not a field; typing.NamedTuple allows plain
    # class attributes at run time, mypy does not.
    SLIDING = False  # type: ignore[misc]


class SlidingCells(Cells):
    """A cell grid of Lees–Edwards sliding slabs (``slabs`` > 1); the same fields as
    :class:`Cells`. A class of its own so that numba compiles the kernels once per kind of grid
    and a grid at rest carries none of the sliding code.
    """

    __slots__ = ()
    SLIDING = True


class Neighbours(NamedTuple):
    """Verlet-type neighbour lists with bounding spheres (Donev, Torquato & Stillinger 2005).

    Particle i stays within ``exit_radius`` = δ/2 of its list centre; its list holds every j whose
    centre is closer than σ + δ, so no pair outside the lists can touch before one of the two
    leaves its bounding sphere. Leaving is an event (``EVENT_REBUILD``) that rebuilds that one
    particle's list from the cells, which then file list centres. Empty arrays (``enabled = 0``)
    when the engine uses plain cell lists (Lees–Edwards, a loaded wall, growing spheres).
    Between walls the lists are a :class:`WalledNeighbours`.

    centre : (N, 3) float64   list centres [m]
    list : (N, M) int32       neighbours of i in list[i, :count[i]] (symmetric)
    count : (N,) int64
    reach2 : float            (σ + δ)²
    exit_radius : float       δ/2
    enabled : int
    """

    centre: np.ndarray
    list: np.ndarray
    count: np.ndarray  # type: ignore[assignment]  # shadows tuple.count; the kernels use the name
    reach2: float
    exit_radius: float
    enabled: int


# Read by numba's type dispatch (`_core.neighbours`), not a field (as Cells.SLIDING).
setattr(Neighbours, "WALLED", False)  # noqa: B010


class WalledNeighbours(Neighbours):
    """Neighbour lists between walls of hemispheres (the same fields as :class:`Neighbours`).

    A class of its own so that numba compiles the list kernels once per kind and the periodic
    box's carry none of the walls' code (plate contacts, unwrapped z, gravity).
    """

    __slots__ = ()


setattr(WalledNeighbours, "WALLED", True)  # noqa: B010


def no_neighbours() -> Neighbours:
    """The placeholder passed to the kernels in cell-list mode."""
    return Neighbours(centre=np.zeros((0, 3)), list=np.zeros((0, 1), np.int32),
                      count=np.zeros(0, np.int64), reach2=0.0, exit_radius=0.0, enabled=0)


class Box(NamedTuple):
    """Box geometry, boundary mapping and the external field.

    L : (3,) float64   edge lengths Lx, Ly, H [m]; with walls, z runs over [0, H] and the cell
                       grid spans it (the plates lie inside, see ``wall``)
    shear_rate : float  γ [1/s] (Lees–Edwards only)
    lees_edwards : int  1 for Lees–Edwards images along z (gradient), else 0
    walls : int         1: z is bounded by two plates carrying hemispheres (docs/physics.md §3.6), not
                        periodic; 0: z periodic (or Lees–Edwards)
    gravity : float     g_z [m/s²] on mobile particles (inv_mass > 0), e.g. -9.81; 0 = none
    wall_first : (3,) int64   wall slots are contiguous: bottom wall = slots
                        [wall_first[0], wall_first[1]), top wall = [wall_first[1], wall_first[2])
    wall : (2, 5) float64  per plate (0 bottom, 1 top): z of the plate plane at ``t_ref``,
                        v_z at t_ref, a_z, t_ref, and u_x; the plate plane at time t is
                        z_ref + v_z (t - t_ref) + a_z (t - t_ref)²/2 (indices W_* in
                        :mod:`granflow._core.codes`)
    load : (3,) float64  loaded top wall (docs/physics.md §3.7): mass M_w [kg], normal load F_N [N] pushing
                        down, update interval δt [s]; M_w = 0: the top wall is kinematic
    wall_impulse : (2, 3) float64  impulse [kg m/s] received by each wall since the last load
                        update (bottom row kept for the record)
    """

    L: np.ndarray
    shear_rate: float
    lees_edwards: int
    walls: int
    gravity: float
    wall_first: np.ndarray
    wall: np.ndarray
    load: np.ndarray
    wall_impulse: np.ndarray


class Law(NamedTuple):
    """Parameters of the one collision law (docs/physics.md §1–§2).

    sigma : particle diameter [m] (at t = 0 when ``growth`` ≠ 0); in a mixture
         (:class:`MixedParticles`, diameters in ``Particles.radius``) the reference diameter
         that ``growth`` and the overlap tolerance are measured against
    K : 4I/(mσ²), 2/5 for a uniform sphere
    restitution : 0 constant e = e0; 1 velocity dependent e = 1 - (1 - e0)(V_n/V0)^alpha
    e0, V0 [m/s], alpha : restitution parameters
    mu, beta0 : Walton friction coefficient and sticking tangential restitution (μ = 0: smooth)
    tc : TC-model duration [s]; a collision within tc of a partner's previous collision is
         elastic (Luding & McNamara 1998). 0 switches the model off.
    overlap_tol : relative overlap (σ² - r²)/σ² tolerated as round-off
    collapse_time : a particle colliding again within this time [s] is in a "rapid" collision;
         a long unbroken run of rapid collisions is reported as inelastic collapse
    growth : dσ/dt [m/s] for a Lubachevsky–Stillinger packing: the diameter at time t is
         σ(t) = sigma + growth t (0 in every dynamics run); in a mixture every diameter grows
         in proportion, σ_i(t) = σ_i (1 + growth t / sigma), so the size ratios stay fixed
    """

    sigma: float
    K: float
    restitution: int
    e0: float
    V0: float
    alpha: float
    mu: float
    beta0: float
    tc: float
    overlap_tol: float
    collapse_time: float
    growth: float = 0.0


def elastic_law(sigma: float, growth: float = 0.0) -> Law:
    """Elastic smooth spheres of diameter σ [m] (e = 1, μ = 0): melting lattices, packings
    (diameters growing at ``growth`` [m/s]) and benchmarks.
    """
    return Law(sigma=sigma, K=0.4, restitution=0, e0=1.0, V0=1.0, alpha=1.0, mu=0.0, beta0=-1.0,
               tc=0.0, overlap_tol=1e-9, collapse_time=0.0, growth=growth)


class EventBuffer(NamedTuple):
    """Preallocated record of executed collisions, read by observers between kernel calls.

    All arrays have length B (capacity); ``n[0]`` entries are filled, and records are written
    only while ``n[1]`` is nonzero (the engine clears it when no one reads them). Besides collisions
    (kind PAIR or PLATE) it holds the crossings of the recorded z planes (kind CELL, j = -1,
    position = the particle's centre on the plane, normal = (0, 0, ±1) its direction, impulse 0).
    time : (B,) float64; i, j : (B,) int64; kind : (B,) int64
    impulse : (B, 3) impulse received by j [kg m/s] (i receives minus it)
    normal : (B, 3) unit vector from i to (the image of) j at contact
    position : (B, 3) contact point (centre of i plus its radius σ_i/2 along the normal), wrapped
        into the box
    e : (B,) normal restitution used; vn : (B,) approach speed k·(v_i - v_j) [m/s]
    dE : (B,) kinetic energy dissipated [J] (docs/physics.md §1.3)
    """

    time: np.ndarray
    i: np.ndarray
    j: np.ndarray
    kind: np.ndarray
    impulse: np.ndarray
    normal: np.ndarray
    position: np.ndarray
    e: np.ndarray
    vn: np.ndarray
    dE: np.ndarray
    n: np.ndarray


class Control(NamedTuple):
    """Loop counters and clock (see the index constants in :mod:`granflow._core.codes`), and the
    scratch space of a stencil (the kernels allocate nothing: they run without numba's
    reference counting, see :mod:`granflow._core.options`).
    """

    ints: np.ndarray
    floats: np.ndarray
    stencil_cell: np.ndarray
    stencil_shift: np.ndarray


def new_buffer(capacity: int) -> EventBuffer:
    """An empty event buffer of ``capacity`` records."""
    return EventBuffer(
        time=np.zeros(capacity),
        i=np.zeros(capacity, np.int64),
        j=np.zeros(capacity, np.int64),
        kind=np.zeros(capacity, np.int64),
        impulse=np.zeros((capacity, 3)),
        normal=np.zeros((capacity, 3)),
        position=np.zeros((capacity, 3)),
        e=np.zeros(capacity),
        vn=np.zeros(capacity),
        dE=np.zeros(capacity),
        n=np.array([0, 1], np.int64),
    )


def new_calendar(N: int) -> Calendar:
    """An empty calendar for N slots: no event predicted (times inf, no partner), heap in slot order."""
    return Calendar(
        time=np.full(N, np.inf),
        kind=np.zeros(N, np.int64),
        pair_time=np.full(N, np.inf),
        partner=np.full(N, -1, np.int64),
        partner_counter=np.zeros(N, np.int64),
        face=np.zeros(N, np.int64),
        heap=np.arange(N, dtype=np.int64),
        heap_key=np.full(N, np.inf),
        heap_pos=np.arange(N, dtype=np.int64),
        **calendar_ring(N),
    )


def calendar_ring(N: int) -> dict[str, np.ndarray]:
    """The ring-of-blocks fields of a :class:`Calendar` for N slots, empty (every slot in the
    heap, which ``queue.build`` then files).
    """
    from ._core import queue

    return dict(filed=np.full((N, 3), -1, np.int64),
                ring=np.full(queue.ring_size(N) + 1, -1, np.int64),
                tally=np.array([N, 0, 0, 0, 0], np.int64),
                span=np.array([0.0, 1.0, np.inf]))


def new_control() -> Control:
    """Fresh loop control: counters and clock at zero, error and last-event particles -1, no
    labelling planes (-1), and stencil scratch of :data:`granflow._core.cells.STENCIL_MAX` cells.
    """
    from ._core import codes

    ints = np.zeros(codes.C_SIZE, np.int64)
    ints[codes.C_ERROR_I] = -1
    ints[codes.C_ERROR_J] = -1
    ints[codes.C_LAST_I] = -1
    ints[codes.C_LAST_J] = -1
    ints[codes.C_PLANE_LO] = -1
    ints[codes.C_PLANE_HI] = -1
    from ._core.cells import STENCIL_MAX

    return Control(ints=ints, floats=np.zeros(codes.F_SIZE),
                   stencil_cell=np.zeros(STENCIL_MAX, np.int64),
                   stencil_shift=np.zeros((STENCIL_MAX, 4)))


#: bytes in a cache line of the x86-64 and ARM cores this runs on
CACHE_LINE = 64


def cache_aligned_empty(shape: int | tuple[int, ...], dtype: DTypeLike = np.float64) -> np.ndarray:
    """An uninitialised C-ordered array whose first element starts a cache line.

    numpy only promises 16-byte alignment, so the 64-byte rows of ``hot`` would straddle two
    lines each and every neighbour read would cost two misses at large N; numpy has no
    alignment option, hence the offset view into a slightly larger buffer.
    """
    dtype = np.dtype(dtype)
    count = int(np.prod(shape))
    raw = np.empty(count * dtype.itemsize + CACHE_LINE, np.uint8)
    start = (-raw.ctypes.data) % CACHE_LINE
    return raw[start:start + count * dtype.itemsize].view(dtype).reshape(shape)


def new_particles(r: np.ndarray, v: ArrayLike, omega: ArrayLike, inv_mass: ArrayLike, t0: float = 0.0,
                  t_last: ArrayLike | None = None, counter: ArrayLike | None = None,
                  t_coll: ArrayLike | None = None, cell: ArrayLike | None = None,
                  hot: np.ndarray | None = None, radius: ArrayLike | None = None
                  ) -> AnyParticles:
    """Particles from their positions, velocities, spins and inverse masses (copies).

    r, v, t_last and inv_mass are packed into one (N, 8) record (``hot``) and are views of it.
    The bookkeeping arrays start fresh unless given (as when restoring a checkpoint, whose
    saved ``hot`` is rebuilt from r, v, t_last and inv_mass). ``radius``: (N,) radii σ_i/2 [m]
    of a mixture, which gives :class:`MixedParticles`; None or empty: one diameter for all
    (``Law.sigma``), :class:`Particles`.
    """
    N = len(r)
    radii = np.zeros(0) if radius is None else np.array(radius, dtype=np.float64).reshape(-1)
    if radii.size not in (0, N):
        raise ValueError(f"radius has {radii.size} entries for {N} particles")
    if radii.size and not (np.all(np.isfinite(radii)) and np.all(radii > 0)):
        raise ValueError("every radius must be finite and > 0")
    hot = cache_aligned_empty((N, 8))
    hot[:, 0:3] = r
    hot[:, 3:6] = v
    hot[:, 6] = float(t0) if t_last is None else t_last
    hot[:, 7] = inv_mass
    p = Particles(
        r=hot[:, 0:3],
        v=hot[:, 3:6],
        omega=np.array(omega, dtype=np.float64, order="C"),
        t_last=hot[:, 6],
        inv_mass=hot[:, 7],
        hot=hot,
        counter=np.zeros(N, np.int64) if counter is None else np.asarray(counter, np.int64).copy(),
        t_coll=np.full(N, -np.inf) if t_coll is None else np.asarray(t_coll, np.float64).copy(),
        cell=np.zeros(N, np.int64) if cell is None else np.asarray(cell, np.int64).copy(),
    )
    return MixedParticles(*p, radius=radii) if radii.size else p
