"""The event calendar (a heap of near events over a ring of time blocks) against a plain
minimum: random event-loop histories, far jumps, no events at all, ties, and a checkpoint
written before the ring existed."""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from granflow._core import queue
from granflow.engine import Engine
from granflow.io import checkpoint as ckpt
from granflow.io.validate import check_checkpoint
from granflow.state import new_calendar
from tests.unit.test_validate import _lattice_engine


def _pop(cal) -> tuple[int, float]:
    queue.settle(cal)
    return int(cal.heap[0]), float(cal.heap_key[0])


def _audited(cal) -> None:
    assert queue.audit(cal) == (0, -1)


@pytest.mark.parametrize("far_jumps", [False, True])
def test_top_is_the_earliest_event_through_a_random_history(far_jumps: bool) -> None:
    """An event loop's history: the top is popped and re-predicted later (exponential waits,
    sometimes inf or 10^3 mean intervals ahead, beyond the ring), and so is a random partner;
    every top is the minimum of all event times, and the lists stay consistent."""
    rng = np.random.default_rng(7)
    N = 500
    cal = new_calendar(N)
    cal.time[:] = rng.exponential(1.0, N)
    queue.build(cal, 0.0)
    _audited(cal)
    now = 0.0
    rebased = 0
    for step in range(20000):
        i, t = _pop(cal)
        assert t == cal.time.min()
        assert t >= now
        now = t
        for k in (i, int(rng.integers(N))):
            u = rng.random()
            if u < 0.02:
                cal.time[k] = np.inf
            elif far_jumps and u < 0.05:
                cal.time[k] = now + rng.exponential(1e3)
            elif u < 0.08:
                cal.time[k] = now + 1e-6 * rng.random()  # inside the current block
            else:
                cal.time[k] = now + rng.exponential(1.0)
            queue.update(cal, k)
        if step % 997 == 0:
            _audited(cal)
        rebased += cal.tally[queue.Q_BLOCK] == 0
    _audited(cal)
    assert cal.tally[queue.Q_OVER] > 0  # the overflow list was used
    if far_jumps:
        assert rebased > 0  # and the blocks started again at a far event


def test_all_events_at_inf_reach_the_top() -> None:
    cal = new_calendar(40)
    cal.time[:] = np.inf
    queue.build(cal, 3.0)
    assert _pop(cal)[1] == np.inf
    cal.time[5] = 4.0
    queue.update(cal, 5)
    assert _pop(cal) == (5, 4.0)
    _audited(cal)


@pytest.mark.parametrize("N", [2, 300])
def test_equal_times_pop_the_lowest_slot_first(N: int) -> None:
    """Two events at the same time, the earliest of all (the two sides of one contact): the
    lower slot reaches the top first, as it does in a heap of all events (the engine's tests of
    one head-on pair rely on it). With N = 2 both are filed in a block (the first block ends at
    the second soonest event) and reach the heap through its list; with N = 300 they are placed
    in the heap directly."""
    cal = new_calendar(N)
    cal.time[:] = 5.0 + np.arange(N)
    cal.time[[N // 3, N - 1]] = 2.0
    queue.build(cal, 0.0)
    assert (cal.filed[N // 3, 2] == queue.NEAR) == (N > 2)
    assert _pop(cal) == (N // 3, 2.0)


def test_width_holds_the_planned_number_of_events() -> None:
    """The first block ends at the EVENTS_PER_BLOCK-th soonest event (the selection against
    numpy's sort)."""
    rng = np.random.default_rng(2)
    N = 5000
    cal = new_calendar(N)
    cal.time[:] = 10.0 + rng.exponential(1.0, N)
    queue.build(cal, 10.0)
    expect = np.sort(cal.time - 10.0)[queue.EVENTS_PER_BLOCK - 1]
    assert cal.span[queue.S_WIDTH] == expect
    assert cal.tally[queue.Q_HEAP] == queue.EVENTS_PER_BLOCK - 1
    _audited(cal)


def _drop_ring(path: Path) -> None:
    with h5py.File(path, "r+") as f:
        for name in ("filed", "ring", "tally", "span"):
            del f[f"calendar/{name}"]


def test_checkpoint_from_before_the_ring_resumes(tmp_path: Path) -> None:
    """A checkpoint without the ring's arrays (as written before them) loads, is filed from its
    event times, and continues with the same collisions as the run that wrote it."""
    eng = _lattice_engine()
    eng.advance(2.0)
    path = tmp_path / "old.h5"
    ckpt.save(path, eng, {"series": {}, "phase": "production"})
    _drop_ring(path)
    tuples, _ = check_checkpoint(path)
    cal = tuples["calendar"]
    _audited(cal)
    again = Engine(tuples["particles"], tuples["box"], eng.law, cells=tuples["cells"],
                   calendar=cal, control=tuples["control"], neighbours=tuples["neighbours"])
    n0 = eng.collisions
    eng.advance(4.0)
    again.advance(4.0)
    assert again.collisions == eng.collisions > n0 + 50
    assert np.array_equal(again.p.v, eng.p.v)
