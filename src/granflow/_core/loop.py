"""The event loop: pop → re-check → stream → collide or cross → re-predict → record.

Contract
--------
``run(...)`` executes events in time order until one of:

* the next event is later than ``t_stop``: the clock is set to ``t_stop`` (``STATUS_TIME``);
* the event buffer is full: nothing of the next event has been done (``STATUS_BUFFER``);
* ``max_collisions`` collisions have been executed in this call (``STATUS_COLLISIONS``);
* an error bit is set (``STATUS_ERROR``): overlap, stall, collapse, or no event at all.

Returning and calling again is exact: the loop keeps no state outside the arrays it is given,
so a run split into many calls (or stopped, checkpointed and resumed) executes the same events
bit for bit. Measuring is left to the observers, which read the event buffer between calls.
"""
import math

import numpy as np

from . import codes
from .boundaries import minimum_image, wrap_through_face
from .cells import (
    column_in_layer,
    grid_velocity,
    in_sheared_layer,
    insert,
    pack,
    remove,
    shift_speed,
    sliding,
    unpack,
)
from .collisions import collide
from .memory import prefetch
from .motion import plate_z, stream
from .neighbours import predict_nl, rebuild
from .options import njit
from .predict import flag_nonfinite, predict, predict_after_crossing, predict_new_column
from .queue import Q_HEAP, settle
from .sizes import pair_contact, radius_of, radius_rate

#: consecutive events without advance of time before the loop reports a stall
STALL_LIMIT = 100_000
#: consecutive rapid collisions (see Law.collapse_time) before the loop reports collapse; in a
#: healthy flow a particle recolliding within ~1e-7 mean free times is itself rare
COLLAPSE_LIMIT = 64
#: a window of PROGRESS_WINDOW_PER_PARTICLE N + PROGRESS_WINDOW_MIN events in which the clock
#: does not move is reported as no progress (see _no_progress)
PROGRESS_WINDOW_PER_PARTICLE = 10
PROGRESS_WINDOW_MIN = 1_000_000


@njit
def _no_progress(ctl, N, i, t):
    """End of a progress window: True (and the error bit set) if the clock has not moved since
    the window began, then open the next window of 10 N + 10^6 events.

    A backstop behind the zero-advance streak (:data:`STALL_LIMIT`): that one is reset by any
    event that advances the clock by more than 1e-13 relative, so events that creep forward by
    round-off (or a cycle that mixes a few such events into a stall) would escape it. Ten
    events per particle move the clock by many mean free times in any healthy flow, so a
    window with t - t_start ≤ 1e-12 |t| is no progress. Called once per window, not per event.
    """
    ints = ctl.ints
    floats = ctl.floats
    if ints[codes.C_PROGRESS_AT] > 0 and t - floats[codes.F_PROGRESS_T] <= 1e-12 * abs(t):
        ints[codes.C_ERROR] |= codes.ERROR_NO_PROGRESS
        ints[codes.C_ERROR_I] = i
        ints[codes.C_ERROR_J] = -1
        floats[codes.F_ERROR_TIME] = t
        floats[codes.F_ERROR_VALUE] = t - floats[codes.F_PROGRESS_T]
        return True
    ints[codes.C_PROGRESS_AT] = ints[codes.C_EVENTS] + PROGRESS_WINDOW_PER_PARTICLE * N \
        + PROGRESS_WINDOW_MIN
    floats[codes.F_PROGRESS_T] = t
    return False


