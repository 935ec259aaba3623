"""Event calendar: a small 8-ary min-heap of the near events over a ring of unsorted time blocks.

Each particle owns exactly one entry, updated in place when its event is re-predicted, so the
calendar never holds stale copies; an event whose partner has collided since is recognised by
the partner's collision counter when it reaches the top (see :mod:`granflow._core.loop`).

Time is cut into blocks of width w from a base time t_b: block k is [t_b + k w, t_b + (k+1) w).
Only the events of the current block k_c and earlier sit in the heap (time < t_near =
t_b + (k_c + 1) w); a later event goes, unsorted, into the doubly linked list of its block, one
of B lists in a ring (block k in list k mod B, for k_c < k <= k_c + B), or into an overflow list
beyond the ring (and for inf, no event). When the heap holds no event before t_near, the next
block's list is moved into it; every B blocks the overflow is filed into the ring again. This is
the scheme of Paul (J. Comput. Phys. 221, 615 (2007)) and of Smallenburg's EDMD (arXiv
2201.01100), with the near events in a heap instead of a tree. Why: a re-predicted event usually
lies beyond the current block, and filing it costs a constant few stores instead of a sift
through the whole heap (log8 N levels, one cache line of eight child keys each); the heap keeps
about ``EVENTS_PER_BLOCK`` events, two or three levels that stay in the first-level cache.
Measured against the heap of all N events: 1.31 × the collision rate at N = 10^6 (median of 3
interleaved pairs), the same instruction count within 1 % at N = 10^4, where that heap was in
the cache already (benchmarks/README.md).

Layout: the first ``tally[Q_HEAP]`` entries of ``heap`` are the heap (8-ary, keys inline in
``heap_key``, ``heap_pos`` the position of each of its particles); the entries after them are
left over and mean nothing. ``filed[i]`` holds the links of i's list and the list itself
(``NEAR`` = in the heap, B = the overflow list): one 24-byte row, so one line read per filing.

The width w is chosen at :func:`build` so that the first block holds ``EVENTS_PER_BLOCK``
events (the k-th soonest predicted event); the ring of B = 4 N / ``EVENTS_PER_BLOCK`` blocks then
reaches about four mean event intervals per particle ahead. Written on plain arrays because
typed containers are an order of magnitude slower in numba.
"""
import numpy as np

from .options import njit

ARITY = 8
#: events the heap should hold (the events of one block): three levels of an 8-ary heap
EVENTS_PER_BLOCK = 128
#: ring blocks per EVENTS_PER_BLOCK particles (the ring reaches ~ this many event intervals ahead)
RING_REACH = 4

# cal.tally: heap size, current block k_c, events filed in the ring, in the overflow list, and
# the block at which the overflow list is filed into the ring next
Q_HEAP, Q_BLOCK, Q_RING, Q_OVER, Q_REFILE = 0, 1, 2, 3, 4
Q_SIZE = 5
# cal.filed columns: the next and previous particle of i's list (-1: none), and the list
F_NEXT, F_PREV, F_LIST = 0, 1, 2
# cal.span: base time t_b, block width w, t_near = t_b + (k_c + 1) w
S_BASE, S_WIDTH, S_NEAR = 0, 1, 2
S_SIZE = 3
#: ``cal.filed[i, F_LIST]`` of a particle whose event is in the heap
NEAR = -1


