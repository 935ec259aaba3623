"""Cell list, its neighbour stencil (with the extra Lees–Edwards column), and cell crossings.

Cells are at least one diameter wide, so any two particles that can touch before either leaves
its cell are in neighbouring cells. A particle's cell changes only at a cell-crossing event.

Lees–Edwards stencil
--------------------
Across a sheared z face the image layer slides by Δx(t). With k = ⌊γHt / w_x⌋ fixed, the image
columns that can hold a contact partner of a particle in column ix are, across the top face,
ix-k-2 … ix-k+1, and across the bottom face ix+k-1 … ix+k+2: four columns instead of three,
valid for the whole interval in which k is constant. When k grows by one (a "shift" event, at
t = (k+1) w_x / (γH)), one new column enters each stencil and only that column is scanned.
"""
import math

import numpy as np

from .options import njit
from .roots import first_passage

#: longest stencil: 3 z-rows × 3 y-rows × 4 x-columns
STENCIL_MAX = 36
#: stencil modes (a mode ≥ 0 is a face code 2*axis + up: only the 3 × 3 layer of cells on that
#: side, the cells a particle adds to its stencil when it crosses that face)
STENCIL_FULL = -1
STENCIL_NEW_COLUMN = -2


@njit
def unpack(cells, c):
    """(ix, iy, iz) of cell c."""
    return (np.int64(cells.coords[c, 0]), np.int64(cells.coords[c, 1]),
            np.int64(cells.coords[c, 2]))


@njit
def pack(cells, ix, iy, iz):
    return ix + cells.n[0] * (iy + cells.n[1] * iz)


@njit
def insert(p, cells, i, c):
    first = cells.head[c]
    cells.next[i] = first
    cells.prev[i] = -1
    if first >= 0:
        cells.prev[first] = i
    cells.head[c] = i
    p.cell[i] = c


@njit
def remove(p, cells, i):
    c = p.cell[i]
    nxt = cells.next[i]
    prv = cells.prev[i]
    if prv >= 0:
        cells.next[prv] = nxt
    else:
        cells.head[c] = nxt
    if nxt >= 0:
        cells.prev[nxt] = prv


@njit
def cell_of_position(cells, x, y, z):
    ix = int(math.floor(x / cells.width[0]))
    iy = int(math.floor(y / cells.width[1]))
    iz = int(math.floor(z / cells.width[2]))
    ix = min(max(ix, 0), cells.n[0] - 1)
    iy = min(max(iy, 0), cells.n[1] - 1)
    iz = min(max(iz, 0), cells.n[2] - 1)
    return pack(cells, ix, iy, iz)


@njit
def build(p, cells):
    """File every particle in the cell that holds its stored position."""
    cells.head[:] = -1
    for i in range(p.r.shape[0]):
        c = cell_of_position(cells, p.r[i, 0], p.r[i, 1], p.r[i, 2])
        insert(p, cells, i, c)


@njit
def crossing_time(p, cells, box, i, az):
    """Absolute time at which particle ``i`` leaves its cell, and the face: 2*axis + (1 if up).

    ``az`` is i's vertical acceleration: the z crossing is then parabolic. Between walls the
    lowest and highest cell layers have no outer z face (the plates keep particles inside).
    """
    ix, iy, iz = unpack(cells, p.cell[i])
    best = np.inf
    face = -1
    for axis in range(2):
        idx = ix if axis == 0 else iy
        vel = p.v[i, axis]
        if vel > 0.0:
            dt = ((idx + 1) * cells.width[axis] - p.r[i, axis]) / vel
            f = 2 * axis + 1
        elif vel < 0.0:
            dt = (idx * cells.width[axis] - p.r[i, axis]) / vel
            f = 2 * axis
        else:
            continue
        if dt < best:
            best = dt
            face = f
    vz = p.v[i, 2]
    has_up = not (box.walls != 0 and iz == cells.n[2] - 1)
    has_down = not (box.walls != 0 and iz == 0)
    if az == 0.0:
        if vz > 0.0 and has_up:
            dt = ((iz + 1) * cells.width[2] - p.r[i, 2]) / vz
            if dt < best:
                best = dt
                face = 5
        elif vz < 0.0 and has_down:
            dt = (iz * cells.width[2] - p.r[i, 2]) / vz
            if dt < best:
                best = dt
                face = 4
    else:
        # round-off may leave the stored z just outside the cell: measure from the face
        if has_up:
            up = max((iz + 1) * cells.width[2] - p.r[i, 2], 0.0)
            dt = first_passage(up, vz, az, True)
            if dt < best:
                best = dt
                face = 5
        if has_down:
            down = min(iz * cells.width[2] - p.r[i, 2], 0.0)
            dt = first_passage(down, vz, az, False)
            if dt < best:
                best = dt
                face = 4
    if best < 0.0:  # round-off left the stored position just outside its cell
        best = 0.0
    return p.t_last[i] + best, face


