"""Neighbour lists with bounding spheres (Donev, Torquato & Stillinger,
J. Comput. Phys. 202, 737 (2005); the scheme of Smallenburg's EDMD, arXiv 2201.01100).

Why: in a dense fluid a cell stencil holds ~24 particles of which ~6 can be reached soon; a list
of the particles whose bounding spheres overlap cuts the contact search by about four, at the
price of a rebuild event whenever a particle has moved δ/2 from its list centre.

Invariant: |r_i(t) - centre_i| ≤ δ/2 and j ∈ list[i] ⇔ |centre_i - centre_j| < σ + δ (nearest
image). Two particles inside their bounding spheres touch only if their centres are within σ + δ,
so every possible contact is in the lists. In a mixture the reach is each pair's own contact
distance plus the skin, a_i + a_j + δ (the cells are as wide as the largest such reach). Cells
file list centres, so a particle changes cell only when it rebuilds. Positions are wrapped into
the box at rebuilds; between rebuilds a particle is at most δ/2 outside, and pair separations
take the nearest image per axis.

Between walls (without a load) the wall hemispheres are list members like any particle:
each moves rigidly with its wall, leaves its bounding sphere after δ/(2|u_wall|) and rebuilds
its list then, so the invariant holds for them too. A wall slot lists mobile particles only (two
hemispheres never meet), z is neither wrapped nor imaged, and a mobile particle's next event is
also the earlier plate contact (:func:`granflow._core.predict.plate_time`). Under gravity a
particle and a hemisphere meet at a quartic's root and a bounding-sphere exit is bounded from
below (:func:`exit_bound`). Measured (benchmarks/README.md): DB7 1.69 × and DG1 1.66 × the
cell search, medians of interleaved pairs.
"""
import math

import numpy as np
from numba.extending import overload

from . import codes
from .cells import STENCIL_FULL, cell_of_position, insert, remove, stencil
from .motion import acceleration_z, free_flight_at, state_at, stream
from .options import njit
from .predict import flag_overlap, plate_time
from .queue import build, update
from .roots import parabola_sphere, sphere_exit, sphere_sphere
from .sizes import mixed, slot_radius


def walled_lists(nb):
    """Whether ``nb`` are lists between walls (:class:`granflow.state.WalledNeighbours`)."""
    return bool(getattr(type(nb), "WALLED", False))


@overload(walled_lists, jit_options={"cache": True})
def _walled_constant(nb):
    # a compile-time constant of the tuple's class, as cells.sliding: the periodic box's list
    # kernels carry none of the walls' code
    value = bool(getattr(getattr(nb, "instance_class", None), "WALLED", False))
    return lambda nb: value


@njit
def _nearest(d, L):
    if d > 0.5 * L:
        return d - L
    if d < -0.5 * L:
        return d + L
    return d


@njit
def _add(nb, i, j):
    k = nb.count[i]
    if k >= nb.list.shape[1]:
        return False
    nb.list[i, k] = j
    nb.count[i] = k + 1
    return True


@njit
def _drop(nb, i, j):
    """Remove j from i's list (the last entry fills the gap)."""
    last = nb.count[i] - 1
    for k in range(last + 1):
        if nb.list[i, k] == j:
            nb.list[i, k] = nb.list[i, last]
            nb.count[i] = last
            return


