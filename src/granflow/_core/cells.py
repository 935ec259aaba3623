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

Sliding slabs
-------------
Under shear most cell crossings are along x and come from the mean flow u_x = γ(z - H/2), not
from the thermal motion. With sliding cells (``cells.slabs`` = K > 1) the z layers are grouped into K slabs of
n_z/K layers, and the x grid of slab s moves with the slab's mean flow
u_s = γ(H/K)(s + 1/2) - γH/2, so a crossing comes from the velocity relative to the slab.
Neighbouring slabs then slide past each other at γH/K, and so do slab K-1 and the Lees–Edwards
image of slab 0 (u_0 + γH = u_K): every slab face is a sheared face of the kind above, with
k = ⌊γ(H/K)t / w_x⌋, all shifting together. Cell ix of slab s covers x in
[o_s + ix w_x, o_s + (ix+1) w_x) mod L_x with o_s = u_s t, so a cell may straddle the box edge:
pair separations then take the nearest image along x per pair, and passing the box edge inside
a cell is an event of its own (faces 6 and 7) that only wraps x. K = 1 is the grid at rest.
"""
import math

import numpy as np
from numba.extending import overload

from .options import njit
from .roots import first_passage

#: longest stencil: 3 z-rows × 3 y-rows × 4 x-columns
STENCIL_MAX = 36
#: stencil modes (a mode ≥ 0 is a face code 2*axis + up: only the 3 × 3 layer of cells on that
#: side, the cells a particle adds to its stencil when it crosses that face)
STENCIL_FULL = -1
STENCIL_NEW_COLUMN = -2


def sliding(cells):
    """Whether ``cells`` is a sliding-slab grid (:class:`granflow.state.SlidingCells`)."""
    return bool(getattr(type(cells), "SLIDING", False))


@overload(sliding, jit_options={"cache": True})
def _sliding_constant(cells):
    # a compile-time constant of the tuple's class: the kernels are compiled once per grid
    # kind and a grid at rest carries none of the sliding code (measured: 11 % of the elastic
    # rate when it was a run-time branch)
    value = bool(getattr(getattr(cells, "instance_class", None), "SLIDING", False))
    return lambda cells: value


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
def grid_velocity(cells, box, iz):
    """x velocity of the cell grid in z layer ``iz``: its slab's mean flow (0 with one slab)."""
    if not sliding(cells):
        return 0.0
    return cells.layer_u[iz]


@njit
def column_in_layer(p, cells, box, i, iz):
    """The x column of layer ``iz``'s (moving) grid that holds particle ``i``'s stored x."""
    x = p.r[i, 0]
    if sliding(cells):
        # the moving frame x - u t, as in the crossing time
        Lx = box.L[0]
        x -= grid_velocity(cells, box, iz) * p.t_last[i]
        x -= Lx * math.floor(x / Lx)
    ix = int(math.floor(x / cells.width[0]))
    return min(max(ix, 0), cells.n[0] - 1)


@njit
def cell_of_particle(p, cells, box, i):
    """The cell holding particle ``i``'s stored position in its layer's (moving) grid."""
    c = cell_of_position(cells, p.r[i, 0], p.r[i, 1], p.r[i, 2])
    _, iy, iz = unpack(cells, c)
    return pack(cells, column_in_layer(p, cells, box, i, iz), iy, iz)


@njit
def build(p, cells, box):
    """File every particle in the cell that holds its stored position."""
    cells.head[:] = -1
    for i in range(p.r.shape[0]):
        insert(p, cells, i, cell_of_particle(p, cells, box, i))


@njit
def _xy_crossing(p, cells, i, ix, iy):
    """Earliest exit of ``i`` through an x or y face of a grid at rest: (Δt, face)."""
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
    return best, face


