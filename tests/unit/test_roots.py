"""Tier 1: contact-time geometry (docs/physics.md §3.1–3.4) against analytic answers and numpy.roots."""
import math

import numpy as np
import pytest

from granflow._core.roots import parabola_sphere, sphere_exit, sphere_sphere


def test_head_on_and_miss():
    assert sphere_sphere(3.0, 0, 0, -1.0, 0, 0, 1.0, 1e-9) == pytest.approx(2.0)
    assert sphere_sphere(3.0, 0, 0, 1.0, 0, 0, 1.0, 1e-9) == np.inf  # receding
    assert sphere_sphere(3.0, 1.5, 0, -1.0, 0, 0, 1.0, 1e-9) == np.inf  # misses
    assert sphere_sphere(0.5, 0, 0, -1.0, 0, 0, 1.0, 1e-9) == -1.0  # overlapping, approaching


def test_horizon_never_changes_an_earlier_root():
    rng = np.random.default_rng(4)
    for _ in range(2000):
        d = rng.normal(size=3) * 3
        v = rng.normal(size=3)
        t = sphere_sphere(*d, *v, 1.0, 1e-9)
        h = rng.exponential(2.0)
        th = sphere_sphere(*d, *v, 1.0, 1e-9, h)
        if t < h:
            assert th == t
        else:
            assert th == np.inf or th == t


def test_sphere_exit_from_the_centre():
    assert sphere_exit(0, 0, 0, 2.0, 0, 0, 0.5) == pytest.approx(0.25)
    assert sphere_exit(0, 0, 0, 0, 0, 0, 0.5) == np.inf


def test_falling_onto_a_fixed_sphere():
    """A sphere released at height z0 above a fixed one touches it at t = √(2 (z0 - σ)/g)."""
    g, z0 = 9.81, 1.7
    t = parabola_sphere(0, 0, z0, 0, 0, 0, 0, 0, -g, 1.0, 1e-9)
    assert t == pytest.approx(math.sqrt(2 * (z0 - 1.0) / g), rel=1e-12)


def test_bounce_back_after_contact_is_found():
    """Just after bouncing up off a fixed sphere (f(0) = 0, receding), gravity brings it back: the
    next contact is at t = 2 v/g, not at t = 0."""
    g, v = 9.81, 0.8
    t = parabola_sphere(0, 0, 1.0, 0, 0, v, 0, 0, -g, 1.0, 1e-9)
    assert t == pytest.approx(2 * v / g, rel=1e-10)


def _reference_root(d, v, a, sigma2):
    """Smallest positive real root with f' < 0 from numpy.roots, Newton-polished (docs/physics.md §3.4 b)."""
    alpha = a @ a
    coeffs = [alpha / 4, a @ v, v @ v + a @ d, 2 * d @ v, d @ d - sigma2]
    f = np.poly1d(coeffs)
    df = f.deriv()
    best = np.inf
    for r in np.roots(coeffs):
        if abs(r.imag) > 1e-6 * max(1, abs(r)):
            continue
        t = r.real
        for _ in range(3):
            if df(t) != 0:
                t -= f(t) / df(t)
        if t > 1e-12 and df(t) < 0 and t < best:
            best = t
    return best


def _random_pairs(seed, n=100_000):
    """Up to n random pairs apart at the start (contact distance 1): separation, relative
    velocity and relative acceleration of three magnitudes, and the generator for more draws."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d = rng.normal(size=3) * 2
        if d @ d <= 1.0:
            continue
        v = rng.normal(size=3)
        yield d, v, rng.normal(size=3) * rng.choice([0.1, 1.0, 10.0]), rng


def test_quartic_against_numpy_roots():
    """10^5 random pairs with random relative accelerations: the bracketing solver gives the
    reference's first approaching root to 1e-8 (relative), or none when it has none, so it never
    misses the earliest valid root."""
    found = 0
    for d, v, a, _ in _random_pairs(11):
        t = parabola_sphere(*d, *v, *a, 1.0, 1e-9)
        ref = _reference_root(d, v, a, 1.0)
        if ref == np.inf:
            assert t == np.inf
        else:
            found += 1
            assert t == pytest.approx(ref, rel=1e-8, abs=1e-12)
    assert found > 2500  # enough contacts among the random cases


def test_quartic_horizon_skips_only_pairs_that_cannot_touch_before_it():
    """With a horizon h (the earliest event found so far) the solver may answer inf only for a
    pair whose first contact is not before h; a contact before h is found exactly as without
    one. Over 10^5 random pairs both cases must occur, and the bound must skip most of the
    pairs whose contact lies beyond h (else it saves nothing)."""
    before = skipped = beyond_finite = 0
    for d, v, a, rng in _random_pairs(12):
        h = rng.exponential(0.3)
        full = parabola_sphere(*d, *v, *a, 1.0, 1e-9)
        cut = parabola_sphere(*d, *v, *a, 1.0, 1e-9, h)
        if full < h:
            before += 1
            assert cut == full
        else:
            assert cut == np.inf or cut == full
            if full < np.inf:
                beyond_finite += 1
                skipped += cut == np.inf
    assert before > 1000 and beyond_finite > 1000
    assert skipped > 0.5 * beyond_finite  # measured: 88 %