@njit(hot=True)
def _cross_cell(p, cells, box, i, face, t):
    """Move particle ``i`` (streamed to ``t``) through ``face`` of its cell.

    Faces 6 and 7 are the box edge x = 0 or L_x inside a moving (sliding-slab) cell: only x is
    wrapped. Along x a moving grid's last column does not end at the box edge, so leaving it
    changes the column only; entering another slab's layer files the particle by its x in that
    slab's grid.
    """
    axis = face >> 1
    direction = 1 if (face & 1) else -1
    if axis == 3:
        p.r[i, 0] -= direction * box.L[0]
        return
    ix, iy, iz = unpack(cells, p.cell[i])
    new = (ix if axis == 0 else (iy if axis == 1 else iz)) + direction
    remove(p, cells, i)
    moving_x = axis == 0 and sliding(cells) and grid_velocity(cells, box, iz) != 0.0
    through_box = new < 0 or new >= cells.n[axis]
    if through_box:
        if not moving_x:
            wrap_through_face(p, box, i, axis, direction, t)
        new = cells.n[axis] - 1 if new < 0 else 0
    if axis == 0:
        ix = new
    elif axis == 1:
        iy = new
    else:
        # the x cell follows the Lees–Edwards shift of x, or the grid of another slab
        refile = box.lees_edwards != 0 and (through_box or (
            sliding(cells) and grid_velocity(cells, box, new) != grid_velocity(cells, box, iz)))
        iz = new
        if refile:
            ix = column_in_layer(p, cells, box, i, iz)
    insert(p, cells, i, pack(cells, ix, iy, iz))


@njit
def _le_shift(p, cal, cells, box, law, ctl, t, st_cell, st_shift):
    """Scan the newly entered Lees–Edwards column for every particle of the sheared layers (the
    two next to the box's z faces, or with sliding slabs the two at every slab face).
    """
    nx = cells.n[0]
    ny = cells.n[1]
    nz = cells.n[2]
    for iz in range(nz):
        if not in_sheared_layer(cells, box, pack(cells, 0, 0, iz)):
            continue
        for iy in range(ny):
            for ix in range(nx):
                i = cells.head[pack(cells, ix, iy, iz)]
                while i >= 0:
                    predict_new_column(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift)
                    i = cells.next[i]


@njit
def _load_update(p, cal, cells, box, law, ctl, t, st_cell, st_shift):
    """New acceleration of the loaded top wall at ``t`` (docs/physics.md §3.7, scheme in docs/walls.md).

    A_w = (J_z/δt - F_N)/M_w + g, with J_z the impulse the wall received from collisions during
    the last δt: the wall's plate and hemispheres move on a parabola with this A_w until the
    next update. Every hemisphere is brought to ``t`` on its old parabola first; then the
    contacts predicted with the wall are invalidated and every particle in the cell layers the
    wall touches is predicted again.
    """
    first = box.wall_first[1]
    last = box.wall_first[2]
    for k in range(first, last):
        stream(p, box, k, t)
    z, vz = plate_z(box, 1, t)
    dt = box.load[codes.L_DT]
    box.wall[1, codes.W_Z] = z
    box.wall[1, codes.W_VZ] = vz
    box.wall[1, codes.W_AZ] = ((box.wall_impulse[1, 2] / dt - box.load[codes.L_FORCE])
                               / box.load[codes.L_MASS] + box.gravity)
    box.wall[1, codes.W_T] = t
    box.wall_impulse[1, 0] = 0.0
    box.wall_impulse[1, 1] = 0.0
    box.wall_impulse[1, 2] = 0.0
    iz_lo = cells.n[2]
    iz_hi = -1
    for k in range(first, last):
        p.counter[k] += 1
        iz = np.int64(cells.coords[p.cell[k], 2])
        # numba types Python ints and numpy int64 alike; mypy's stubs tell them apart
        iz_lo = min(iz_lo, iz)
        iz_hi = max(iz_hi, iz)  # type: ignore[assignment]
    for iz in range(max(iz_lo - 1, 0), min(iz_hi + 2, cells.n[2])):  # type: ignore[assignment]
        for iy in range(cells.n[1]):
            for ix in range(cells.n[0]):
                k = cells.head[pack(cells, ix, iy, iz)]
                while k >= 0:
                    predict(p, cal, cells, box, law, ctl, k, t, st_cell, st_shift)
                    k = cells.next[k]
    ctl.ints[codes.C_LOAD_UPDATES] += 1


