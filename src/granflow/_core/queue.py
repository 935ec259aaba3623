"""Event calendar: an 8-ary min-heap over particle slots with the keys stored inline.

Each particle owns exactly one entry, updated in place when its event is re-predicted, so the
heap never holds stale copies; an event whose partner has collided since is recognised by the
partner's collision counter when it reaches the top (see :mod:`granflow._core.loop`).

Why this shape: a re-predicted event usually lies far in the future, so most updates sift down
from near the root. With keys inline (``heap_key[pos]`` beside ``heap[pos]``) the eight children
of a node are one 64-byte cache line of keys, so a sift touches about log8 N lines instead of
2 log2 N scattered ones (measured: 8-ary ≈ 4-ary + 5 % ≈ binary + 10 % at N = 32 000). A bucket
calendar (Paul, J. Comput. Phys. 221, 615 (2007)) was tried and was slower up to N = 10^6 here.
Written on plain arrays because typed containers are an order of magnitude slower in numba.
"""
from .options import njit

ARITY = 8


@njit(hot=True)
def _place(cal, pos, i, key):
    cal.heap[pos] = i
    cal.heap_key[pos] = key
    cal.heap_pos[i] = pos


@njit(hot=True)
def sift_up(cal, pos):
    heap = cal.heap
    keys = cal.heap_key
    i = heap[pos]
    key = keys[pos]
    while pos > 0:
        parent = (pos - 1) // ARITY
        if key < keys[parent]:
            _place(cal, pos, heap[parent], keys[parent])
            pos = parent
        else:
            break
    _place(cal, pos, i, key)


@njit(hot=True)
def _min_of_eight(keys, first):
    """(position, key) of the smallest of keys[first : first + 8], the leftmost on a tie (as
    a left-to-right scan picks it). A tournament of pairs: three levels of independent
    compare-and-selects instead of a chain of seven dependent, unpredictable branches
    (measured against the scan, interleaved: medians 1.05 × at N = 10^4 with one diameter and
    with a mixture, 8 pairs each; 1.09 × at N = 10^5, 4 pairs; benchmarks/README.md).
    """
    k0, k1, k2, k3 = keys[first], keys[first + 1], keys[first + 2], keys[first + 3]
    k4, k5, k6, k7 = keys[first + 4], keys[first + 5], keys[first + 6], keys[first + 7]
    p01 = first + 1 if k1 < k0 else first
    m01 = k1 if k1 < k0 else k0
    p23 = first + 3 if k3 < k2 else first + 2
    m23 = k3 if k3 < k2 else k2
    p45 = first + 5 if k5 < k4 else first + 4
    m45 = k5 if k5 < k4 else k4
    p67 = first + 7 if k7 < k6 else first + 6
    m67 = k7 if k7 < k6 else k6
    p03 = p23 if m23 < m01 else p01
    m03 = m23 if m23 < m01 else m01
    p47 = p67 if m67 < m45 else p45
    m47 = m67 if m67 < m45 else m45
    if m47 < m03:
        return p47, m47
    return p03, m03


@njit(hot=True)
def sift_down(cal, pos):
    heap = cal.heap
    keys = cal.heap_key
    n = heap.shape[0]
    i = heap[pos]
    key = keys[pos]
    while True:
        first = ARITY * pos + 1
        if first + ARITY <= n:
            best, best_key = _min_of_eight(keys, first)
        elif first < n:  # the one node with fewer than eight children
            best = first
            best_key = keys[first]
            for c in range(first + 1, n):
                if keys[c] < best_key:
                    best = c
                    best_key = keys[c]
        else:
            break
        if best_key < key:
            _place(cal, pos, heap[best], best_key)
            pos = best
        else:
            break
    _place(cal, pos, i, key)


@njit(hot=True)
def update(cal, i):
    """Restore the heap order after ``cal.time[i]`` changed."""
    pos = cal.heap_pos[i]
    key = cal.time[i]
    cal.heap_key[pos] = key
    if pos > 0 and key < cal.heap_key[(pos - 1) // ARITY]:
        sift_up(cal, pos)
    else:
        sift_down(cal, pos)


@njit
def build(cal):
    """Heapify all slots (after every particle has been predicted)."""
    n = cal.heap.shape[0]
    for k in range(n):
        cal.heap[k] = k
        cal.heap_pos[k] = k
        cal.heap_key[k] = cal.time[k]
    for k in range((n - 2) // ARITY, -1, -1):
        sift_down(cal, k)
