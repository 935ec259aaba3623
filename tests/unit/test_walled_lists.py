"""Neighbour lists between walls of hemispheres: the same dynamics as the cell search."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow._core import codes
from granflow._core.neighbours import exit_bound
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine
from granflow.errors import ConfigError
from granflow.state import new_particles
from tests.conftest import make_law
from tests.helpers import momentum_and_wall_impulse

SIGMA = 1.0


def _shear_cell(skin, n=150, phi=0.30, e0=0.9, mu=0.3, ux=1.0, seed=3, gravity=0.0):
    """n spheres between two square-lattice walls of 4 × 4 hemispheres moving at ∓ux along x.

    The hemispheres are 1.5 σ apart, so a sphere can also reach the flat plate between them.
    """
    rng = np.random.default_rng(seed)
    side = 6.0
    H = n * math.pi / (6 * phi * side * side) + 2 * SIGMA
    L = np.array([side, side, H])
    inner = random_positions(n, np.array([side, side, H - 2.05 * SIGMA]), SIGMA, rng)
    inner[:, 2] += 1.025 * SIGMA
    v = maxwellian_velocities(n, 1.0, rng)
    v[:, 0] += 2.0 * ux * (inner[:, 2] / H - 0.5)
    g = 1.5 * (np.arange(4) + 0.5)
    xy = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    nw = len(xy)
    r = np.zeros((n + 2 * nw, 3))
    r[:n] = inner
    r[n:n + nw, :2] = xy
    r[n + nw:, :2] = xy + 0.25
    r[n + nw:, 2] = H
    vel = np.zeros_like(r)
    vel[:n] = v
    vel[n:n + nw, 0] = -ux
    vel[n + nw:, 0] = ux
    omega = np.zeros_like(r)
    omega[:n] = rng.normal(size=(n, 3))
    p = new_particles(r, vel, omega, np.r_[np.ones(n), np.zeros(2 * nw)])
    box = make_box(L, gravity=gravity, walls={"first": (n, n + nw, n + 2 * nw), "z": (0.0, H),
                             "ux": (-ux, ux)})
    law = make_law(sigma=SIGMA, e0=e0, restitution=int(e0 < 1), V0=0.5, alpha=0.2, mu=mu,
                   beta0=0.4)
    return Engine(p, box, law, buffer_capacity=64, skin=skin)


def _sequence(eng, n):
    """(time, i, j, kind) of the next n collisions."""
    seq = []

    def grab(buf, k):
        for a in range(k):
            i, j = int(buf.i[a]), int(buf.j[a])
            seq.append((float(buf.time[a]), min(i, j), max(i, j), int(buf.kind[a])))

    eng.advance(np.inf, max_collisions=n, on_events=grab)
    return seq


def test_lists_between_moving_walls_give_the_cell_search_sequence():
    """Rough, velocity-dependent e, walls sliding at ∓1: the first 1000 collisions with lists are
    the cell search's, pair for pair (hemisphere and plate contacts included), times to 1e-9
    (relative). Round-off alone separates the two later (their time difference grows from 4e-14
    by about ×10 per 300 collisions), so 1000 is well inside the identical stretch."""
    cells = _shear_cell(None)
    lists = _shear_cell(0.3)
    assert not cells.nb.enabled and lists.nb.enabled
    a = _sequence(cells, 1000)
    b = _sequence(lists, 1000)
    for k, (x, y) in enumerate(zip(a, b, strict=True)):
        assert x[1:] == y[1:], f"collision {k}: cells {x}, lists {y}"
        assert x[0] == pytest.approx(y[0], rel=1e-9), f"collision {k}"
    n_mobile = 150
    hemisphere = sum(1 for s in a if s[2] >= n_mobile and s[3] != codes.EVENT_PLATE)
    plate = sum(1 for s in a if s[3] == codes.EVENT_PLATE)
    assert hemisphere > 50 and plate > 3, (hemisphere, plate)
    assert lists.counters()["cell_crossings"] > 0  # list rebuilds, hemispheres' among them


def test_elastic_spheres_between_walls_at_rest_conserve_energy_with_lists():
    """Elastic smooth spheres between walls at rest, 2e4 collisions on lists: no overlap, none
    through a plate, kinetic energy conserved to 1e-10, and the hemispheres' list rebuilds
    (they do not move: none) leave the wall slots where they were."""
    eng = _shear_cell(0.3, n=200, phi=0.3, e0=1.0, mu=0.0, ux=0.0, seed=8)
    wall_r = eng.p.r[200:].copy()
    E0 = eng.kinetic_energy()
    eng.advance(np.inf, max_collisions=20000)
    eng.stream_all()
    z = eng.positions()[:200, 2]
    H = eng.box.L[2]
    assert z.min() >= 0.5 * SIGMA * (1 - 1e-9) and z.max() <= H - 0.5 * SIGMA * (1 - 1e-9)
    assert abs(eng.kinetic_energy() - E0) / E0 < 1e-10
    assert np.array_equal(eng.p.r[200:], wall_r)
    assert eng.counters()["wall_collisions"] > 500


def test_wall_impulses_balance_the_momentum_with_lists():
    """Walls sliding at ∓1 on lists: the particles' momentum changes by exactly minus the
    impulses recorded on the walls (each wall collision recorded once, whichever of the pair
    scheduled it), and the sliding hemispheres rebuild their lists as they move."""
    n = 150
    eng = _shear_cell(0.3, n=n)
    dP, J, _ = momentum_and_wall_impulse(eng, n, max_collisions=5000)
    assert dP == pytest.approx(-J, rel=1e-9, abs=1e-9 * np.abs(J).max())
    assert np.abs(J).max() > 1.0
    # the top wall moved several list radii: its slots were rebuilt and refiled along x
    assert eng.time * 1.0 > 10 * eng.nb.exit_radius


def test_lists_refuse_a_loaded_wall():
    """A loaded top wall changes its hemispheres' velocity at every load update: refused."""
    p = new_particles(np.array([[0.5, 0.5, 0.5], [0.5, 0.5, 0.0]]), np.zeros((2, 3)),
                      np.zeros((2, 3)), np.array([1.0, 0.0]))
    box = make_box(np.array([3.0, 3.0, 3.0]), load=(1.0, 10.0, 0.01),
                   walls={"first": (1, 2, 2), "z": (0.0, 3.0), "ux": (0.0, 0.0)})
    with pytest.raises(ConfigError, match="loaded wall"):
        Engine(p, box, make_law(sigma=0.1), skin=0.04)


