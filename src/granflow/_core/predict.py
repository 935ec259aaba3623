"""Prediction of a particle's next event. Never executes anything.

The next event of particle i is the earliest of its contacts with the particles of its stencil
cells and its own cell crossing. The result goes into i's calendar slot together with the
partner's collision counter, so that a later collision of the partner invalidates it.
"""
import numpy as np

from . import codes
from .cells import STENCIL_MAX, crossing_time, stencil
from .motion import position_at
from .options import njit
from .queue import build, update
from .roots import sphere_sphere


@njit
def _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st):
    """Earliest contact of ``i`` with the particles of the given stencil cells.

    Returns (absolute time, partner); partner -1 if none. Sets the overlap error bit on an
    overlap.
    """
    xi, yi, zi = position_at(p, i, t)
    vxi = p.v[i, 0]
    vyi = p.v[i, 1]
    vzi = p.v[i, 2]
    wall_i = p.inv_mass[i] == 0.0
    sigma2 = law.sigma * law.sigma
    best = np.inf
    partner = -1
    for s in range(n_st):
        sx = st_shift[s, 0]
        sy = st_shift[s, 1]
        sz = st_shift[s, 2]
        dvx_img = st_shift[s, 3]
        j = cells.head[st_cell[s]]
        while j >= 0:
            if j != i and not (wall_i and p.inv_mass[j] == 0.0):
                dtj = t - p.t_last[j]
                dx = p.r[j, 0] + p.v[j, 0] * dtj + sx - xi
                dy = p.r[j, 1] + p.v[j, 1] * dtj + sy - yi
                dz = p.r[j, 2] + p.v[j, 2] * dtj + sz - zi
                dt = sphere_sphere(
                    dx, dy, dz, p.v[j, 0] + dvx_img - vxi, p.v[j, 1] - vyi, p.v[j, 2] - vzi,
                    sigma2, law.overlap_tol,
                )
                if dt < best:
                    if dt < 0.0:
                        ctl.ints[codes.C_ERROR] |= codes.ERROR_OVERLAP
                        ctl.ints[codes.C_ERROR_I] = i
                        ctl.ints[codes.C_ERROR_J] = j
                        ctl.floats[codes.F_ERROR_TIME] = t
                        ctl.floats[codes.F_ERROR_VALUE] = (
                            dx * dx + dy * dy + dz * dz - sigma2
                        ) / sigma2
                        return np.inf, -1
                    best = dt
                    partner = j
            j = cells.next[j]
    return t + best, partner


@njit
def predict(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift):
    """Re-predict particle ``i``'s next event from time ``t`` over its whole stencil."""
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], False, st_cell, st_shift)
    t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
    t_cell, face = crossing_time(p, cells, i)
    if p.inv_mass[i] == 0.0:
        t_cell = np.inf  # wall particles stay filed where they are (moved by the walls' own code)
    if t_pair < t_cell:
        cal.time[i] = t_pair
        cal.kind[i] = codes.EVENT_PAIR
        cal.partner[i] = partner
        cal.partner_counter[i] = p.counter[partner]
    else:
        cal.time[i] = t_cell
        cal.kind[i] = codes.EVENT_CELL
        cal.partner[i] = -1
        cal.face[i] = face
    update(cal, i)


@njit
def predict_new_column(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift):
    """After a Lees–Edwards shift: test only the column that entered ``i``'s stencil.

    i's trajectory did not change, so its scheduled event stays valid; it is replaced only by an
    earlier contact with a particle of the new column.
    """
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], True, st_cell, st_shift)
    if n_st == 0:
        return
    t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
    if t_pair < cal.time[i]:
        cal.time[i] = t_pair
        cal.kind[i] = codes.EVENT_PAIR
        cal.partner[i] = partner
        cal.partner_counter[i] = p.counter[partner]
        update(cal, i)


@njit
def predict_all(p, cal, cells, box, law, ctl, t):
    """Predict every particle from time ``t`` and rebuild the heap."""
    st_cell = np.empty(STENCIL_MAX, np.int64)
    st_shift = np.empty((STENCIL_MAX, 4))
    N = p.r.shape[0]
    # fill times first, then heapify once: O(N) instead of N sifts
    for i in range(N):
        cal.heap_pos[i] = i
        cal.heap[i] = i
    for i in range(N):
        n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], False, st_cell, st_shift)
        t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
        t_cell, face = crossing_time(p, cells, i)
        if p.inv_mass[i] == 0.0:
            t_cell = np.inf
        if t_pair < t_cell:
            cal.time[i] = t_pair
            cal.kind[i] = codes.EVENT_PAIR
            cal.partner[i] = partner
            cal.partner_counter[i] = p.counter[partner]
        else:
            cal.time[i] = t_cell
            cal.kind[i] = codes.EVENT_CELL
            cal.partner[i] = -1
            cal.face[i] = face
    build(cal)
