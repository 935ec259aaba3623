"""Tier 3: homogeneous cooling of smooth spheres with constant e follows Haff's law."""
import math

import numpy as np
import pytest

from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine
from granflow.state import new_particles
from granflow.theory import haff_time
from tests.conftest import make_law

pytestmark = pytest.mark.slow


def test_haff_cooling_law():
    """T(t) = T0/(1 + t/t0)², 1/t0 = (4/√π)(1 - e²) φ g0 √T0 / σ (CS g0): t0 within 5 %.

    N = 4000, φ = 0.1, e = 0.9, structure first equilibrated elastically; fitted over
    0 ≤ t ≤ 1.5 t0, before clusters form (T falls to 16 % of T0).
    """
    rng = np.random.default_rng(3)
    N, phi, e, sigma = 4000, 0.1, 0.9, 1.0
    side = (N * math.pi / (6 * phi)) ** (1 / 3)
    L = np.array([side] * 3)
    r = random_positions(N, L, sigma, rng)
    p = new_particles(r, maxwellian_velocities(N, 1.0, rng), np.zeros((N, 3)), np.ones(N))
    eng = Engine(p, make_box(L), make_law(sigma=sigma, e0=1.0))
    eng.advance(np.inf, max_collisions=20 * N)  # equilibrate the structure
    eng.stream_all()
    v = eng.p.v
    v -= v.mean(axis=0)
    v *= math.sqrt(3.0 / np.mean(np.sum(v ** 2, axis=1)))  # T0 = 1 exactly
    t0_theory = haff_time(1.0, phi, e, sigma, "cs")
    eng.law = make_law(sigma=sigma, e0=e)
    t_start = eng.time
    times, temps = [], []
    for t in np.linspace(0, 1.5 * t0_theory, 31)[1:]:
        eng.advance(t_start + t)
        eng.stream_all()
        times.append(t)
        temps.append(np.mean(np.sum(eng.p.v ** 2, axis=1)) / 3)
    # 1/√T = (1 + t/t0)/√T0: a straight line through (0, 1)
    times, temps = np.array(times), np.array(temps)
    slope = np.sum(times * (1 / np.sqrt(temps) - 1)) / np.sum(times ** 2)
    t0_fit = 1 / slope
    assert t0_fit == pytest.approx(t0_theory, rel=0.05), (t0_fit, t0_theory)
    # and the law holds along the way, not only on average
    model = 1 / (1 + times / t0_fit) ** 2
    assert np.max(np.abs(temps / model - 1)) < 0.03
