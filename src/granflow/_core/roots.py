"""Contact times. ``inf`` means "no contact"; a negative value flags an overlap.

Free flight (SPEC §3.1): with relative position r = r_j - r_i and velocity v = v_j - v_i,
|r + v t|² = σ² gives v² t² + 2 b t + (r² - σ²) = 0 with b = r·v; contact iff b < 0 and
Δ = b² - v²(r² - σ²) > 0, at t = (r² - σ²)/(-b + √Δ), the cancellation-free form of
(-b - √Δ)/v² used by DynamO's ``ray_sphere_bfc``.
"""
import math

import numpy as np

from .options import njit


@njit
def sphere_sphere(dx, dy, dz, dvx, dvy, dvz, sigma2, overlap_tol, horizon=np.inf):
    """Time until two spheres at separation (dx, dy, dz) touch (contact distance² = sigma2).

    Returns inf if they never touch, or cannot touch before ``horizon`` (the best time found so
    far: decided without a square root), 0 for an approaching pair overlapping by round-off
    (relative overlap below ``overlap_tol``), and -1 for an approaching pair that overlaps more.
    With f(t) = |Δr + Δv t|² - σ² convex and f(0) > 0, a root below the horizon exists iff
    f(horizon) < 0, or the minimum of f lies before the horizon and is negative.
    """
    b = dx * dvx + dy * dvy + dz * dvz
    if b >= 0.0:
        return np.inf
    E = dx * dx + dy * dy + dz * dz - sigma2
    v2 = dvx * dvx + dvy * dvy + dvz * dvz
    if E > 0.0 and horizon < np.inf:
        f_h = E + horizon * (2.0 * b + v2 * horizon)
        if f_h >= 0.0 and -b >= v2 * horizon:
            return np.inf  # f is still falling at the horizon and has not crossed zero
    disc = b * b - v2 * E
    if disc <= 0.0:
        return np.inf
    if E <= 0.0:
        if E < -overlap_tol * sigma2:
            return -1.0
        return 0.0
    return E / (-b + math.sqrt(disc))


@njit
def sphere_exit(dx, dy, dz, vx, vy, vz, radius):
    """Time until a point at (dx, dy, dz) from a sphere's centre, moving with (vx, vy, vz),
    reaches the sphere of ``radius`` from inside (|d| ≤ radius); inf if it does not move."""
    a = vx * vx + vy * vy + vz * vz
    if a == 0.0:
        return np.inf
    b = dx * vx + dy * vy + dz * vz
    c = dx * dx + dy * dy + dz * dz - radius * radius
    if c >= 0.0:
        return 0.0
    disc = b * b - a * c
    return (-b + math.sqrt(disc)) / a  # c < 0: the positive root, never cancels badly