def ring_size(N):
    """Number of ring blocks B for N slots (at least 16)."""
    return max(16, (RING_REACH * N) // EVENTS_PER_BLOCK)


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
    n = cal.tally[Q_HEAP]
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
def _restore(cal, pos):
    """Heap order after the key at heap position ``pos`` changed."""
    key = cal.heap_key[pos]
    if pos > 0 and key < cal.heap_key[(pos - 1) // ARITY]:
        sift_up(cal, pos)
    else:
        sift_down(cal, pos)


@njit(hot=True)
def _to_heap(cal, i):
    """Put i (filed in no list) into the heap."""
    n = cal.tally[Q_HEAP]
    cal.tally[Q_HEAP] = n + 1
    _place(cal, n, i, cal.time[i])
    cal.filed[i, F_LIST] = NEAR
    sift_up(cal, n)


@njit(hot=True)
def _from_heap(cal, i):
    """Take i out of the heap: the heap's last entry fills its place."""
    n = cal.tally[Q_HEAP] - 1
    cal.tally[Q_HEAP] = n
    pos = cal.heap_pos[i]
    if pos != n:
        _place(cal, pos, cal.heap[n], cal.heap_key[n])
        _restore(cal, pos)


@njit(hot=True)
def _file(cal, i, b):
    """File i (out of the heap) at the head of list ``b`` (a ring block, or B: overflow)."""
    head = cal.ring[b]
    cal.filed[i, F_NEXT] = head
    cal.filed[i, F_PREV] = -1
    cal.filed[i, F_LIST] = b
    if head >= 0:
        cal.filed[head, F_PREV] = i
    cal.ring[b] = i
    if b == cal.ring.shape[0] - 1:
        cal.tally[Q_OVER] += 1
    else:
        cal.tally[Q_RING] += 1


@njit(hot=True)
def _unfile(cal, i):
    b = cal.filed[i, F_LIST]
    nxt = cal.filed[i, F_NEXT]
    prv = cal.filed[i, F_PREV]
    if prv >= 0:
        cal.filed[prv, F_NEXT] = nxt
    else:
        cal.ring[b] = nxt
    if nxt >= 0:
        cal.filed[nxt, F_PREV] = prv
    if b == cal.ring.shape[0] - 1:
        cal.tally[Q_OVER] -= 1
    else:
        cal.tally[Q_RING] -= 1


@njit(hot=True)
def _list_for(cal, t):
    """Where an event at time t belongs: ``NEAR`` (the heap), a ring list, or B (overflow).

    The block index is found by one division and then checked against the block edges
    t_b + k w computed exactly as t_near is, so that an event filed in block k is never before
    t_near once k is the current block (a rounding there would pop events out of order). NaN
    goes to the heap, where the event loop reports it.
    """
    if not t >= cal.span[S_NEAR]:
        return NEAR
    B = cal.ring.shape[0] - 1
    current = cal.tally[Q_BLOCK]
    base = cal.span[S_BASE]
    width = cal.span[S_WIDTH]
    q = (t - base) / width
    if not q < current + B + 1.0:  # beyond the ring, or inf
        return B
    k = int(q)
    if base + k * width > t:
        k -= 1
    elif base + (k + 1) * width <= t:
        k += 1
    if k <= current:  # t >= t_near, so only by a rounding of q
        k = current + 1
    if k > current + B:
        return B
    return k % B


@njit
def _unfile_to_heap(cal, i):
    """A filed event that moved before t_near (rare: a call, to keep the loop's code small)."""
    _unfile(cal, i)
    _to_heap(cal, i)


@njit
def _rekey(cal, i):
    """A heap event that stays in the heap (rare: a call, to keep the loop's code small)."""
    pos = cal.heap_pos[i]
    cal.heap_key[pos] = cal.time[i]
    _restore(cal, pos)


@njit(hot=True)
def update(cal, i):
    """Restore the calendar after ``cal.time[i]`` changed."""
    new = _list_for(cal, cal.time[i])
    old = cal.filed[i, F_LIST]
    if old == NEAR:
        if new == NEAR:
            _rekey(cal, i)
        else:
            _from_heap(cal, i)
            _file(cal, i, new)
    elif new != old:
        if new == NEAR:
            _unfile_to_heap(cal, i)
        else:
            _unfile(cal, i)
            _file(cal, i, new)


@njit
def _refile_overflow(cal):
    """File the overflow list's events into the ring blocks (or the heap) they now fall in."""
    B = cal.ring.shape[0] - 1
    i = cal.ring[B]
    while i >= 0:
        nxt = cal.filed[i, F_NEXT]
        new = _list_for(cal, cal.time[i])
        if new != B:
            _unfile(cal, i)
            if new == NEAR:
                _to_heap(cal, i)
            else:
                _file(cal, i, new)
        i = nxt
    cal.tally[Q_REFILE] = cal.tally[Q_BLOCK] + B


@njit
def _rebase(cal):
    """The ring is empty and the heap holds nothing before t_near: every remaining event is in
    the overflow list. Start the blocks again at its earliest event (or, if none is finite,
    move them all into the heap: the loop then sees inf, no event).
    """
    B = cal.ring.shape[0] - 1
    soonest = np.inf
    i = cal.ring[B]
    while i >= 0:
        soonest = min(soonest, cal.time[i])
        i = cal.filed[i, F_NEXT]
    if soonest == np.inf:
        i = cal.ring[B]
        while i >= 0:
            nxt = cal.filed[i, F_NEXT]
            _unfile(cal, i)
            _to_heap(cal, i)
            i = nxt
        return
    cal.span[S_BASE] = soonest
    cal.tally[Q_BLOCK] = 0
    cal.span[S_NEAR] = soonest + cal.span[S_WIDTH]
    _refile_overflow(cal)


@njit
def _next_block(cal):
    """Make the next block current: its list moves into the heap."""
    B = cal.ring.shape[0] - 1
    current = cal.tally[Q_BLOCK] + 1
    cal.tally[Q_BLOCK] = current
    cal.span[S_NEAR] = cal.span[S_BASE] + (current + 1) * cal.span[S_WIDTH]
    b = current % B
    i = cal.ring[b]
    cal.ring[b] = -1
    while i >= 0:
        nxt = cal.filed[i, F_NEXT]
        cal.tally[Q_RING] -= 1
        _to_heap(cal, i)
        i = nxt
    if current >= cal.tally[Q_REFILE]:
        _refile_overflow(cal)


@njit(hot=True)
def settle(cal):
    """Make ``heap[0]`` the earliest event of all (call before reading it).

    The heap's top is the earliest event when it lies before t_near (every filed event is at or
    after t_near) or when nothing is filed; a NaN top is left for the loop to report.
    """
    while True:
        if cal.tally[Q_RING] + cal.tally[Q_OVER] == 0:
            return
        if cal.tally[Q_HEAP] > 0 and not cal.heap_key[0] >= cal.span[S_NEAR]:
            return
        if cal.tally[Q_RING] == 0:
            _rebase(cal)
        else:
            _next_block(cal)


@njit
def _select(a, n, k):
    """The k-th smallest (0-based) of a[:n], partly reordering a[:n] in place (Hoare's
    selection, median-of-three pivots). Written here because the kernels run without numba's
    runtime, and numpy's sort and partition allocate.
    """
    lo = 0
    hi = n - 1
    while lo < hi:
        mid = (lo + hi) // 2
        x, y, z = a[lo], a[mid], a[hi]
        pivot = max(min(x, y), min(max(x, y), z))
        i = lo
        j = hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while a[j] > pivot:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return a[k]
    return a[k]


@njit
def build(cal, t):
    """File every slot from time ``t`` (after every particle has been predicted): the block
    width so that the first block holds ``EVENTS_PER_BLOCK`` events, the events before its end
    in the heap (heapified), the others in their blocks.
    """
    N = cal.heap.shape[0]
    cal.ring[:] = -1
    for q in range(Q_SIZE):
        cal.tally[q] = 0
    # the k-th soonest event, sorted in heap_key (scratch here: it is written again below)
    ahead = cal.heap_key
    n_finite = 0
    for i in range(N):
        if cal.time[i] < np.inf:
            ahead[n_finite] = cal.time[i] - t
            n_finite += 1
    width = 0.0
    if n_finite > 0:
        width = _select(ahead, n_finite, min(EVENTS_PER_BLOCK, n_finite) - 1)
        if not width > 0.0:  # many events at t itself: the first later one, if any
            width = np.inf
            for m in range(n_finite):
                if ahead[m] > 0.0:
                    width = min(width, ahead[m])
    if not width > 0.0 or width == np.inf:
        width = 1.0
    cal.span[S_BASE] = t
    cal.span[S_WIDTH] = width
    cal.span[S_NEAR] = t + width
    cal.tally[Q_REFILE] = cal.ring.shape[0] - 1
    n_heap = 0
    for i in range(N):
        if not cal.time[i] >= cal.span[S_NEAR]:
            _place(cal, n_heap, i, cal.time[i])
            cal.filed[i, F_LIST] = NEAR
            n_heap += 1
    cal.tally[Q_HEAP] = n_heap
    # filed from the last slot down, so that each list runs in slot order and events at equal
    # times reach the heap's top lowest slot first, as they do when placed there directly
    for i in range(N - 1, -1, -1):
        if cal.time[i] >= cal.span[S_NEAR]:
            _file(cal, i, _list_for(cal, cal.time[i]))
    for k in range((n_heap - 2) // ARITY, -1, -1):
        sift_down(cal, k)


@njit
def audit(cal):
    """Check the lists of a calendar whose arrays are in range (``io.validate`` checks that
    first): ``(0, -1)`` when every list runs from its head with matching back links, each
    filed event sits in the list of its block (at or after t_near) and the counts match;
    otherwise ``(code, particle or list)``: 1 a broken link or a particle in the wrong list,
    2 a list that loops, 3 the counts do not match, 4 an event filed before t_near or outside
    its block's list.
    """
    N = cal.heap.shape[0]
    B = cal.ring.shape[0] - 1
    in_ring = 0
    in_overflow = 0
    for b in range(B + 1):
        i = cal.ring[b]
        prev = -1
        steps = 0
        while i >= 0:
            if cal.filed[i, F_LIST] != b or cal.filed[i, F_PREV] != prev:
                return 1, i
            steps += 1
            if steps > N:
                return 2, b
            t = cal.time[i]
            if not t >= cal.span[S_NEAR]:
                return 4, i
            if b < B and _list_for(cal, t) != b:
                return 4, i
            prev = i
            i = cal.filed[i, F_NEXT]
        if b < B:
            in_ring += steps
        else:
            in_overflow += steps
    if (in_ring != cal.tally[Q_RING] or in_overflow != cal.tally[Q_OVER]
            or in_ring + in_overflow + cal.tally[Q_HEAP] != N):
        return 3, -1
    return 0, -1
