"""Prediction of a particle's next event. Never executes anything.

The next event of particle i is the earlier of its first contact with a particle of its stencil
cells and its own cell crossing. The contact is kept (time, partner, partner's collision counter)
even when the crossing comes first: at the crossing i's trajectory is unchanged, so only the
layer of cells the crossing adds needs scanning, unless the kept partner has collided since.
"""
import math

import numpy as np

from . import codes
from .cells import (
    STENCIL_FULL,
    STENCIL_NEW_COLUMN,
    crossing_time,
    in_sheared_layer,
    sliding,
    stencil,
    stencil_bounds,
)
from .motion import acceleration_z, free_flight_at, plate_z, state_at
from .options import njit
from .queue import build, update
from .roots import parabola_sphere, plate_contact, sphere_sphere, sphere_sphere_growing
from .sizes import mixed, radius_of, radius_rate, scale, slot_radius


@njit
def flag_overlap(ctl, i, j, t, relative_overlap):
    """Set the overlap error bit with its context (particles, time, (r² - σ²)/σ²)."""
    ctl.ints[codes.C_ERROR] |= codes.ERROR_OVERLAP
    ctl.ints[codes.C_ERROR_I] = i
    ctl.ints[codes.C_ERROR_J] = j
    ctl.floats[codes.F_ERROR_TIME] = t
    ctl.floats[codes.F_ERROR_VALUE] = relative_overlap


@njit
def flag_nonfinite(ctl, i, t, value):
    """Set the non-finite error bit: particle ``i`` has a NaN or infinite position, velocity or
    event time (``value``) at time ``t``.
    """
    ctl.ints[codes.C_ERROR] |= codes.ERROR_NONFINITE
    ctl.ints[codes.C_ERROR_I] = i
    ctl.ints[codes.C_ERROR_J] = -1
    ctl.floats[codes.F_ERROR_TIME] = t
    ctl.floats[codes.F_ERROR_VALUE] = value


@njit
def _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st):
    """Earliest contact of ``i`` with the particles of the given stencil cells.

    Returns (absolute time, partner); partner -1 if none. Sets the overlap error bit on an
    overlap. A pair with a relative acceleration (a mobile particle and a wall hemisphere under
    gravity, or a loaded wall) is solved as a quartic (docs/physics.md §3.2–3.4); otherwise the quadratic
    of free flight, with the contact distance growing during a packing compression.
    """
    hot = p.hot
    az_i = acceleration_z(box, i, hot[i, 7])
    xi, yi, zi, vxi, vyi, vzi = state_at(hot, i, t, az_i)
    wall_i = hot[i, 7] == 0.0
    sigma_now = law.sigma + law.growth * t
    sigma2 = sigma_now * sigma_now
    mix = mixed(p)
    # a mixture's pair distances: (a_i + a_j) grow, a_i's share read once
    grow = scale(law, t) if mix else 1.0
    a_i = slot_radius(p, i)
    rate_per_m = law.growth / law.sigma
    accelerated = box.gravity != 0.0 or box.load[codes.L_MASS] != 0.0
    # sliding slabs: a cell may straddle the box edge, so each pair takes its nearest x image
    nearest_x = sliding(cells)
    Lx = box.L[0]
    inv_Lx = 1.0 / Lx
    best = np.inf
    partner = -1
    for s in range(n_st):
        sx = st_shift[s, 0] - xi
        sy = st_shift[s, 1] - yi
        sz = st_shift[s, 2] - zi
        dvx_img = st_shift[s, 3] - vxi
        j = cells.head[st_cell[s]]
        while j >= 0:
            w_j = hot[j, 7]
            if j != i and not (wall_i and w_j == 0.0):
                az_j = acceleration_z(box, j, w_j) if accelerated else 0.0
                xj, yj, zj, vxj, vyj, vzj = state_at(hot, j, t, az_j)
                dx = xj + sx
                if nearest_x:
                    dx -= Lx * math.floor(dx * inv_Lx + 0.5)
                dy = yj + sy
                dz = zj + sz
                if mix:
                    d0 = a_i + slot_radius(p, j)
                    d_now = d0 * grow
                    d2 = d_now * d_now
                    d_rate = d0 * rate_per_m
                else:
                    d_now = sigma_now
                    d2 = sigma2
                    d_rate = law.growth
                if az_j != az_i:
                    dt = parabola_sphere(dx, dy, dz, vxj + dvx_img, vyj - vyi, vzj - vzi,
                                         0.0, 0.0, az_j - az_i, d2, law.overlap_tol, best)
                elif law.growth != 0.0:
                    dt = sphere_sphere_growing(dx, dy, dz, vxj + dvx_img, vyj - vyi, vzj - vzi,
                                               d_now, d_rate, law.overlap_tol, best)
                else:
                    dt = sphere_sphere(dx, dy, dz, vxj + dvx_img, vyj - vyi, vzj - vzi,
                                       d2, law.overlap_tol, best)
                if dt < best:
                    if dt < 0.0:
                        flag_overlap(ctl, i, j, t, (dx * dx + dy * dy + dz * dz - d2) / d2)
                        return np.inf, -1
                    best = dt
                    partner = j
            j = cells.next[j]
    return t + best, partner