@njit
def _xy_crossing_sliding(x, y, vx, vy, t_last, u, ix, iy, wx, wy, Lx):
    """The same in a sliding slab's grid (x velocity ``u``), and the box edge x = 0 or L_x
    (faces 6, 7). Scalars only: a call that passes the state tuples costs more than this.
    """
    best = np.inf
    face = -1
    if vy > 0.0:
        best = ((iy + 1) * wy - y) / vy
        face = 3
    elif vy < 0.0:
        best = (iy * wy - y) / vy
        face = 2
    vel = vx - u
    # x in the frame of the moving grid, the image nearest the particle's cell
    pos = x - u * t_last
    pos -= Lx * math.floor((pos - (ix + 0.5) * wx) / Lx + 0.5)
    if vel > 0.0:
        dt = ((ix + 1) * wx - pos) / vel
        if dt < best:
            best = dt
            face = 1
    elif vel < 0.0:
        dt = (ix * wx - pos) / vel
        if dt < best:
            best = dt
            face = 0
    if u != 0.0:
        if vx > 0.0:
            dt = (Lx - x) / vx
            if dt < best:
                best = dt
                face = 7
        elif vx < 0.0:
            dt = -x / vx
            if dt < best:
                best = dt
                face = 6
    return best, face


@njit
def crossing_time(p, cells, box, i, az):
    """Absolute time at which particle ``i`` leaves its cell, and the face: 2*axis + (1 if up).

    ``az`` is i's vertical acceleration: the z crossing is then parabolic. Between walls the
    lowest and highest cell layers have no outer z face (the plates keep particles inside).
    With sliding slabs x is measured in the slab's moving grid, and face 6 or 7 is the box
    edge x = 0 or L_x passed inside a cell.
    """
    ix, iy, iz = unpack(cells, p.cell[i])
    if sliding(cells):
        best, face = _xy_crossing_sliding(p.r[i, 0], p.r[i, 1], p.v[i, 0], p.v[i, 1], p.t_last[i],
                                          cells.layer_u[iz], ix, iy, cells.width[0],
                                          cells.width[1], box.L[0])
    else:
        best, face = _xy_crossing(p, cells, i, ix, iy)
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
def _le_local_offset(shear_rate, H, Lx, wx, nx, t, le_k, slides):
    """(k mod n_x, image offset along x of the row across a sheared face). Scalars only.

    With one slab the offset is Δx written as k_mod w_x + f w_x with the event-maintained k
    (f in [0, 1]), exact for the per-cell image shift. With sliding slabs the Lees–Edwards image
    offset Δx(t) mod L_x (the pairs take the nearest x image themselves).
    """
    k_mod = le_k % nx
    if slides:
        s = shear_rate * H * t
        return k_mod, s - Lx * math.floor(s / Lx)
    frac = shear_rate * H * t - le_k * wx
    return k_mod, k_mod * wx + frac


@njit
def shift_speed(cells, box):
    """Speed at which neighbouring slabs (or the Lees–Edwards images) slide: γH/K."""
    return box.shear_rate * box.L[2] / cells.slabs


@njit
def stencil_bounds(mode):
    """Offset ranges (lo0, hi0, lo1, hi1, lo2, hi2) of the neighbour cells to search: the whole
    3 × 3 × 3 block for ``mode`` < 0, else the one new face of a particle that crossed into
    its cell (``mode`` = 2·axis + (1 if it moved up along the axis else 0)): its new neighbours
    lie only in the layer of cells beyond that face.
    """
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
    return lo0, hi0, lo1, hi1, lo2, hi2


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
    lo0, hi0, lo1, hi1, lo2, hi2 = stencil_bounds(mode)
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
        sheared = (box.lees_edwards != 0 and dz != 0
                   and (cells.layer_edge[iz] & (2 if dz > 0 else 1)) != 0)
        if mode == STENCIL_NEW_COLUMN and not sheared:
            continue
        k_mod = 0
        offset = 0.0
        dvx = 0.0
        if sheared:
            k_mod, offset = _le_local_offset(box.shear_rate, box.L[2], Lx, cells.width[0], nx, t,
                                             le_k, sliding(cells))
            dvx = crossing * box.shear_rate * box.L[2]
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
                if dz > 0:
                    first = ix - k_mod - 2
                else:
                    first = ix + k_mod - 1
                c_lo = 0
                c_hi = 4
                if mode == STENCIL_NEW_COLUMN:
                    if dz > 0:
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
    return cells.layer_edge[cells.coords[c, 2]] != 0