@njit
def _collect(p, cells, box, nb, ctl, i, st_cell, st_shift, j_min=-1):
    """Append to i's list (and i to theirs) every j > j_min whose centre is within reach."""
    n_st = stencil(cells, box, p.cell[i], 0.0, 0, STENCIL_FULL, st_cell, st_shift)
    cx = nb.centre[i, 0]
    cy = nb.centre[i, 1]
    cz = nb.centre[i, 2]
    mix = mixed(p)
    # a mixture's reach a_i + a_j + δ, i's share read once
    a_i = slot_radius(p, i) + 2.0 * nb.exit_radius
    # two hemispheres never meet (each wall moves rigidly): a wall slot lists mobile particles only
    wall_i = walled_lists(nb) and p.hot[i, 7] == 0.0
    for s in range(n_st):
        j = cells.head[st_cell[s]]
        while j >= 0:
            if j != i and j > j_min and not (wall_i and p.hot[j, 7] == 0.0):
                dx = nb.centre[j, 0] + st_shift[s, 0] - cx
                dy = nb.centre[j, 1] + st_shift[s, 1] - cy
                dz = nb.centre[j, 2] + st_shift[s, 2] - cz
                if mix:
                    reach = a_i + slot_radius(p, j)
                    reach2 = reach * reach
                else:
                    reach2 = nb.reach2
                if dx * dx + dy * dy + dz * dz < reach2:
                    if not (_add(nb, i, j) and _add(nb, j, i)):
                        ctl.ints[codes.C_ERROR] |= codes.ERROR_LIST_FULL
                        ctl.ints[codes.C_ERROR_I] = i
                        ctl.ints[codes.C_ERROR_J] = j
                        return
            j = cells.next[j]


@njit
def build_lists(p, cells, box, nb, ctl, t):
    """Centres at the current positions (wrapped), cells of centres, all lists."""
    st_cell = ctl.stencil_cell
    st_shift = ctl.stencil_shift
    N = p.r.shape[0]
    cells.head[:] = -1
    periodic_axes = 2 if walled_lists(nb) else 3  # between walls z is not wrapped
    for i in range(N):
        stream(p, box, i, t)
        for a in range(3):
            x = p.r[i, a]
            if a >= periodic_axes:
                nb.centre[i, a] = x
                continue
            x -= box.L[a] * math.floor(x / box.L[a])
            if x >= box.L[a]:
                x -= box.L[a]
            p.r[i, a] = x
            nb.centre[i, a] = x
        insert(p, cells, i, cell_of_position(cells, p.r[i, 0], p.r[i, 1], p.r[i, 2]))
        nb.count[i] = 0
    # each pair once: _collect adds both directions, so collect only partners j > i here
    for i in range(N):
        _collect(p, cells, box, nb, ctl, i, st_cell, st_shift, i)
        if ctl.ints[codes.C_ERROR] != 0:
            return


@njit
def rebuild(p, cells, box, nb, ctl, i, t, st_cell, st_shift):
    """Particle i left its bounding sphere at t: new centre, new cell, new list."""
    for k in range(nb.count[i]):
        _drop(nb, nb.list[i, k], i)
    nb.count[i] = 0
    stream(p, box, i, t)
    periodic_axes = 2 if walled_lists(nb) else 3
    for a in range(3):
        x = p.r[i, a]
        if a < periodic_axes and (x < 0.0 or x >= box.L[a]):
            x -= box.L[a] * math.floor(x / box.L[a])
            if x >= box.L[a]:
                x -= box.L[a]
            p.r[i, a] = x
        nb.centre[i, a] = x
    c = cell_of_position(cells, p.r[i, 0], p.r[i, 1], p.r[i, 2])
    if c != p.cell[i]:
        remove(p, cells, i)
        insert(p, cells, i, c)
    _collect(p, cells, box, nb, ctl, i, st_cell, st_shift)


@njit(hot=True)
def _in_interior(box, nb, i):
    """Whether no member of i's list can lie across a periodic face from i, so that the scan
    needs no nearest image: i's list centre is at least reach + δ from every periodic face.

    A member's centre is within the reach σ + δ of i's (nearest image); with i's centre that far
    inside, that image is the member's own centre (centres are wrapped into [0, L)), and the two
    positions, each within δ/2 of its centre, are less than reach + δ ≤ L/2 apart. EDMD skips
    the periodic images the same way for particles away from the box edge.
    """
    margin = math.sqrt(nb.reach2) + 2.0 * nb.exit_radius
    for a in range(2 if walled_lists(nb) else 3):  # between walls z is not imaged
        c = nb.centre[i, a]
        if c < margin or c > box.L[a] - margin:
            return False
    return True


