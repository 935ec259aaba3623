"""Tier 2: the fast event calendar and cell-list predictor against brute-force references."""
import math

import numpy as np
import pytest

from granflow._core import queue as core_queue
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine
from granflow.state import new_calendar, new_particles
from tests.conftest import make_law
from tests.reference import ListQueue, ReferenceEDMD


def _sequence(engine, n):
    seq = []

    def grab(buf, k):
        for a in range(k):
            i, j = int(engine.ids[buf.i[a]]), int(engine.ids[buf.j[a]])
            seq.append((float(buf.time[a]), min(i, j), max(i, j)))

    engine.advance(np.inf, max_collisions=n, on_events=grab)
    return seq


def assert_same_sequence(engine, ref, n):
    """The engine's next ``n`` collisions are the reference's: the same pairs in the same order,
    times within 1e-9 (relative); returns the engine's (time, i, j) sequence."""
    fast = _sequence(engine, n)
    slow = [ref.step() for _ in range(n)]
    for k, (a, b) in enumerate(zip(fast, slow, strict=True)):
        assert a[1:] == (min(b[1:]), max(b[1:])), f"collision {k}: fast {a} vs reference {b}"
        assert a[0] == pytest.approx(b[0], rel=1e-9, abs=1e-12), f"collision {k}"
    return fast


CASES = {
    "periodic-elastic": dict(phi=0.25, e0=1.0, velocity_dependent=False, mu=0.0, beta0=-1.0,
                             shear_rate=0.0),
    "periodic-elastic-lists": dict(phi=0.35, e0=1.0, velocity_dependent=False, mu=0.0,
                                   beta0=-1.0, shear_rate=0.0, skin=0.3),
    "periodic-rough-lists": dict(phi=0.3, e0=0.7, velocity_dependent=True, mu=0.41, beta0=0.4,
                                 shear_rate=0.0, skin=0.15),
    "periodic-rough": dict(phi=0.3, e0=0.8, velocity_dependent=False, mu=0.3, beta0=0.4,
                           shear_rate=0.0),
    "lees-edwards-e(vn)": dict(phi=0.25, e0=0.9, velocity_dependent=True, mu=0.0, beta0=-1.0,
                               shear_rate=0.8),
    "lees-edwards-rough": dict(phi=0.2, e0=0.93, velocity_dependent=True, mu=0.123, beta0=0.4,
                               shear_rate=1.5),
    # grids that slide with the flow: one z layer per slab (every layer sheared on both sides),
    # and slabs of two layers in a box of 6 layers (4 slab faces, x grids moving both ways)
    "lees-edwards-sliding-1": dict(phi=0.25, e0=0.9, velocity_dependent=True, mu=0.0,
                                   beta0=-1.0, shear_rate=2.0, layers_per_slab=1, slabs=4),
    "lees-edwards-sliding-2": dict(phi=0.2, e0=0.93, velocity_dependent=True, mu=0.123,
                                   beta0=0.4, shear_rate=1.5, layers_per_slab=2, slabs=3,
                                   aspect=(1.0, 1.0, 1.25)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_same_collision_sequence_as_brute_force(name):
    """The first 400 collisions of N = 60 spheres: same pairs in the same order, times to 1e-9
    (relative), final velocities to 1e-8, with all-pairs all-images brute force and a sorted list
    in place of cells (or neighbour lists) and the heap."""
    c = CASES[name]
    rng = np.random.default_rng(2024)
    N, sigma = 60, 1.0
    side = (N * math.pi / (6 * c["phi"])) ** (1 / 3)
    L = side * np.array(c.get("aspect", (1.0, 1.1, 0.95)))
    r = random_positions(N, L, sigma, rng)
    v = maxwellian_velocities(N, 1.0, rng)
    if c["shear_rate"]:
        v[:, 0] += c["shear_rate"] * (r[:, 2] - L[2] / 2)
    w = rng.normal(size=(N, 3)) if c["mu"] else np.zeros((N, 3))
    ref = ReferenceEDMD(r, v, w, L, sigma, e0=c["e0"], V0=0.5, alpha=0.2,
                        velocity_dependent=c["velocity_dependent"], mu=c["mu"], beta0=c["beta0"],
                        shear_rate=c["shear_rate"])
    law = make_law(sigma=sigma, e0=c["e0"], restitution=int(c["velocity_dependent"]), V0=0.5,
                   alpha=0.2, mu=c["mu"], beta0=c["beta0"])
    eng = Engine(new_particles(r, v, w, np.ones(N)),
                 make_box(L, c["shear_rate"], c["shear_rate"] > 0), law, buffer_capacity=64,
                 skin=c.get("skin"), layers_per_slab=c.get("layers_per_slab", 0))
    assert eng.cells.slabs == c.get("slabs", 1)
    n = 400
    assert_same_sequence(eng, ref, n)
    eng.stream_all(ref.t)
    assert np.allclose(eng.p.v, ref.v, atol=1e-8)
    assert np.allclose(eng.p.omega, ref.w, atol=1e-8)


def test_heap_agrees_with_list_queue():
    """Random key updates: the calendar's top is always the list queue's minimum."""
    rng = np.random.default_rng(1)
    N = 257
    cal = new_calendar(N)
    cal.time[:] = rng.random(N)
    core_queue.build(cal, 0.0)
    ref = ListQueue(cal.time.copy())
    for _ in range(5000):
        i = int(rng.integers(N))
        key = np.inf if rng.random() < 0.05 else float(rng.random())
        cal.time[i] = key
        core_queue.update(cal, i)
        ref.update(i, key)
        core_queue.settle(cal)
        top = cal.heap[0]
        assert cal.time[top] == ref.keys[ref.argmin()]
        n = cal.tally[core_queue.Q_HEAP]
        assert np.all(cal.heap_pos[cal.heap[:n]] == np.arange(n))
        assert core_queue.audit(cal) == (0, -1)


@pytest.mark.parametrize("skin", [None, 0.3])
def test_renumbering_slots_leaves_the_dynamics_unchanged(skin):
    """Slots renumbered in cell order every half collision per particle: the same trajectory,
    particle by particle, as without renumbering (to 1e-12)."""
    rng = np.random.default_rng(8)
    N, phi = 500, 0.35
    side = (N * math.pi / (6 * phi)) ** (1 / 3)
    L = np.array([side] * 3)
    from granflow.builders.initial import fcc_positions

    r = fcc_positions(N, L, 1.0, rng)
    v = maxwellian_velocities(N, 1.0, rng)
    runs = []
    for every in (0.0, 0.5):
        eng = Engine(new_particles(r, v, np.zeros((N, 3)), np.ones(N)), make_box(L),
                     make_law(e0=0.95), skin=skin)
        eng.reorder_every = every
        for _ in range(60):
            eng.advance(eng.time + 0.05)
        eng.stream_all()
        runs.append((eng.in_id_order(eng.p.r), eng.in_id_order(eng.p.v), eng.collisions,
                     not np.array_equal(eng.ids, np.arange(N))))
    (ra, va, ca, moved_a), (rb, vb, cb, moved_b) = runs
    assert not moved_a and moved_b  # the second run really renumbered
    assert ca == cb
    assert np.allclose(ra, rb, rtol=0, atol=1e-12) and np.allclose(va, vb, rtol=0, atol=1e-12)
