"""Slow, obvious reference implementations for cross-checking the fast kernels.

Nothing here shares code with :mod:`granflow._core`: the event search is brute force over all
pairs and all 27 images, the "queue" is a plain sort of every candidate, and the collision law
is written from the thesis's η form (thesis eqs. 2.5–2.9) rather than the kernels' inverse-mass form.
"""
from __future__ import annotations

import itertools
import math

import numpy as np


def reference_restitution(vn, e0, V0, alpha, velocity_dependent):
    if not velocity_dependent:
        return e0
    return float(np.clip(1 - (1 - e0) * (vn / V0) ** alpha, 0, 1))


def reference_impulse(v1, v2, w1, w2, k, sigma, e_law, mu, beta0, K=0.4, m=1.0):
    """Impulse on particle 2 by thesis eq. 2.5: J = m η2 g + m (η1 - η2)(k·g) k (equal masses)."""
    g = (v1 - v2) - 0.5 * sigma * np.cross(k, w1 + w2)
    gn = float(np.dot(k, g))
    e = e_law(gn)
    gt = g - gn * k
    if mu == 0.0 or np.linalg.norm(gt) == 0.0:
        beta = -1.0
    else:
        beta = min(beta0, -1 + mu * (1 + e) * (1 + 1 / K) * gn / np.linalg.norm(gt))
    eta1 = (1 + e) / 2
    eta2 = (1 + beta) * K / (2 * (1 + K))
    return m * eta2 * g + m * (eta1 - eta2) * gn * k


def reference_impulse_mixed(v1, v2, w1, w2, k, a1, a2, m1, m2, e_law, mu, beta0, K=0.4):
    """Impulse on particle 2 for unequal spheres (radii a1, a2, masses m1, m2), the η form of
    thesis eq. 2.5 with the equal mass m replaced by twice the reduced mass,
    m* = 2 m1 m2/(m1 + m2): J = m* η2 g + m* (η1 - η2)(k·g) k, g = v1 - v2 - k × (a1 ω1 + a2 ω2).
    (With m1 = m2 = m this is :func:`reference_impulse`.)"""
    g = (v1 - v2) - np.cross(k, a1 * w1 + a2 * w2)
    gn = float(np.dot(k, g))
    e = e_law(gn)
    gt = g - gn * k
    if mu == 0.0 or np.linalg.norm(gt) == 0.0:
        beta = -1.0
    else:
        beta = min(beta0, -1 + mu * (1 + e) * (1 + 1 / K) * gn / np.linalg.norm(gt))
    eta1 = (1 + e) / 2
    eta2 = (1 + beta) * K / (2 * (1 + K))
    m_star = 2 * m1 * m2 / (m1 + m2)
    return m_star * eta2 * g + m_star * (eta1 - eta2) * gn * k


class ReferenceEDMD:
    """Brute-force event-driven hard spheres in a periodic or Lees–Edwards box (equal masses 1,
    or a mixture: per-particle ``radius`` and ``mass``)."""

    def __init__(self, r, v, omega, L, sigma, e0=1.0, V0=0.5, alpha=0.2, velocity_dependent=False,
                 mu=0.0, beta0=-1.0, K=0.4, shear_rate=0.0, radius=None, mass=None):
        self.radius = None if radius is None else np.asarray(radius, float)
        self.mass = np.ones(len(r)) if mass is None else np.asarray(mass, float)
        self.r = np.array(r, float)
        self.v = np.array(v, float)
        self.w = np.array(omega, float)
        self.L = np.asarray(L, float)
        self.sigma = sigma
        self.t = 0.0
        self.gamma = shear_rate
        self.K = K
        self.mu = mu
        self.beta0 = beta0
        self.e_law = lambda vn: reference_restitution(vn, e0, V0, alpha, velocity_dependent)
        # (nx, ny, nz); nx reaches ±2 because a Lees–Edwards image is also offset by Δx ∈ [0, Lx)
        self.images = np.array(list(itertools.product((-2, -1, 0, 1, 2), (-1, 0, 1), (-1, 0, 1))))

    def offset(self, t):
        return (self.gamma * self.L[2] * t) % self.L[0]

    def _candidates(self):
        """Every (time, i, j, image) of a future contact, sorted: the obvious event list."""
        N = len(self.r)
        i, j = np.triu_indices(N, 1)
        out = []
        dx0 = self.offset(self.t)
        for nx, ny, nz in self.images:
            shift = np.array([nx * self.L[0] + nz * dx0, ny * self.L[1], nz * self.L[2]])
            dvel = np.array([nz * self.gamma * self.L[2], 0.0, 0.0])
            dr = self.r[j] + shift - self.r[i]
            dv = self.v[j] + dvel - self.v[i]
            b = np.einsum("ij,ij->i", dr, dv)
            v2 = np.einsum("ij,ij->i", dv, dv)
            D = self.sigma if self.radius is None else self.radius[i] + self.radius[j]
            E = np.einsum("ij,ij->i", dr, dr) - D ** 2
            disc = b * b - v2 * E
            ok = (b < 0) & (disc > 0)
            with np.errstate(invalid="ignore", divide="ignore"):
                tt = (-b - np.sqrt(np.where(ok, disc, 0))) / np.where(ok, v2, 1)
            for q in np.nonzero(ok)[0]:
                out.append((self.t + max(tt[q], 0.0), int(i[q]), int(j[q]), (nx, ny, nz),
                            tuple(shift)))
        out.sort()
        return out

    def _wrap(self):
        """Map every particle back into the box (Lees–Edwards: x and v_x jump with z)."""
        for a in range(len(self.r)):
            nz = math.floor(self.r[a, 2] / self.L[2])
            if nz:
                self.r[a, 2] -= nz * self.L[2]
                self.r[a, 0] -= nz * self.offset(self.t)
                self.v[a, 0] -= nz * self.gamma * self.L[2]
        self.r[:, :2] = np.mod(self.r[:, :2], self.L[:2])

    def step(self):
        """Execute the next collision; return (t, i, j)."""
        t, i, j, (nx, ny, nz), shift = self._candidates()[0]
        dvel = np.array([nz * self.gamma * self.L[2], 0.0, 0.0])
        # the image keeps moving with dvel; re-deriving it from the wrapped offset could pick
        # another image once Δx wraps
        shift = np.array(shift) + dvel * (t - self.t)
        self.r += self.v * (t - self.t)
        self.t = t
        k = self.r[j] + shift - self.r[i]
        k /= np.linalg.norm(k)
        if self.radius is None:
            J = reference_impulse(self.v[i], self.v[j] + dvel, self.w[i], self.w[j], k,
                                  self.sigma, self.e_law, self.mu, self.beta0, self.K)
            self.v[i] -= J
            self.v[j] += J
            dw = -(2 / (self.K * self.sigma)) * np.cross(k, J)
            self.w[i] += dw
            self.w[j] += dw
        else:
            a, m = self.radius, self.mass
            J = reference_impulse_mixed(self.v[i], self.v[j] + dvel, self.w[i], self.w[j], k,
                                        a[i], a[j], m[i], m[j], self.e_law, self.mu, self.beta0,
                                        self.K)
            self.v[i] -= J / m[i]
            self.v[j] += J / m[j]
            # torque a k × (∓J) on each sphere, I = K m (2a)²/4 = K m a²
            lever = np.cross(k, J)
            self.w[i] -= a[i] / (self.K * m[i] * a[i] ** 2) * lever
            self.w[j] -= a[j] / (self.K * m[j] * a[j] ** 2) * lever
        self._wrap()
        return t, i, j