@njit(hot=True)
def _scan_members(p, box, law, nb, ctl, i, t, accelerated, horizon, imaged):
    """Earliest contact of i with its list members within ``horizon`` of t: (time from t,
    partner), or (``horizon``, -1) if none comes sooner.

    The horizon is i's own next event without a partner (its list exit or plate contact): a
    pair that cannot touch before it is rejected before a square root
    (:func:`granflow._core.roots.sphere_sphere`), as in Smallenburg's EDMD.

    ``imaged``: whether pair separations take the nearest image (False where
    :func:`_in_interior` allows). ``accelerated`` (like ``imaged``, a constant at each call
    site, so LLVM keeps one branch): each slot moves
    with its own a_z (gravity on mobile particles, 0 on the hemispheres of walls without a
    load). Two mobile particles fall alike, so their relative motion is free flight; a particle
    and a hemisphere meet at the root of a quartic (:func:`granflow._core.roots.parabola_sphere`).
    Otherwise free flight: state_at's a_z terms would add exact zeros (finite times), left out.
    """
    hot = p.hot
    az_i = acceleration_z(box, i, hot[i, 7]) if accelerated else 0.0
    xi, yi, zi, vxi, vyi, vzi = state_at(hot, i, t, az_i)
    Lx = box.L[0]
    Ly = box.L[1]
    Lz = np.inf if walled_lists(nb) else box.L[2]  # no z images between walls
    sigma2 = law.sigma * law.sigma
    mix = mixed(p)
    a_i = slot_radius(p, i)
    best = horizon
    partner = -1
    for k in range(nb.count[i]):
        j = nb.list[i, k]
        if accelerated:
            az_j = acceleration_z(box, j, hot[j, 7])
            xj, yj, zj, vxj, vyj, vzj = state_at(hot, j, t, az_j)
        else:
            az_j = 0.0
            xj, yj, zj, vxj, vyj, vzj = free_flight_at(hot, j, t)
        dx = xj - xi
        dy = yj - yi
        dz = zj - zi
        if imaged:
            dx = _nearest(dx, Lx)
            dy = _nearest(dy, Ly)
            dz = _nearest(dz, Lz)
        if mix:
            d = a_i + slot_radius(p, j)
            d2 = d * d
        else:
            d2 = sigma2
        if accelerated and az_j != az_i:
            dt = parabola_sphere(dx, dy, dz, vxj - vxi, vyj - vyi, vzj - vzi, 0.0, 0.0,
                                 az_j - az_i, d2, law.overlap_tol, best)
        else:
            dt = sphere_sphere(dx, dy, dz, vxj - vxi, vyj - vyi, vzj - vzi, d2,
                               law.overlap_tol, best)
        if dt < best:
            if dt < 0.0:
                flag_overlap(ctl, i, j, t, (dx * dx + dy * dy + dz * dz - d2) / d2)
                return np.inf, -1
            best = dt
            partner = j
    return best, partner


@njit(hot=True)
def _scan_list(p, box, law, nb, ctl, i, t, horizon):
    """Earliest contact of i with its list members in free flight (inlined into the loop)."""
    if _in_interior(box, nb, i):
        return _scan_members(p, box, law, nb, ctl, i, t, False, horizon, False)
    return _scan_members(p, box, law, nb, ctl, i, t, False, horizon, True)


@njit
def _scan_list_accelerated(p, box, law, nb, ctl, i, t, horizon):
    """The same under gravity. A call, not inlined: inlined into the loop it ran DG1 at 0.77 ×
    the call (benchmarks/README.md), and only runs under gravity pay the call.
    """
    return _scan_members(p, box, law, nb, ctl, i, t, True, horizon, True)