@njit
def _le_local_offset(box, cells, t, le_k):
    """Offset Δx written as k_mod w_x + f w_x with the event-maintained k (f in [0, 1])."""
    wx = cells.width[0]
    k_mod = le_k % cells.n[0]
    frac = box.shear_rate * box.L[2] * t - le_k * wx
    return k_mod, k_mod * wx + frac


@njit
def stencil(cells, box, c, t, le_k, mode, out_cell, out_shift):
    """Neighbour cells of cell ``c`` at time ``t`` with the image shift of each.

    Fills ``out_cell[k]`` and ``out_shift[k] = (sx, sy, sz, dvx)``: a particle j filed in
    ``out_cell[k]`` is seen at r_j + (sx, sy, sz) with velocity v_j + (dvx, 0, 0). Returns the
    count. ``mode``: ``STENCIL_FULL``; ``STENCIL_NEW_COLUMN`` (only the Lees–Edwards column that
    entered at the last shift, for cells of a sheared layer); or a face code 2*axis + up (only the
    cells a crossing of that face adds: the 3 × 3 layer beyond it, and next to a sheared face,
    for an x or y crossing within the layer, the one new image column or the new 4-cell row;
    a z crossing into or out of a sheared layer changes the stencil's shape and needs
    ``STENCIL_FULL``).
    """
    nx = cells.n[0]
    ny = cells.n[1]
    nz = cells.n[2]
    Lx = box.L[0]
    ix, iy, iz = unpack(cells, c)
    lo0, hi0, lo1, hi1, lo2, hi2 = -1, 2, -1, 2, -1, 2
    if mode >= 0:
        d = 1 if (mode & 1) else -1
        axis = mode >> 1
        if axis == 0:
            lo0, hi0 = d, d + 1
        elif axis == 1:
            lo1, hi1 = d, d + 1
        else:
            lo2, hi2 = d, d + 1
    count = 0
    for dz in range(lo2, hi2):
        jz = iz + dz
        sz = 0.0
        crossing = 0
        if box.walls != 0 and (jz < 0 or jz >= nz):
            continue  # nothing beyond the plates
        if jz < 0:
            jz += nz
            sz = -box.L[2]
            crossing = -1
        elif jz >= nz:
            jz -= nz
            sz = box.L[2]
            crossing = 1
        sheared = crossing != 0 and box.lees_edwards != 0
        if mode == STENCIL_NEW_COLUMN and not sheared:
            continue
        for dy in range(lo1, hi1):
            jy = iy + dy
            sy = 0.0
            if jy < 0:
                jy += ny
                sy = -box.L[1]
            elif jy >= ny:
                jy -= ny
                sy = box.L[1]
            if not sheared:
                for dx in range(lo0, hi0):
                    jx = ix + dx
                    sx = 0.0
                    if jx < 0:
                        jx += nx
                        sx = -Lx
                    elif jx >= nx:
                        jx -= nx
                        sx = Lx
                    out_cell[count] = pack(cells, jx, jy, jz)
                    out_shift[count, 0] = sx
                    out_shift[count, 1] = sy
                    out_shift[count, 2] = sz
                    out_shift[count, 3] = 0.0
                    count += 1
            else:
                k_mod, offset = _le_local_offset(box, cells, t, le_k)
                dvx = crossing * box.shear_rate * box.L[2]
                if crossing > 0:
                    first = ix - k_mod - 2
                else:
                    first = ix + k_mod - 1
                c_lo = 0
                c_hi = 4
                if mode == STENCIL_NEW_COLUMN:
                    if crossing > 0:
                        c_hi = 1
                    else:
                        c_lo = 3
                elif mode >= 0 and (mode >> 1) == 0:
                    # an x crossing slides the four-column window by one: one column is new
                    if mode & 1:
                        c_lo = 3
                    else:
                        c_hi = 1
                for col in range(c_lo, c_hi):
                    # jx_raw lies within a few boxes of [0, nx): wrap without integer division
                    jx = first + col
                    q = 0
                    while jx < 0:
                        jx += nx
                        q -= 1
                    while jx >= nx:
                        jx -= nx
                        q += 1
                    out_cell[count] = pack(cells, jx, jy, jz)
                    out_shift[count, 0] = crossing * offset + q * Lx
                    out_shift[count, 1] = sy
                    out_shift[count, 2] = sz
                    out_shift[count, 3] = dvx
                    count += 1
    return count


@njit
def in_sheared_layer(cells, box, c):
    """Whether cell ``c`` borders a Lees–Edwards face (its stencil has shifted columns)."""
    if box.lees_edwards == 0:
        return False
    iz = cells.coords[c, 2]
    return iz == 0 or iz == cells.n[2] - 1
