"""Tier 2: the neighbour-list prediction against a brute-force search over every pair.

The list search stops at the list exit (its horizon) and skips the periodic images for
particles away from the box faces; both shortcuts must leave every particle's event exactly
what an all-pairs search with the nearest image finds.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow._core import codes
from granflow._core.neighbours import _in_interior
from granflow.box import make_box
from granflow.builders.initial import fcc_positions, maxwellian_velocities
from granflow.engine import Engine
from granflow.state import new_particles
from tests.conftest import make_law


def _dense_box(n=500, phi=0.45, seed=5):
    """n = 4 k³ spheres from an fcc lattice (melted by the collisions the tests run first)."""
    rng = np.random.default_rng(seed)
    side = (n * math.pi / (6 * phi)) ** (1 / 3)
    L = np.full(3, side)
    r = fcc_positions(n, L, 1.0, rng)
    p = new_particles(r, maxwellian_velocities(n, 1.0, rng), np.zeros((n, 3)), np.ones(n))
    return Engine(p, make_box(L), make_law(sigma=1.0, e0=1.0, restitution=0), skin=0.4)


def _contact_times(r, v, L):
    """(N, N) first contact times of every pair, nearest image (σ = 1); inf if none."""
    d = r[None, :, :] - r[:, None, :]
    d -= L * np.round(d / L)
    w = v[None, :, :] - v[:, None, :]
    b = np.einsum("ijk,ijk->ij", d, w)
    E = np.einsum("ijk,ijk->ij", d, d) - 1.0
    a = np.einsum("ijk,ijk->ij", w, w)
    disc = b * b - a * E
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where((b < 0) & (disc > 0), E / (-b + np.sqrt(np.maximum(disc, 0))), np.inf)
    np.fill_diagonal(t, np.inf)
    return t


@pytest.mark.parametrize("collisions", [0, 5000])
def test_every_event_is_a_true_contact_or_the_list_exit_and_none_is_missed(collisions):
    """Each particle's event is its list exit or a true contact (the all-pairs time with that
    partner), and comes no later than any contact that happens while both particles are still
    inside their bounding spheres: those pairs must be in the lists, whatever the horizon cut
    and the skipped images did. (A pair that touches only after one of them has left its
    sphere may be missing; that one rebuilds first.)
    """
    eng = _dense_box()
    eng.advance(np.inf, max_collisions=collisions)
    eng.repredict()  # every event predicted now, from the current positions
    t0 = eng.time
    hot = eng.p.hot
    r = hot[:, 0:3] + hot[:, 3:6] * (t0 - hot[:, 6:7])
    v = hot[:, 3:6]
    t_pair = _contact_times(r, v, eng.box.L)
    # the list exit: |r + v τ - centre| = δ/2
    c = r - eng.nb.centre
    a = (v * v).sum(1)
    bc = (c * v).sum(1)
    cc = (c * c).sum(1) - eng.nb.exit_radius ** 2
    t_exit = (-bc + np.sqrt(bc * bc - a * cc)) / a
    cal = eng.cal
    dt = cal.time - t0
    pair = cal.kind == codes.EVENT_PAIR
    rebuild = cal.kind == codes.EVENT_REBUILD
    assert (rebuild | pair).all()
    assert pair.sum() > 50 and rebuild.sum() > 50  # both kinds are exercised
    rows = np.flatnonzero(pair)
    np.testing.assert_allclose(dt[pair], t_pair[rows, cal.partner[pair]], rtol=1e-9)
    assert (dt[pair] <= t_exit[pair] * (1 + 1e-12)).all()
    np.testing.assert_allclose(dt[rebuild], t_exit[rebuild], rtol=1e-9)
    both_inside = t_pair < np.minimum(t_exit[:, None], t_exit[None, :])
    t_safe = np.where(both_inside, t_pair, np.inf).min(axis=1)
    assert np.isfinite(t_safe).sum() > 50
    assert (dt <= t_safe * (1 + 1e-12)).all()


def test_interior_particles_have_every_member_on_the_direct_side():
    eng = _dense_box()
    eng.advance(np.inf, max_collisions=5000)
    hot = eng.p.hot
    r = hot[:, 0:3] + hot[:, 3:6] * (eng.time - hot[:, 6:7])
    L = eng.box.L
    inside = np.array([_in_interior(eng.box, eng.nb, i) for i in range(eng.N)])
    assert 0 < inside.sum() < eng.N  # a box of 500 has both kinds
    for i in np.flatnonzero(inside):
        members = eng.nb.list[i, :eng.nb.count[i]]
        d = r[members] - r[i]
        np.testing.assert_array_equal(d, d - L * np.round(d / L))
    # the test is not empty: particles near a face do have members across it
    across = 0
    for i in np.flatnonzero(~inside):
        members = eng.nb.list[i, :eng.nb.count[i]]
        d = r[members] - r[i]
        across += int((np.abs(d) > L / 2).any(axis=1).sum())
    assert across > 0