@njit
def plain_box(cells, box, law):
    """Whether the fast contact search applies: a periodic box at rest (no walls, no
    Lees–Edwards, a grid at rest), free flight (no gravity, no load) and no growth.
    """
    return (not sliding(cells) and box.walls == 0 and box.lees_edwards == 0
            and box.gravity == 0.0 and box.load[codes.L_MASS] == 0.0 and law.growth == 0.0)


@njit
def interior_layer(p, cells, box, law, i):
    """Whether mobile particle ``i`` of a Lees–Edwards box in free flight (no growth) sits in a
    z layer that borders no sheared face: its stencil is then the plain 3 × 3 × 3 block of its
    slab's grid, with no image offsets along z (the layers next to the box's z faces are
    sheared), so :func:`_scan_plain` walks it.
    """
    return (box.lees_edwards != 0 and box.gravity == 0.0 and law.growth == 0.0
            and cells.layer_edge[cells.coords[p.cell[i], 2]] == 0)


@njit(hot=True)
def _scan_plain(p, cells, box, law, ctl, i, t, mode):
    """:func:`_scan` for a mobile ``i`` in a :func:`plain_box`, or in an interior layer of a
    Lees–Edwards box (:func:`interior_layer`), the stencil walked in place.

    The same cells in the same order with the same image shifts as :func:`stencil` (mode
    ``STENCIL_FULL`` or a face code), and the same arithmetic per pair (with sliding slabs the
    nearest x image per pair, as :func:`_scan`), so the same result bit for bit; but no stencil
    arrays are written and read back, and the per-pair branches for walls, accelerations and
    growth are gone.
    """
    hot = p.hot
    xi, yi, zi, vxi, vyi, vzi = free_flight_at(hot, i, t)
    mix = mixed(p)
    a_i = slot_radius(p, i)
    sigma2 = law.sigma * law.sigma
    nx = cells.n[0]
    ny = cells.n[1]
    nz = cells.n[2]
    ix = np.int64(cells.coords[p.cell[i], 0])
    iy = np.int64(cells.coords[p.cell[i], 1])
    iz = np.int64(cells.coords[p.cell[i], 2])
    lo0, hi0, lo1, hi1, lo2, hi2 = stencil_bounds(mode)
    # sliding slabs: a cell may straddle the box edge, so each pair takes its nearest x image
    nearest_x = sliding(cells)
    Lx = box.L[0]
    inv_Lx = 1.0 / Lx
    best = np.inf
    partner = -1
    for dz in range(lo2, hi2):
        jz = iz + dz
        sz = 0.0
        if jz < 0:
            jz += nz
            sz = -box.L[2]
        elif jz >= nz:
            jz -= nz
            sz = box.L[2]
        sz -= zi
        for dy in range(lo1, hi1):
            jy = iy + dy
            sy = 0.0
            if jy < 0:
                jy += ny
                sy = -box.L[1]
            elif jy >= ny:
                jy -= ny
                sy = box.L[1]
            sy -= yi
            row = nx * (jy + ny * jz)
            for dx in range(lo0, hi0):
                jx = ix + dx
                sx = 0.0
                if jx < 0:
                    jx += nx
                    sx = -box.L[0]
                elif jx >= nx:
                    jx -= nx
                    sx = box.L[0]
                sx -= xi
                dvx_img = 0.0 - vxi
                j = cells.head[jx + row]
                while j >= 0:
                    if j != i:
                        xj, yj, zj, vxj, vyj, vzj = free_flight_at(hot, j, t)
                        dx_ = xj + sx
                        if nearest_x:
                            dx_ -= Lx * math.floor(dx_ * inv_Lx + 0.5)
                        dy_ = yj + sy
                        dz_ = zj + sz
                        if mix:
                            d0 = a_i + slot_radius(p, j)
                            d2 = d0 * d0
                        else:
                            d2 = sigma2
                        dt = sphere_sphere(dx_, dy_, dz_, vxj + dvx_img, vyj - vyi, vzj - vzi,
                                           d2, law.overlap_tol, best)
                        if dt < best:
                            if dt < 0.0:
                                flag_overlap(ctl, i, j, t,
                                             (dx_ * dx_ + dy_ * dy_ + dz_ * dz_ - d2) / d2)
                                return np.inf, -1
                            best = dt
                            partner = j
                    j = cells.next[j]
    return t + best, partner


@njit(hot=True)
def _scan_any(p, cells, box, law, ctl, i, t, mode, st_cell, st_shift):
    """The contact search of ``mode`` (``STENCIL_FULL`` or a face code): the fast walk in a
    :func:`plain_box`, otherwise the stencil and :func:`_scan`.
    """
    if p.hot[i, 7] != 0.0 and (plain_box(cells, box, law)
                               or interior_layer(p, cells, box, law, i)):
        return _scan_plain(p, cells, box, law, ctl, i, t, mode)
    n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], mode, st_cell, st_shift)
    return _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)


