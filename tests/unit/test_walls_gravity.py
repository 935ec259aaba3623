"""Walls of hemispheres and gravity: analytic one- and two-body cases."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granflow._core import codes
from granflow._core.cells import crossing_time
from granflow._core.roots import first_passage, plate_contact
from granflow.box import make_box
from granflow.engine import Engine
from granflow.state import new_particles
from tests.conftest import make_law
from tests.helpers import momentum_and_wall_impulse

L = np.array([1.0, 1.0, 1.0])


def walled(r_mobile, v_mobile, wall_xy_bottom, wall_xy_top, z=(0.0, 1.0), ux=(0.0, 0.0),
           gravity=0.0, law=None, omega=None, load=None, L=L):
    """An engine with the given mobile particles and two walls of hemispheres."""
    r_mobile = np.atleast_2d(np.asarray(r_mobile, float))
    v_mobile = np.atleast_2d(np.asarray(v_mobile, float))
    n = len(r_mobile)
    nb, nt = len(wall_xy_bottom), len(wall_xy_top)
    r = np.zeros((n + nb + nt, 3))
    v = np.zeros_like(r)
    r[:n] = r_mobile
    v[:n] = v_mobile
    r[n:n + nb, :2] = wall_xy_bottom
    r[n:n + nb, 2] = z[0]
    r[n + nb:, :2] = wall_xy_top
    r[n + nb:, 2] = z[1]
    v[n:n + nb, 0] = ux[0]
    v[n + nb:, 0] = ux[1]
    inv_mass = np.r_[np.ones(n), np.zeros(nb + nt)]
    om = np.zeros_like(r) if omega is None else np.r_[np.asarray(omega, float),
                                                     np.zeros((nb + nt, 3))]
    p = new_particles(r, v, om, inv_mass)
    box = make_box(L, gravity=gravity, load=load,
                   walls={"first": (n, n + nb, n + nb + nt), "z": z, "ux": ux})
    return Engine(p, box, law if law is not None else make_law(sigma=0.1), buffer_capacity=256)


def collect(eng, t_stop, max_collisions=None):
    rec = []

    def grab(buf, n):
        for k in range(n):
            rec.append(dict(t=buf.time[k], i=buf.i[k], j=buf.j[k], kind=buf.kind[k],
                            J=buf.impulse[k].copy(), normal=buf.normal[k].copy()))

    eng.advance(t_stop, max_collisions, on_events=grab)
    return rec


def test_drop_on_fixed_hemisphere_analytic_time_and_bounce():
    """A sphere released at rest above a fixed hemisphere hits it at t = √(2h/g) with speed
    g t, and (e = 1, head-on) leaves with the reversed velocity."""
    g = 9.81
    sigma = 0.1
    h = 0.3  # free-fall height of the centre until contact
    z0 = 0.2 + sigma + h
    eng = walled([[0.5, 0.5, z0]], [[0, 0, 0]], [[0.5, 0.5]], [[0.1, 0.1]], z=(0.2, 0.95),
                 gravity=-g, law=make_law(sigma=sigma))
    rec = collect(eng, 1.0, max_collisions=1)
    assert len(rec) == 1 and rec[0]["j"] == 1 and rec[0]["kind"] == codes.EVENT_PAIR
    t_hit = math.sqrt(2 * h / g)
    assert rec[0]["t"] == pytest.approx(t_hit, rel=1e-12)
    assert eng.p.v[0] == pytest.approx([0, 0, g * t_hit], rel=1e-12, abs=1e-12)
    # the impulse on the wall is 2 m v downward; the wall does not move
    assert rec[0]["J"] == pytest.approx([0, 0, -2 * g * t_hit], rel=1e-12, abs=1e-12)
    assert np.all(eng.p.v[1] == 0)
    # it rises back to its release height, where it turns: the next contact is after 2 t_hit
    rec = collect(eng, 10.0, max_collisions=1)
    assert rec[0]["t"] == pytest.approx(3 * t_hit, rel=1e-9)


def test_drop_on_plate_between_hemispheres():
    """Far from any hemisphere a falling sphere lands on the flat plate at the analytic time."""
    g = 9.81
    sigma = 0.05
    eng = walled([[0.5, 0.5, 0.4]], [[0, 0, 0]], [[0.05, 0.05]], [[0.1, 0.1]], z=(0.1, 0.95),
                 gravity=-g, law=make_law(sigma=sigma))
    rec = collect(eng, 1.0, max_collisions=1)
    assert rec[0]["kind"] == codes.EVENT_PLATE
    assert rec[0]["t"] == pytest.approx(math.sqrt(2 * (0.4 - 0.1 - sigma / 2) / g), rel=1e-12)
    assert rec[0]["normal"] == pytest.approx([0, 0, -1])
    assert eng.counters()["plate_collisions"] == 1


def test_head_on_moving_hemisphere_reverses_relative_velocity():
    """e = 1: a head-on hit on a hemisphere moving at U reverses v - U exactly."""
    U = 0.7
    sigma = 0.1
    # bottom wall at z = 0.1 moving at +U; particle at the same height approaching along -x
    eng = walled([[0.6, 0.5, 0.1 + 1e-12]], [[-0.3, 0, 0]], [[0.3, 0.5]], [[0.1, 0.1]],
                 z=(0.1, 0.9), ux=(U, 0.0), law=make_law(sigma=sigma))
    # the particle sits on the plate plane, so give it no vertical motion: it meets the wall
    # hemisphere head-on in x (it would graze the plate otherwise)
    rec = collect(eng, 1.0, max_collisions=1)
    assert rec[0]["kind"] == codes.EVENT_PAIR
    assert rec[0]["t"] == pytest.approx((0.6 - 0.3 - sigma) / (0.3 + U), rel=1e-12)
    v_rel_before = -0.3 - U
    assert eng.p.v[0, 0] - U == pytest.approx(-v_rel_before, rel=1e-13)
    assert eng.p.v[1, 0] == U


def test_sliding_contact_on_wall_obeys_coulomb():
    """Oblique hits on a moving rough wall hemisphere: |J_t| ≤ μ |J_n|, with equality on
    the sliding branch (large tangential slip), and the wall is unaffected."""
    mu = 0.3
    law = make_law(sigma=0.1, e0=0.9, mu=mu, beta0=0.4)
    n_slide = 0
    n_hit = 0
    rng = np.random.default_rng(3)
    for _ in range(200):
        U = rng.uniform(-2, 2)
        direction = rng.normal(size=3)
        direction[2] = -abs(direction[2]) - 0.5
        direction /= np.linalg.norm(direction)
        # aimed in the wall's frame at a point near the top of the hemisphere
        target = np.array([0.5, 0.5, 0.5 + 0.08]) + np.r_[rng.uniform(-0.04, 0.04, 2), 0]
        start = target - 0.35 * direction
        v0 = direction * rng.uniform(0.5, 2) + [U, 0, 0]
        eng = walled([start], [v0], [[0.5, 0.5]], [[0.0, 0.0]],
                     z=(0.5, 0.95), ux=(U, 0.0), law=law, omega=[rng.normal(size=3) * 5])
        rec = collect(eng, 2.0, max_collisions=1)
        if not rec or rec[0]["kind"] != codes.EVENT_PAIR:
            continue
        n_hit += 1
        J = rec[0]["J"]
        k = rec[0]["normal"]
        Jn = abs(J @ k)
        Jt = np.linalg.norm(J - (J @ k) * k)
        assert Jt <= mu * Jn * (1 + 1e-12)
        if Jt >= mu * Jn * (1 - 1e-12):
            n_slide += 1
        assert eng.p.v[1] == pytest.approx([U, 0, 0])
        assert np.all(eng.p.omega[1] == 0)
    assert n_hit > 150 and n_slide > 20


def test_grazing_and_receding_parabolic_cases_give_no_event():
    """Gravity, a hemisphere below: a sphere thrown up past it and a sphere passing just
    beside it predict no contact."""
    g = 9.81
    sigma = 0.1
    # receding: just above the hemisphere at contact distance, moving up fast enough to leave
    # the box's cell range before returning? No: it returns. Give it a sideways speed so the
    # return point is far from the hemisphere.
    eng = walled([[0.5, 0.5, 0.3 + sigma + 1e-12]], [[1.0, 0, 1.0]], [[0.5, 0.5]], [[0, 0]],
                 z=(0.3, 0.99), gravity=-g, law=make_law(sigma=sigma))
    rec = collect(eng, 0.15, max_collisions=1)
    assert all(r["j"] != 1 for r in rec)
    # grazing: passes beside the hemisphere at a horizontal distance > σ at its lowest point
    eng = walled([[0.5 + 1.0001 * sigma, 0.5, 0.31]], [[0, 0, 0.0]], [[0.5, 0.5]], [[0, 0]],
                 z=(0.3, 0.99), gravity=-g, law=make_law(sigma=sigma))
    rec = collect(eng, 0.5, max_collisions=1)
    assert all(r["kind"] != codes.EVENT_PAIR for r in rec)


def test_first_passage_and_plate_roots():
    assert first_passage(1.0, 0.0, 2.0, True) == pytest.approx(1.0)
    assert first_passage(0.0, -1.0, -9.81, True) == np.inf  # on the face, moving away
    assert first_passage(0.375, 1.0, -1.0, True) == pytest.approx(0.5)
    assert first_passage(0.5, 1.0, -1.0, True) == np.inf  # turns exactly at the face: grazing
    assert first_passage(0.6, 1.0, -1.0, True) == np.inf  # turns before the face
    assert first_passage(-1.0, 0.0, -2.0, False) == pytest.approx(1.0)
    # a bounce off the plate: the return contact, not t = 0
    assert plate_contact(1e-15, 2.0, -10.0, 0.05, 1e-9) == pytest.approx(0.4, rel=1e-9)
    assert plate_contact(-1e-3, -1.0, 0.0, 0.05, 1e-9) == -1.0


def test_parabolic_cell_crossing():
    """A particle thrown up inside a tall cell turns and leaves through the bottom face."""
    g = 9.81
    eng = walled([[0.5, 0.5, 0.5]], [[0, 0, 1.0]], [[0.1, 0.1]], [[0.2, 0.2]], z=(0.0, 1.0),
                 gravity=-g, law=make_law(sigma=0.3))
    w = eng.cells.width[2]
    z0 = 0.5
    iz = int(z0 // w)
    t, face = crossing_time(eng.p, eng.cells, eng.box, 0, -g)
    top = (iz + 1) * w
    if 1.0 ** 2 >= 2 * g * (top - z0):
        expected = (1.0 - math.sqrt(1.0 - 2 * g * (top - z0))) / g
        assert face == 5
    else:
        expected = (1.0 + math.sqrt(1.0 + 2 * g * (z0 - iz * w))) / g
        assert face == 4
    assert t == pytest.approx(expected, rel=1e-12)


def test_wall_cannot_be_passed_and_energy_is_conserved_under_gravity():
    """Elastic spheres bouncing in a walled box under gravity for 2e4 events: no overlap, no
    escape through the plates, and kinetic + potential energy conserved to 1e-10."""
    rng = np.random.default_rng(1)
    sigma = 0.05
    n = 60
    xy = (np.stack(np.meshgrid(np.arange(10), np.arange(10), indexing="ij"), -1).reshape(-1, 2)
          + 0.5) / 10
    # particles on a loose lattice above the bottom wall
    grid = np.stack(np.meshgrid(np.arange(5), np.arange(4), np.arange(3), indexing="ij"),
                    -1).reshape(-1, 3)
    r = np.c_[(grid[:, :2] + 0.5) / np.array([5, 4]), 0.2 + 0.15 * grid[:, 2]]
    v = rng.normal(0, 0.5, (n, 3))
    eng = walled(r, v, xy, xy, z=(0.0, 0.8), gravity=-9.81, law=make_law(sigma=sigma))

    def energy():
        eng.stream_all()
        return eng.kinetic_energy() + eng.potential_energy()

    E0 = energy()
    eng.advance(np.inf, max_collisions=20000)
    z = eng.positions()[:n, 2]
    assert z.min() >= sigma / 2 * (1 - 1e-9) and z.max() <= 0.8 - sigma / 2 * (1 - 1e-9)
    assert abs(energy() - E0) / E0 < 1e-10
    assert eng.counters()["wall_collisions"] > 100


def test_wall_impulses_balance_the_momentum_exactly():
    """Σ impulses the walls gave + weight impulse = change of the particles' momentum, to
    round-off: every wall collision is recorded once, with the wall as j, whichever of the two
    scheduled it."""
    rng = np.random.default_rng(5)
    g = 9.81
    n = 60
    xy = (np.stack(np.meshgrid(np.arange(8), np.arange(8), indexing="ij"), -1).reshape(-1, 2)
          + 0.5) / 8
    grid = np.stack(np.meshgrid(np.arange(5), np.arange(4), np.arange(3), indexing="ij"),
                    -1).reshape(-1, 3)
    r = np.c_[(grid[:, :2] + 0.5) / np.array([5, 4]), 0.1 + 0.1 * grid[:, 2]]
    eng = walled(r, rng.normal(0, 0.7, (n, 3)), xy, xy, z=(0.0, 0.6), ux=(-0.5, 0.5),
                 gravity=-g, law=make_law(sigma=0.05, e0=0.9))
    dP, J, elapsed = momentum_and_wall_impulse(eng, n, t_stop=eng.time + 1.0)
    expected = -J + np.array([0.0, 0.0, -g * n * elapsed])
    assert dP == pytest.approx(expected, rel=1e-9, abs=1e-9 * np.abs(J).max())
    assert eng.counters()["wall_collisions"] > 200