@njit
def _record(buf, box, law, p, i, j, kind, t, kx, ky, kz, Jx, Jy, Jz, e, vn, dE):
    """Append one collision to the event buffer."""
    n = buf.n[0]
    buf.time[n] = t
    buf.i[n] = i
    buf.j[n] = j
    buf.kind[n] = kind
    buf.impulse[n, 0] = Jx
    buf.impulse[n, 1] = Jy
    buf.impulse[n, 2] = Jz
    buf.normal[n, 0] = kx
    buf.normal[n, 1] = ky
    buf.normal[n, 2] = kz
    half = radius_of(p, law, i, t)
    for a in range(3):
        q = p.r[i, a] + half * (kx if a == 0 else (ky if a == 1 else kz))
        if a < 2 or box.walls == 0:
            q -= box.L[a] * math.floor(q / box.L[a])
        buf.position[n, a] = q
    buf.e[n] = e
    buf.vn[n] = vn
    buf.dE[n] = dE
    buf.n[0] = n + 1


@njit
def _tally_wall(box, p, j, Jx, Jy, Jz):
    """Add a collision's impulse to its wall's tally (j a wall slot), recorded or not."""
    if p.inv_mass[j] == 0.0 and box.walls != 0:
        w = 0 if j < box.wall_first[1] else 1
        box.wall_impulse[w, 0] += Jx
        box.wall_impulse[w, 1] += Jy
        box.wall_impulse[w, 2] += Jz


@njit
def _record_crossing(buf, p, i, t, direction):
    """Append a crossing of a recorded z plane by particle ``i`` (streamed to ``t``)."""
    n = buf.n[0]
    buf.time[n] = t
    buf.i[n] = i
    buf.j[n] = -1
    buf.kind[n] = codes.EVENT_CELL
    for a in range(3):
        buf.impulse[n, a] = 0.0
        buf.position[n, a] = p.r[i, a]
    buf.normal[n, 0] = 0.0
    buf.normal[n, 1] = 0.0
    buf.normal[n, 2] = direction
    buf.e[n] = 0.0
    buf.vn[n] = p.v[i, 2]
    buf.dE[n] = 0.0
    buf.n[0] = n + 1


@njit
def _prefetch_next(p, cal, nb, lists):
    """Start loading the lines of the likely next event: the earliest of the root's children."""
    n = cal.tally[Q_HEAP]
    last = min(n, 9)
    if last < 2:
        return
    best = 1
    best_key = cal.heap_key[1]
    for c in range(2, last):
        if cal.heap_key[c] < best_key:
            best = c
            best_key = cal.heap_key[c]
    k = cal.heap[best]
    prefetch(p.hot, k)
    prefetch(cal.kind, k)
    prefetch(cal.partner, k)
    prefetch(cal.partner_counter, k)
    prefetch(cal.heap_pos, k)
    prefetch(p.counter, k)
    if lists:
        prefetch(nb.list, k)
        prefetch(nb.count, k)
    else:
        prefetch(p.cell, k)


