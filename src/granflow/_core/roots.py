"""Contact times. ``inf`` means "no contact"; a negative value flags an overlap.

Free flight (docs/physics.md §3.1): with relative position r = r_j - r_i and velocity v = v_j - v_i,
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

    Returns inf if they never touch, 0 for an approaching pair overlapping by round-off
    (relative overlap below ``overlap_tol``), and -1 for an approaching pair that overlaps more.
    ``horizon`` (the earliest event found so far): a contact at or after it may be returned as
    inf, so the caller keeps a time only if it is below the horizon; an earlier one is always
    returned exactly. With f(t) = |Δr + Δv t|² - σ² convex, f(0) = E > 0 and f'(0) = 2b < 0,
    f lies above its tangent E + 2bt, so a pair with E + 2bh ≥ 0 cannot touch before h: it is
    rejected before |Δv|² and the square root are computed (the cut of Smallenburg's EDMD,
    arXiv 2201.01100). The exact test (f(h) ≥ 0 and a minimum beyond h) is not kept after this
    cut: with it, φ = 0.35 on cells counted 6 754 instructions per collision against 6 181
    without (valgrind; benchmarks/README.md).
    """
    b = dx * dvx + dy * dvy + dz * dvz
    if b >= 0.0:
        return np.inf
    E = dx * dx + dy * dy + dz * dz - sigma2
    if E > 0.0 and E + 2.0 * b * horizon >= 0.0:
        return np.inf
    v2 = dvx * dvx + dvy * dvy + dvz * dvz
    disc = b * b - v2 * E
    if disc <= 0.0:
        return np.inf
    if E <= 0.0:
        if E < -overlap_tol * sigma2:
            return -1.0
        return 0.0
    return E / (-b + math.sqrt(disc))


@njit
def sphere_sphere_growing(dx, dy, dz, dvx, dvy, dvz, sigma_now, growth, overlap_tol,
                          horizon=np.inf):
    """As :func:`sphere_sphere` for spheres whose contact distance grows, σ(τ) = σ_now + s τ
    (Lubachevsky–Stillinger compression, s = ``growth``).

    f(τ) = |Δr + Δv τ|² - (σ_now + s τ)² = (v² - s²) τ² + 2 (b - σ_now s) τ + (r² - σ_now²):
    the pair approaches iff b - σ_now s < 0, and if s > |Δv| every pair eventually touches.
    """
    sigma2 = sigma_now * sigma_now
    E = dx * dx + dy * dy + dz * dz - sigma2
    B = dx * dvx + dy * dvy + dz * dvz - sigma_now * growth
    A = dvx * dvx + dvy * dvy + dvz * dvz - growth * growth
    if E <= 0.0:
        if B >= 0.0:
            return np.inf
        if E < -overlap_tol * sigma2:
            return -1.0
        return 0.0
    if B >= 0.0 and A >= 0.0:
        return np.inf
    disc = B * B - A * E
    if disc <= 0.0:
        return np.inf
    denom = -B + math.sqrt(disc)
    if denom <= 0.0:
        return np.inf
    t = E / denom
    return t if t < horizon else np.inf


@njit
def first_passage(d, v, a, up):
    """Smallest τ ≥ 0 at which a point with velocity v and acceleration a has travelled the
    signed distance d while moving up (``up``) or down through that level; inf if never.

    The roots of (a/2) τ² + v τ - d = 0 in cancellation-free form; a root counts only if the
    velocity there, v + a τ, points through the level, so a point sitting on it and moving away
    (d = 0) does not cross it, and a grazing turn at the level is not a crossing.
    """
    sign = 1.0 if up else -1.0
    if a == 0.0:
        if sign * v <= 0.0:
            return np.inf
        return max(d / v, 0.0)
    disc = v * v + 2.0 * a * d
    if disc < 0.0:
        return np.inf
    q = -0.5 * (v + math.copysign(math.sqrt(disc), v))
    best = np.inf
    if q != 0.0:
        for tau in (q / (0.5 * a), -d / q):
            if 0.0 <= tau < best and sign * (v + a * tau) > 0.0:
                best = tau
    return best