class ListQueue:
    """The obvious priority queue: a dict of keys and a linear scan for the minimum."""

    def __init__(self, keys):
        self.keys = dict(enumerate(keys))

    def update(self, i, key):
        self.keys[i] = key

    def argmin(self):
        return min(self.keys, key=lambda i: (self.keys[i], i))


class ReferenceWalledEDMD(ReferenceEDMD):
    """Brute force between two walls of hemispheres without gravity: slots with infinite mass
    (``inv_mass`` 0) are hemispheres moving at constant velocity along x with their plate, z is
    not periodic (images along x and y only), and no sphere may reach a plate (the caller
    packs the hemispheres densely enough). Per-particle ``radius`` and ``mass`` (np.inf for
    the hemispheres)."""

    def __init__(self, r, v, omega, L, radius, mass, **kw):
        super().__init__(r, v, omega, L, 1.0, radius=radius, mass=mass, **kw)
        self.images = np.array([(nx, ny, 0) for nx in (-1, 0, 1) for ny in (-1, 0, 1)])
        self.inv = np.where(np.isfinite(self.mass), 1.0 / self.mass, 0.0)

    def _candidates(self):
        out = [c for c in super()._candidates() if self.inv[c[1]] > 0 or self.inv[c[2]] > 0]
        return out

    def _wrap(self):
        self.r[:, :2] = np.mod(self.r[:, :2], self.L[:2])

    def step(self):
        """Execute the next collision; return (t, i, j)."""
        t, i, j, _, shift = self._candidates()[0]
        self.r += self.v * (t - self.t)
        self.t = t
        k = self.r[j] + np.array(shift) - self.r[i]
        k /= np.linalg.norm(k)
        a, w = self.radius, self.inv
        g = (self.v[i] - self.v[j]) - np.cross(k, a[i] * self.w[i] + a[j] * self.w[j])
        gn = float(np.dot(k, g))
        e = self.e_law(gn)
        gt = g - gn * k
        K = self.K
        if self.mu == 0.0 or np.linalg.norm(gt) == 0.0:
            beta = -1.0
        else:
            beta = min(self.beta0, -1 + self.mu * (1 + e) * (1 + 1 / K) * gn / np.linalg.norm(gt))
        m_star = 2.0 / (w[i] + w[j])  # 2 m_i with a hemisphere of infinite mass
        J = m_star * (beta + 1) * K / (2 * (1 + K)) * g + m_star * (
            (1 + e) / 2 - (1 + beta) * K / (2 * (1 + K))) * gn * k
        lever = np.cross(k, J)
        for s, sign in ((i, -1.0), (j, 1.0)):
            if w[s] > 0:
                self.v[s] += sign * J * w[s]
                self.w[s] -= w[s] / (K * a[s]) * lever
        self._wrap()
        return t, i, j
