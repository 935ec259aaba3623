"""Event calendar: a binary min-heap over particle slots, keyed by ``Calendar.time``.

Each particle owns exactly one entry, updated in place when its event is re-predicted, so the
heap never holds stale copies; an event whose partner has collided since is recognised by the
partner's collision counter when it reaches the top (see :mod:`granflow._core.loop`). Written on
plain arrays because typed containers are an order of magnitude slower in numba.
"""
from .options import njit


@njit
def _swap(cal, a, b):
    ia = cal.heap[a]
    ib = cal.heap[b]
    cal.heap[a] = ib
    cal.heap[b] = ia
    cal.heap_pos[ib] = a
    cal.heap_pos[ia] = b


@njit
def sift_up(cal, pos):
    time = cal.time
    heap = cal.heap
    while pos > 0:
        parent = (pos - 1) >> 1
        if time[heap[pos]] < time[heap[parent]]:
            _swap(cal, pos, parent)
            pos = parent
        else:
            break


@njit
def sift_down(cal, pos):
    time = cal.time
    heap = cal.heap
    n = heap.shape[0]
    while True:
        left = 2 * pos + 1
        if left >= n:
            break
        best = left
        right = left + 1
        if right < n and time[heap[right]] < time[heap[left]]:
            best = right
        if time[heap[best]] < time[heap[pos]]:
            _swap(cal, pos, best)
            pos = best
        else:
            break


@njit
def update(cal, i):
    """Restore the heap order after ``cal.time[i]`` changed."""
    pos = cal.heap_pos[i]
    if pos > 0 and cal.time[i] < cal.time[cal.heap[(pos - 1) >> 1]]:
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
    for k in range(n // 2 - 1, -1, -1):
        sift_down(cal, k)