@njit
def plate_contact(gap, vgap, agap, half_sigma, overlap_tol):
    """Time until a sphere touches a flat plate: the gap g(τ) = gap + vgap τ + agap τ²/2
    between the sphere's surface and the plate falls to 0 (docs/physics.md §3.6 backstop).

    inf if never; 0 for an approaching sphere overlapping the plate by round-off, -1 if it
    overlaps by more than ``overlap_tol`` σ/2. A sphere that has just bounced (g ≈ 0, rising)
    gets its return contact, not τ = 0.
    """
    if gap < 0.0 and vgap < 0.0:
        if gap < -overlap_tol * half_sigma:
            return -1.0
        return 0.0
    return first_passage(-gap, vgap, agap, False)


@njit
def sphere_exit(dx, dy, dz, vx, vy, vz, radius):
    """Time until a point at (dx, dy, dz) from a sphere's centre, moving with (vx, vy, vz),
    reaches the sphere of ``radius`` from inside (|d| ≤ radius); inf if it does not move.
    """
    a = vx * vx + vy * vy + vz * vz
    if a == 0.0:
        return np.inf
    b = dx * vx + dy * vy + dz * vz
    c = dx * dx + dy * dy + dz * dz - radius * radius
    if c >= 0.0:
        return 0.0
    disc = b * b - a * c
    return (-b + math.sqrt(disc)) / a  # c < 0: the positive root, never cancels badly


@njit
def _polish_cubic(t, A, B, C, D):
    for _ in range(2):
        f = ((A * t + B) * t + C) * t + D
        df = (3.0 * A * t + 2.0 * B) * t + C
        if df == 0.0:
            break
        t -= f / df
    return t


@njit
def _real_cubic_roots(A, B, C, D):
    """Real roots of A t³ + B t² + C t + D = 0: (count, r0, r1, r2), unused entries inf.

    Trigonometric form for three real roots, Cardano for one; the quadratic when the cubic term
    is negligible. Each root is polished by two Newton steps.
    """
    inf = np.inf
    scale = max(abs(A), abs(B), abs(C), abs(D))
    if scale == 0.0:
        return 0, inf, inf, inf
    if abs(A) <= 1e-14 * scale:
        if abs(B) <= 1e-14 * scale:
            if C != 0.0:
                return 1, -D / C, inf, inf
            return 0, inf, inf, inf
        disc = C * C - 4.0 * B * D
        if disc < 0.0:
            return 0, inf, inf, inf
        q = -0.5 * (C + math.copysign(math.sqrt(disc), C))
        if q == 0.0:
            return 1, 0.0, inf, inf
        return 2, q / B, D / q, inf
    a = B / A
    b = C / A
    c = D / A
    p = b - a * a / 3.0
    q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c
    shift = -a / 3.0
    disc = q * q / 4.0 + p * p * p / 27.0
    if disc > 0.0:
        sq = math.sqrt(disc)
        u = -q / 2.0 + sq
        v = -q / 2.0 - sq
        r = (math.copysign(abs(u) ** (1.0 / 3.0), u) + math.copysign(abs(v) ** (1.0 / 3.0), v)
             + shift)
        return 1, _polish_cubic(r, A, B, C, D), inf, inf
    if p == 0.0:
        return 1, _polish_cubic(shift, A, B, C, D), inf, inf
    m = 2.0 * math.sqrt(-p / 3.0)
    arg = min(1.0, max(-1.0, 3.0 * q / (p * m)))
    theta = math.acos(arg) / 3.0
    r0 = _polish_cubic(m * math.cos(theta) + shift, A, B, C, D)
    r1 = _polish_cubic(m * math.cos(theta - 2.0 * math.pi / 3.0) + shift, A, B, C, D)
    r2 = _polish_cubic(m * math.cos(theta - 4.0 * math.pi / 3.0) + shift, A, B, C, D)
    return 3, r0, r1, r2


@njit
def _quartic(t, q4, q3, q2, q1, q0):
    return (((q4 * t + q3) * t + q2) * t + q1) * t + q0


