"""Reordering particle slots by cell, so that neighbours are near each other in memory.

Why: the contact search reads the state of every particle in the neighbouring cells; when slots
are scattered over 10^6 particles each read misses the cache. Renumbering the slots in cell order
from time to time keeps the reads local (the fastest published EDMD codes do the same).

``permute(p, cal, cells, nb, perm)`` moves old slot ``perm[k]`` to new slot k in every
per-particle array and renames every stored slot index (heap entries, partners, list entries),
then refiles the cells in the new order. Dynamics are unchanged; only memory order changes.
"""
import numpy as np
from numba.extending import overload

from .cells import insert
from .options import njit
from .queue import F_LIST, F_NEXT, F_PREV, NEAR
from .sizes import _is_mixed, mixed


@njit(allocates=True)
def _permute_rows(a, perm):
    tmp = a.copy()
    for k in range(perm.shape[0]):
        a[k] = tmp[perm[k]]


def _permute_radius(p, perm):
    """A mixture's radii follow their slots; nothing to do with one diameter."""
    if mixed(p):
        _permute_rows(p.radius, perm)


@overload(_permute_radius, jit_options={"cache": True})
def _permute_radius_impl(p, perm):
    # the one-diameter tuple has no radius field: its version must not name it
    if _is_mixed(getattr(p, "instance_class", None)):
        def impl(p, perm):
            _permute_rows(p.radius, perm)
        return impl
    return lambda p, perm: None


@njit(allocates=True)
def permute(p, cal, cells, nb, perm):
    N = perm.shape[0]
    inv = np.empty(N, np.int64)
    for k in range(N):
        inv[perm[k]] = k
    _permute_rows(p.hot, perm)  # r, v, t_last and inv_mass are views of it
    _permute_rows(p.omega, perm)
    _permute_rows(p.t_coll, perm)
    _permute_radius(p, perm)
    for c in (p.counter, p.cell):
        _permute_rows(c, perm)
    for f in (cal.time, cal.pair_time):
        _permute_rows(f, perm)
    for g in (cal.kind, cal.partner, cal.partner_counter, cal.face):
        _permute_rows(g, perm)
    for k in range(N):
        if cal.partner[k] >= 0:
            cal.partner[k] = inv[cal.partner[k]]
    # the heap's entries and the filed particles' lists keep their order, under the new names
    _permute_rows(cal.heap_pos, perm)
    _permute_rows(cal.filed, perm)
    for k in range(N):
        if cal.filed[k, F_LIST] == NEAR:
            cal.heap[cal.heap_pos[k]] = k
        for c in (F_NEXT, F_PREV):
            if cal.filed[k, c] >= 0:
                cal.filed[k, c] = inv[cal.filed[k, c]]
    for b in range(cal.ring.shape[0]):
        if cal.ring[b] >= 0:
            cal.ring[b] = inv[cal.ring[b]]
    # refile the cells in slot order (each particle keeps its cell)
    cells.head[:] = -1
    for k in range(N - 1, -1, -1):
        insert(p, cells, k, p.cell[k])
    if nb.enabled != 0:
        _permute_rows(nb.centre, perm)
        _permute_rows(nb.count, perm)
        _permute_rows(nb.list, perm)
        for k in range(N):
            for m in range(nb.count[k]):
                nb.list[k, m] = inv[nb.list[k, m]]