@njit
def plate_time(p, box, law, ctl, i, t):
    """Earliest contact of mobile particle ``i`` with either flat plate: (absolute time, wall).

    The plates are the backstop behind the hemispheres (docs/physics.md §3.6): a sphere touches a plate
    when its centre is its radius σ_i/2 from the plate plane. The gap is quadratic in time (gravity on i, a
    loaded plate's own acceleration). (inf, -1) if none; sets the overlap bit on an overlap.
    """
    hot = p.hot
    az_i = box.gravity
    _, _, zi, _, _, vzi = state_at(hot, i, t, az_i)
    half = radius_of(p, law, i, t)
    half_rate = radius_rate(p, law, i)
    best = np.inf
    wall = -1
    for w in range(2):
        zw, vw = plate_z(box, w, t)
        if w == 0:
            gap = zi - half - zw
            vgap = vzi - vw - half_rate
            agap = az_i - box.wall[w, codes.W_AZ]
        else:
            gap = zw - zi - half
            vgap = vw - vzi - half_rate
            agap = box.wall[w, codes.W_AZ] - az_i
        dt = plate_contact(gap, vgap, agap, half, law.overlap_tol)
        if dt < best:
            if dt < 0.0:
                flag_overlap(ctl, i, box.wall_first[w], t, gap / half)
                return np.inf, -1
            best = dt
            wall = w
    return t + best, wall


@njit(hot=True)
def _set_times(p, cal, cells, box, law, ctl, i, t, t_pair, partner):
    """Keep the contact (t_pair, partner) and set i's event to it, to a plate contact, or to
    its cell crossing, whichever comes first.
    """
    cal.pair_time[i] = t_pair
    cal.partner[i] = partner
    if partner >= 0:
        cal.partner_counter[i] = p.counter[partner]
    # a NaN or inf in r or v makes every comparison false: i would never meet anyone and be
    # carried along silently. x - x is 0 only for finite x: one sum and one test per prediction
    h = p.hot
    s = h[i, 0] + h[i, 1] + h[i, 2] + h[i, 3] + h[i, 4] + h[i, 5]
    if s - s != 0.0:
        flag_nonfinite(ctl, i, t, s)
    inv_mass = p.inv_mass[i]
    t_cell, face = crossing_time(p, cells, box, i, acceleration_z(box, i, inv_mass))
    t_plate = np.inf
    wall = -1
    if box.walls != 0 and inv_mass != 0.0:
        t_plate, wall = plate_time(p, box, law, ctl, i, t)
    if t_pair <= t_cell and t_pair <= t_plate:
        cal.time[i] = t_pair
        cal.kind[i] = codes.EVENT_PAIR
    elif t_plate < t_cell:
        cal.time[i] = t_plate
        cal.kind[i] = codes.EVENT_PLATE
        cal.face[i] = wall
    else:
        cal.time[i] = t_cell
        cal.kind[i] = codes.EVENT_CELL
        cal.face[i] = face


@njit(hot=True)
def predict(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift):
    """Re-predict particle ``i``'s next event from time ``t`` over its whole stencil."""
    t_pair, partner = _scan_any(p, cells, box, law, ctl, i, t, STENCIL_FULL, st_cell, st_shift)
    _set_times(p, cal, cells, box, law, ctl, i, t, t_pair, partner)
    update(cal, i)


@njit(hot=True)
def predict_after_crossing(p, cal, cells, box, law, ctl, i, t, face, old_cell, st_cell,
                           st_shift):
    """Re-predict ``i`` after it crossed ``face`` out of ``old_cell`` (trajectory unchanged).

    If the kept contact is still valid, only the cells the crossing adds are new (see
    :func:`stencil`); a z crossing into or out of a layer next to a sheared Lees–Edwards face
    changes the stencil's shape, so then the whole stencil is scanned.
    """
    partner = cal.partner[i]
    valid = partner < 0 or p.counter[partner] == cal.partner_counter[i]
    if (face >> 1) == 3 and valid:
        # x wrapped at the box edge inside its cell: same cell, same stencil, same contact
        _set_times(p, cal, cells, box, law, ctl, i, t, cal.pair_time[i], partner)
        update(cal, i)
        return
    wrapped = p.cell[i] == old_cell  # only possible with a single cell along the axis
    if (not valid or wrapped
            or ((face >> 1) == 2 and (in_sheared_layer(cells, box, p.cell[i])
                                      or in_sheared_layer(cells, box, old_cell)))):
        predict(p, cal, cells, box, law, ctl, i, t, st_cell, st_shift)
        return
    t_new, j = _scan_any(p, cells, box, law, ctl, i, t, face, st_cell, st_shift)
    if t_new < cal.pair_time[i]:
        _set_times(p, cal, cells, box, law, ctl, i, t, t_new, j)
    else:
        _set_times(p, cal, cells, box, law, ctl, i, t, cal.pair_time[i], partner)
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
        _set_times(p, cal, cells, box, law, ctl, i, t, t_pair, partner)
    build(cal, t)