@njit
def _fall_root(lo, hi, q4, q3, q2, q1, q0):
    """The zero of f on [lo, hi] where f falls from > 0 to ≤ 0: Newton kept inside the bracket."""
    a_ = lo
    b_ = hi
    t = 0.5 * (a_ + b_)
    for _ in range(100):
        f = _quartic(t, q4, q3, q2, q1, q0)
        if f > 0.0:
            a_ = t
        else:
            b_ = t
        df = ((4.0 * q4 * t + 3.0 * q3) * t + 2.0 * q2) * t + q1
        t_new = t - f / df if df != 0.0 else 0.5 * (a_ + b_)
        if not (a_ < t_new < b_):
            t_new = 0.5 * (a_ + b_)
        if abs(t_new - t) <= 1e-15 * max(1.0, abs(t)) or b_ - a_ <= 1e-15 * max(1.0, b_):
            return t_new
        t = t_new
    return t


@njit
def parabola_sphere(dx, dy, dz, dvx, dvy, dvz, dax, day, daz, sigma2, overlap_tol,
                    horizon=np.inf):
    """First contact time of two spheres with a constant relative acceleration (docs/physics.md §3.2–3.4).

    f(t) = |Δr + Δv t + Δa t²/2|² - σ² = (|Δa|²/4) t⁴ + (Δa·Δv) t³ + (Δv² + Δa·Δr) t² + 2 Δr·Δv t
    + (Δr² - σ²). Robust smallest root by monotone-interval bracketing (docs/physics.md §3.4 (a)): the real
    roots of the cubic f'(t) cut (0, ∞) into pieces where f is monotone; the first piece on which
    f falls from > 0 to ≤ 0 holds the contact. So no earlier root can be missed, and a receding
    root (f rising) is never accepted, including the t = 0 root of a pair that just collided.
    Returns inf if none, 0 (or -1) for an approaching pair overlapping within (beyond)
    ``overlap_tol``, as :func:`sphere_sphere`. With Δa = 0 it is :func:`sphere_sphere`.

    ``horizon``: the earliest event found so far; inf is returned without solving when the
    pair cannot touch before it. For τ ≤ h, |Δr + Δv τ + Δa τ²/2| ≥ |Δr| − |Δv| h − |Δa| h²/2,
    so a pair with |Δr| > σ + |Δv| h + |Δa| h²/2 stays apart until h (two square roots instead
    of the cubic and the bracketed root).
    """
    alpha = dax * dax + day * day + daz * daz
    if alpha == 0.0:
        return sphere_sphere(dx, dy, dz, dvx, dvy, dvz, sigma2, overlap_tol, horizon)
    b = dx * dvx + dy * dvy + dz * dvz
    r2 = dx * dx + dy * dy + dz * dz
    E = r2 - sigma2
    if E < 0.0 and b < 0.0:
        if E < -overlap_tol * sigma2:
            return -1.0
        return 0.0
    v2 = dvx * dvx + dvy * dvy + dvz * dvz
    if E > 0.0 and horizon < np.inf:
        reach = math.sqrt(sigma2) + horizon * (math.sqrt(v2) + 0.5 * math.sqrt(alpha) * horizon)
        if r2 > reach * reach:
            return np.inf
    c = dax * dvx + day * dvy + daz * dvz
    d = dax * dx + day * dy + daz * dz
    q4 = 0.25 * alpha
    q3 = c
    q2 = v2 + d
    q1 = 2.0 * b
    q0 = E
    n, r0, r1, r2 = _real_cubic_roots(alpha, 3.0 * c, 2.0 * (v2 + d), 2.0 * b)
    # positive critical points in increasing order (inf for unused); f → +∞ after the last
    if r0 <= 0.0:
        r0 = np.inf
    if r1 <= 0.0:
        r1 = np.inf
    if r2 <= 0.0:
        r2 = np.inf
    if r0 > r1:
        r0, r1 = r1, r0
    if r1 > r2:
        r1, r2 = r2, r1
    if r0 > r1:
        r0, r1 = r1, r0
    lo = 0.0
    f_lo = q0
    for hi in (r0, r1, r2):
        if hi == np.inf:
            break
        f_hi = _quartic(hi, q4, q3, q2, q1, q0)
        if f_lo > 0.0 and f_hi <= 0.0:
            return _fall_root(lo, hi, q4, q3, q2, q1, q0)
        lo = hi
        f_lo = f_hi
    return np.inf
