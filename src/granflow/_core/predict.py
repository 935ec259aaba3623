"""Prediction of a particle's next event. Never executes anything.

The next event of particle i is the earlier of its first contact with a particle of its stencil
cells and its own cell crossing. The contact is kept (time, partner, partner's collision counter)
even when the crossing comes first: at the crossing i's trajectory is unchanged, so only the
layer of cells the crossing adds needs scanning, unless the kept partner has collided since.
"""
import numpy as np

from . import codes
from .cells import (STENCIL_FULL, STENCIL_MAX, STENCIL_NEW_COLUMN, crossing_time,
                    in_sheared_layer, stencil)
from .motion import position_at, state_at
from .options import njit
from .queue import build, update
from .roots import sphere_sphere


@njit
def flag_overlap(ctl, i, j, t, relative_overlap):
    """Set the overlap error bit with its context (particles, time, (r² - σ²)/σ²)."""
    ctl.ints[codes.C_ERROR] |= codes.ERROR_OVERLAP
    ctl.ints[codes.C_ERROR_I] = i
    ctl.ints[codes.C_ERROR_J] = j
    ctl.floats[codes.F_ERROR_TIME] = t
    ctl.floats[codes.F_ERROR_VALUE] = relative_overlap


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
    hot = p.hot
    for s in range(n_st):
        sx = st_shift[s, 0] - xi
        sy = st_shift[s, 1] - yi
        sz = st_shift[s, 2] - zi
        dvx_img = st_shift[s, 3] - vxi
        j = cells.head[st_cell[s]]
        while j >= 0:
            if j != i and not (wall_i and hot[j, 7] == 0.0):
                xj, yj, zj, vxj, vyj, vzj = state_at(hot, j, t)
                dx = xj + sx
                dy = yj + sy
                dz = zj + sz
                dt = sphere_sphere(dx, dy, dz, vxj + dvx_img, vyj - vyi, vzj - vzi,
                                          sigma2, law.overlap_tol, best)
                if dt < best:
                    if dt < 0.0:
                        flag_overlap(ctl, i, j, t, (dx * dx + dy * dy + dz * dz - sigma2) / sigma2)
                        return np.inf, -1
                    best = dt
                    partner = j
            j = cells.next[j]
    return t + best, partner


@njit
def _set_times(p, cal, cells, i, t_pair, partner):
    """Keep the contact (t_pair, partner) and set i's event to it or to its cell crossing."""
    cal.pair_time[i] = t_pair
    cal.partner[i] = partner
    if partner >= 0:
        cal.partner_counter[i] = p.counter[partner]
    t_cell, face = crossing_time(p, cells, i)
    if p.inv_mass[i] == 0.0:
        t_cell = np.inf  # wall particles stay filed where they are (moved by the walls' own code)
    if t_pair < t_cell:
        cal.time[i] = t_pair
        cal.kind[i] = codes.EVENT_PAIR
    else:
        cal.time[i] = t_cell
        cal.kind[i] = codes.EVENT_CELL
        cal.face[i] = face


@njit
def predict(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift):
    """Re-predict particle ``i``'s next event from time ``t`` over its whole stencil."""
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], STENCIL_FULL, st_cell,
                   st_shift)
    t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
    _set_times(p, cal, cells, i, t_pair, partner)
    update(cal, i)


@njit
def predict_after_crossing(p, cal, cells, box, law, ctl, i, t, face, old_cell, st_cell,
                           st_shift):
    """Re-predict ``i`` after it crossed ``face`` out of ``old_cell`` (trajectory unchanged).

    If the kept contact is still valid, only the layer of cells beyond the face is new; next to
    a sheared Lees–Edwards face the stencil changes shape, so the whole stencil is scanned.
    """
    partner = cal.partner[i]
    valid = partner < 0 or p.counter[partner] == cal.partner_counter[i]
    wrapped = p.cell[i] == old_cell  # only possible with a single cell along the axis
    if (not valid or wrapped or in_sheared_layer(cells, box, p.cell[i])
            or in_sheared_layer(cells, box, old_cell)):
        predict(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift)
        return
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], face, st_cell, st_shift)
    t_new, j = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
    if t_new < cal.pair_time[i]:
        _set_times(p, cal, cells, i, t_new, j)
    else:
        _set_times(p, cal, cells, i, cal.pair_time[i], partner)
    update(cal, i)


@njit
def predict_new_column(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift):
    """After a Lees–Edwards shift: test only the column that entered ``i``'s stencil.

    i's trajectory did not change, so its kept contact and its crossing stay valid; an earlier
    contact with a particle of the new column replaces the contact.
    """
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], STENCIL_NEW_COLUMN,
                   st_cell, st_shift)
    if n_st == 0:
        return
    t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
    if t_pair < cal.pair_time[i]:
        cal.pair_time[i] = t_pair
        cal.partner[i] = partner
        cal.partner_counter[i] = p.counter[partner]
        if t_pair < cal.time[i]:
            cal.time[i] = t_pair
            cal.kind[i] = codes.EVENT_PAIR
            update(cal, i)


@njit
def predict_all(p, cal, cells, box, law, ctl, t):
    """Predict every particle from time ``t`` and rebuild the heap."""
    st_cell = ctl.stencil_cell
    st_shift = ctl.stencil_shift
    for i in range(p.r.shape[0]):
        n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], STENCIL_FULL, st_cell,
                       st_shift)
        t_pair, partner = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
        _set_times(p, cal, cells, i, t_pair, partner)
    build(cal)