@njit
def exit_bound(dx, dy, dz, vx, vy, vz, az, radius):
    """A time before which a point at (dx, dy, dz) from a sphere's centre, moving with
    (vx, vy, vz) and accelerating by ``az`` along z, cannot leave the sphere of ``radius``.

    |d(t)| ≤ |d| + |v| t + |a_z| t²/2, so the point is inside while that bound is: the positive
    root of |a_z| t²/2 + |v| t - (radius - |d|) = 0, in the cancellation-free form
    2 g / (|v| + √(|v|² + 2 |a_z| g)) with g = radius - |d|. Exact for motion along z from rest;
    otherwise the rebuild comes early, which the list invariant allows (the exact exit is a
    quartic's root, like a contact under gravity).
    """
    gap = radius - math.sqrt(dx * dx + dy * dy + dz * dz)
    if gap <= 0.0:
        return 0.0
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    root = speed + math.sqrt(speed * speed + 2.0 * abs(az) * gap)
    if root == 0.0:
        return np.inf
    return 2.0 * gap / root


@njit(hot=True)
def _solo_times(p, box, law, nb, ctl, i, t):
    """i's next events that need no partner: (time from t to its list exit, absolute time of
    its plate contact (inf if none), that plate's wall or -1).
    """
    az = acceleration_z(box, i, p.hot[i, 7]) if walled_lists(nb) else 0.0
    xi, yi, zi, vxi, vyi, vzi = state_at(p.hot, i, t, az)
    if az == 0.0:
        exit_dt = sphere_exit(xi - nb.centre[i, 0], yi - nb.centre[i, 1],
                              zi - nb.centre[i, 2], vxi, vyi, vzi, nb.exit_radius)
    else:
        exit_dt = exit_bound(xi - nb.centre[i, 0], yi - nb.centre[i, 1],
                             zi - nb.centre[i, 2], vxi, vyi, vzi, az, nb.exit_radius)
    t_plate = np.inf
    wall = -1
    if walled_lists(nb) and p.hot[i, 7] != 0.0:
        t_plate, wall = plate_time(p, box, law, ctl, i, t)
    return exit_dt, t_plate, wall


@njit(hot=True)
def _predict_one(p, cal, box, law, nb, ctl, i, t):
    """Set i's event: the earliest of its list contacts, list exit and plate contact.

    The exit and plate times are found first and bound the list search (its horizon).
    """
    exit_dt, t_plate, wall = _solo_times(p, box, law, nb, ctl, i, t)
    horizon = min(exit_dt, t_plate - t)
    if walled_lists(nb) and box.gravity != 0.0:
        dt, partner = _scan_list_accelerated(p, box, law, nb, ctl, i, t, horizon)
    else:
        dt, partner = _scan_list(p, box, law, nb, ctl, i, t, horizon)
    t_pair = t + dt if partner >= 0 else np.inf
    t_exit = t + exit_dt
    cal.pair_time[i] = t_pair
    cal.partner[i] = partner
    if partner >= 0:
        cal.partner_counter[i] = p.counter[partner]
    if t_pair < t_exit and t_pair <= t_plate:
        cal.time[i] = t_pair
        cal.kind[i] = codes.EVENT_PAIR
    elif t_plate < t_exit:
        cal.time[i] = t_plate
        cal.kind[i] = codes.EVENT_PLATE
        cal.face[i] = wall
    else:
        cal.time[i] = t_exit
        cal.kind[i] = codes.EVENT_REBUILD


# Inlined into the event loop (LLVM alwaysinline): as a call, each call site copied the flattened
# state tuples (~230 machine words) to the stack. perf (cpu-clock samples on the JIT code,
# N = 10^4, φ = 0.45) put those copies at 7 % of the loop with one diameter and at 34 % in a
# mixture (the same instructions, ~5× slower there, a stall of that frame layout); valgrind counts
# only 9 % more instructions per collision in the mixture. Inlined, both paths gained
# (benchmarks/README.md, "Binary mixtures beside EDMD Multi").
@njit(hot=True)
def predict_nl(p, cal, box, law, nb, ctl, i, t):
    """Re-predict i over its neighbour list: earliest contact, plate contact or list exit."""
    _predict_one(p, cal, box, law, nb, ctl, i, t)
    update(cal, i)


@njit
def predict_all_nl(p, cal, box, law, nb, ctl, t):
    for i in range(p.r.shape[0]):
        _predict_one(p, cal, box, law, nb, ctl, i, t)
    build(cal, t)