@njit
def run(p, cal, cells, box, law, nb, buf, ctl, t_stop, max_collisions):
    """Execute events until ``t_stop``, a full buffer, ``max_collisions``, or an error.

    ``nb`` are the neighbour lists (``nb.enabled``) or the empty placeholder (cell lists).
    Returns a status code of :mod:`granflow._core.codes`.
    """
    lists = nb.enabled != 0
    st_cell = ctl.stencil_cell
    st_shift = ctl.stencil_shift
    ints = ctl.ints
    floats = ctl.floats
    sheared = box.lees_edwards != 0 and box.shear_rate > 0.0
    slide_speed = shift_speed(cells, box) if sheared else 0.0
    loaded = box.walls != 0 and box.load[codes.L_MASS] > 0.0
    capacity = buf.time.shape[0]
    # records are written only for a reader (buf.n[1], set by the engine's advance): without
    # one, the ~110 bytes per collision would stream through the cache for nothing
    recording = buf.n[1] != 0
    collisions_here = 0
    while True:
        settle(cal)
        i = cal.heap[0]
        t_ev = cal.heap_key[0]
        _prefetch_next(p, cal, nb, lists)
        if sheared:
            t_shift = (ints[codes.C_LE_K] + 1) * cells.width[0] / slide_speed
            if t_shift <= t_ev:
                if t_shift > t_stop:
                    floats[codes.F_TIME] = t_stop
                    return codes.STATUS_TIME
                ints[codes.C_LE_K] += 1
                _le_shift(p, cal, cells, box, law, ctl, t_shift, st_cell, st_shift)
                ints[codes.C_LE_SHIFTS] += 1
                ints[codes.C_EVENTS] += 1
                floats[codes.F_TIME] = t_shift
                if ints[codes.C_ERROR] != 0:
                    return codes.STATUS_ERROR
                continue
        if loaded:
            t_update = box.wall[1, codes.W_T] + box.load[codes.L_DT]
            if t_update <= t_ev:
                if t_update > t_stop:
                    floats[codes.F_TIME] = t_stop
                    return codes.STATUS_TIME
                _load_update(p, cal, cells, box, law, ctl, t_update, st_cell, st_shift)
                ints[codes.C_EVENTS] += 1
                floats[codes.F_TIME] = t_update
                if ints[codes.C_ERROR] != 0:
                    return codes.STATUS_ERROR
                continue
        if t_ev > t_stop:
            floats[codes.F_TIME] = t_stop
            return codes.STATUS_TIME
        if t_ev == np.inf:
            ints[codes.C_ERROR] |= codes.ERROR_NO_EVENT
            floats[codes.F_ERROR_TIME] = floats[codes.F_TIME]
            return codes.STATUS_ERROR
        if math.isnan(t_ev):  # NaN compares false with everything, so it must be caught here
            flag_nonfinite(ctl, i, floats[codes.F_TIME], t_ev)
            return codes.STATUS_ERROR
        kind = cal.kind[i]
        # the particles to re-predict at the end of this event (n_new of a, b): one call site
        # per search, so that the inlined prediction is compiled into the loop once
        a = i
        b = i
        n_new = 0
        collided = False
        if kind == codes.EVENT_PAIR:
            j = cal.partner[i]
            if p.counter[j] != cal.partner_counter[i]:
                # the partner has collided since this was predicted
                ints[codes.C_STALE] += 1
                n_new = 1
            elif buf.n[0] >= capacity:
                return codes.STATUS_BUFFER
        elif kind == codes.EVENT_PLATE and buf.n[0] >= capacity:
            # checked before the event is counted: the next call executes it
            return codes.STATUS_BUFFER
        if n_new == 0:
            record = False
            if (kind == codes.EVENT_CELL and ints[codes.C_PLANE_LO] >= 0
                    and (cal.face[i] >> 1) == 2):
                iz = np.int64(cells.coords[p.cell[i], 2])
                boundary = iz + 1 if (cal.face[i] & 1) else iz  # the k of the plane z = k w_z
                record = (boundary == ints[codes.C_PLANE_LO]
                          or boundary == ints[codes.C_PLANE_HI])
                if record and buf.n[0] >= capacity:
                    return codes.STATUS_BUFFER
            # an event that does not advance the clock: legitimate now and then, endless in a
            # stall
            t_now = floats[codes.F_TIME]
            if t_ev - t_now <= 1e-13 * abs(t_ev):
                ints[codes.C_ZERO_STREAK] += 1
                if ints[codes.C_ZERO_STREAK] > STALL_LIMIT:
                    ints[codes.C_ERROR] |= codes.ERROR_STALLED
                    ints[codes.C_ERROR_I] = i
                    ints[codes.C_ERROR_J] = cal.partner[i]
                    floats[codes.F_ERROR_TIME] = t_ev
                    return codes.STATUS_ERROR
            else:
                ints[codes.C_ZERO_STREAK] = 0
            floats[codes.F_TIME] = t_ev
            ints[codes.C_EVENTS] += 1
            if (ints[codes.C_EVENTS] >= ints[codes.C_PROGRESS_AT]
                    and _no_progress(ctl, p.r.shape[0], i, t_ev)):
                return codes.STATUS_ERROR
            if kind == codes.EVENT_PAIR or kind == codes.EVENT_PLATE:
                if kind == codes.EVENT_PAIR:
                    j = cal.partner[i]
                    if p.inv_mass[i] == 0.0:
                        # a wall slot's own event: the wall is always j, the partner that
                        # receives the recorded impulse
                        i, j = j, i
                else:
                    j = box.wall_first[cal.face[i]]  # the plate acts through a slot of its wall
                stream(p, box, i, t_ev)
                stream(p, box, j, t_ev)
                if kind == codes.EVENT_PAIR:
                    dx, dy, dz, dvx = minimum_image(
                        box, t_ev, p.r[j, 0] - p.r[i, 0], p.r[j, 1] - p.r[i, 1],
                        p.r[j, 2] - p.r[i, 2])
                    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
                    kx = dx / dist
                    ky = dy / dist
                    kz = dz / dist
                    surface_speed = pair_contact(p, law, i, j, t_ev)[1]
                else:
                    dvx = 0.0
                    kx = 0.0
                    ky = 0.0
                    kz = -1.0 if cal.face[i] == 0 else 1.0
                    surface_speed = radius_rate(p, law, i)
                rapid = (t_ev - p.t_coll[i] < law.collapse_time
                         or t_ev - p.t_coll[j] < law.collapse_time)
                Jx, Jy, Jz, e, vn, dE = collide(p, law, i, j, kx, ky, kz, dvx, t_ev,
                                                surface_speed)
                if recording:
                    _record(buf, box, law, p, i, j, kind, t_ev, kx, ky, kz, Jx, Jy, Jz, e, vn,
                            dE)
                _tally_wall(box, p, j, Jx, Jy, Jz)
                # a wall's path is not changed by a collision: contacts predicted with it stay
                # valid
                if p.inv_mass[i] != 0.0:
                    p.counter[i] += 1
                    p.t_coll[i] = t_ev
                if p.inv_mass[j] != 0.0:
                    p.counter[j] += 1
                    p.t_coll[j] = t_ev
                else:
                    ints[codes.C_WALL_COLLISIONS] += 1
                    if kind == codes.EVENT_PLATE:
                        ints[codes.C_PLATE_COLLISIONS] += 1
                ints[codes.C_COLLISIONS] += 1
                if rapid:
                    ints[codes.C_RAPID_STREAK] += 1
                    if ints[codes.C_RAPID_STREAK] > COLLAPSE_LIMIT:
                        ints[codes.C_ERROR] |= codes.ERROR_COLLAPSE
                        ints[codes.C_ERROR_I] = i
                        ints[codes.C_ERROR_J] = j
                        floats[codes.F_ERROR_TIME] = t_ev
                        return codes.STATUS_ERROR
                else:
                    ints[codes.C_RAPID_STREAK] = 0
                a = i
                b = j
                # a plate's wall slot keeps its (plate-bound) event
                n_new = 2 if kind == codes.EVENT_PAIR else 1
                collided = True
            elif kind == codes.EVENT_REBUILD:
                rebuild(p, cells, box, nb, ctl, i, t_ev, st_cell, st_shift)
                ints[codes.C_CELL_CROSSINGS] += 1
                n_new = 1
            else:
                face = cal.face[i]
                stream(p, box, i, t_ev)
                old_cell = p.cell[i]
                _cross_cell(p, cells, box, i, face, t_ev)
                if record:
                    if recording:
                        _record_crossing(buf, p, i, t_ev, 1.0 if (face & 1) else -1.0)
                    ints[codes.C_PLANE_CROSSINGS] += 1
                if (face >> 1) == 3:
                    ints[codes.C_EDGE_WRAPS] += 1
                else:
                    ints[codes.C_CELL_CROSSINGS] += 1
                predict_after_crossing(p, cal, cells, box, law, ctl, i, t_ev, face, old_cell,
                                       st_cell, st_shift)
        for q in range(n_new):
            k = a if q == 0 else b
            if lists:
                predict_nl(p, cal, box, law, nb, ctl, k, t_ev)
            else:
                predict(p, cal, cells, box, law, ctl, k, t_ev, st_cell, st_shift)
        if ints[codes.C_ERROR] != 0:
            return codes.STATUS_ERROR
        if collided:
            collisions_here += 1
            if collisions_here >= max_collisions:
                return codes.STATUS_COLLISIONS