def test_lists_refuse_gravity_in_a_periodic_box():
    """A periodic box's lists assume free flight: under gravity they are refused."""
    p = new_particles(np.array([[0.5, 0.5, 0.5], [1.5, 1.5, 1.5]]), np.zeros((2, 3)),
                      np.zeros((2, 3)), np.ones(2))
    with pytest.raises(ConfigError, match="under gravity = -9.81 m/s² need walls"):
        Engine(p, make_box(np.array([3.0, 3.0, 3.0]), gravity=-9.81), make_law(sigma=0.1),
               skin=0.04)


def test_lists_under_gravity_give_the_cell_search_sequence():
    """As above with g = 2 (σ = 1, velocities ~1): a particle and a hemisphere meet at a
    quartic's root on both paths; the first 1000 collisions agree pair for pair."""
    cells = _shear_cell(None, gravity=-2.0, seed=4)
    lists = _shear_cell(0.3, gravity=-2.0, seed=4)
    a = _sequence(cells, 1000)
    b = _sequence(lists, 1000)
    for k, (x, y) in enumerate(zip(a, b, strict=True)):
        assert x[1:] == y[1:], f"collision {k}: cells {x}, lists {y}"
        assert x[0] == pytest.approx(y[0], rel=1e-9), f"collision {k}"
    assert sum(1 for s in a if s[2] >= 150) > 50


def test_energy_under_gravity_is_conserved_with_lists():
    """Elastic smooth spheres under g = 2 between walls at rest on lists, 2e4 collisions:
    kinetic + potential energy conserved to 1e-10, none through a plate."""
    eng = _shear_cell(0.3, n=200, phi=0.3, e0=1.0, mu=0.0, ux=0.0, seed=9, gravity=-2.0)

    def energy():
        eng.stream_all()
        return eng.kinetic_energy() + eng.potential_energy()

    E0 = energy()
    eng.advance(np.inf, max_collisions=20000)
    assert abs(energy() - E0) / E0 < 1e-10
    z = eng.positions()[:200, 2]
    assert z.min() >= 0.5 * SIGMA * (1 - 1e-9)
    assert z.max() <= eng.box.L[2] - 0.5 * SIGMA * (1 - 1e-9)
    assert eng.counters()["cell_crossings"] > 1000  # list rebuilds


def test_exit_bound_is_exact_from_rest_and_never_late():
    """From rest at the centre the bound is the fall time √(2R/g); for 2000 random starts inside
    the sphere the true path (sampled on 400 points up to the bound) stays inside until then."""
    assert exit_bound(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -9.81, 0.2) == pytest.approx(
        math.sqrt(2 * 0.2 / 9.81), rel=1e-15)
    assert exit_bound(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2) == math.inf
    rng = np.random.default_rng(11)
    s = np.linspace(0.0, 1.0, 400)
    for _ in range(2000):
        d = rng.uniform(-0.1, 0.1, 3)
        v = rng.normal(0.0, rng.choice([0.01, 1.0]), 3)
        az = -rng.uniform(0.0, 20.0)
        tb = exit_bound(*d, *v, az, 0.2)
        t = tb * s
        path = d[None, :] + v[None, :] * t[:, None]
        path[:, 2] += 0.5 * az * t * t
        assert np.all(np.linalg.norm(path, axis=1) <= 0.2 * (1 + 1e-12))
