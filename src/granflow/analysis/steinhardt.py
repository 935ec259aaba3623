"""Global bond-orientational order Q_l and normalised Ŵ_l (Steinhardt et al.; SPEC §6).

For the bonds b of a region (neighbour pairs closer than r_max, default 1.2σ; direction
centre to centre; polar angle θ from z, azimuth ϕ in the x–y plane):

    Q̄_lm = (1/N_b) Σ_b Y_lm(θ_b, ϕ_b)                                  (3.15)
    Q_l  = [ 4π/(2l+1) Σ_m |Q̄_lm|² ]^{1/2}                               (3.16)
    W_l  = Σ_{m1+m2+m3=0} (l l l; m1 m2 m3) Q̄_lm1 Q̄_lm2 Q̄_lm3
    Ŵ_l  = W_l / (Σ_m |Q̄_lm|²)^{3/2}                                     (3.17)

Y_lm are the orthonormal complex spherical harmonics (with the Condon–Shortley phase; scipy's
``sph_harm_y``), the Wigner 3j symbols are computed exactly (Racah's formula in integers). The
average is global: one Q̄_lm over every bond whose first particle lies in the region (with
``z_range`` the particles with z0 ≤ z < z1; their neighbours may lie outside it).
"""
from __future__ import annotations

import math
from fractions import Fraction
from functools import lru_cache

import numpy as np
from scipy.special import sph_harm_y

from ..errors import NotComputedError
from .neighbors import pairs

DEFAULT_L = (4, 6, 8, 10)


# --- Wigner 3j ---------------------------------------------------------------------------------
def wigner_3j(j1: int, j2: int, j3: int, m1: int, m2: int, m3: int) -> float:
    """Wigner 3j symbol (j1 j2 j3; m1 m2 m3) for integer arguments (Racah's formula, exact)."""
    if m1 + m2 + m3 != 0 or abs(m1) > j1 or abs(m2) > j2 or abs(m3) > j3:
        return 0.0
    if j3 < abs(j1 - j2) or j3 > j1 + j2:
        return 0.0
    f = math.factorial
    tri = Fraction(f(j1 + j2 - j3) * f(j1 - j2 + j3) * f(-j1 + j2 + j3), f(j1 + j2 + j3 + 1))
    pre = tri * f(j1 + m1) * f(j1 - m1) * f(j2 + m2) * f(j2 - m2) * f(j3 + m3) * f(j3 - m3)
    kmin = max(0, j2 - j3 - m1, j1 - j3 + m2)
    kmax = min(j1 + j2 - j3, j1 - m1, j2 + m2)
    s = Fraction(0)
    for k in range(kmin, kmax + 1):
        s += Fraction((-1) ** k, f(k) * f(j1 + j2 - j3 - k) * f(j1 - m1 - k) * f(j2 + m2 - k)
                      * f(j3 - j2 + m1 + k) * f(j3 - j1 - m2 + k))
    sign = -1 if (j1 - j2 - m3) % 2 else 1
    # value = sign · √pre · s, computed as ±√(pre s²) to keep it exact until the last step
    val = math.sqrt(pre * s * s)
    return float(sign * val * (1 if s >= 0 else -1))


@lru_cache(maxsize=None)
def _w3j_table(l: int):
    """(m1, m2, m3 indices into m = -l..l, 3j values) for all m1 + m2 + m3 = 0."""
    i1, i2, i3, vals = [], [], [], []
    for m1 in range(-l, l + 1):
        for m2 in range(-l, l + 1):
            m3 = -m1 - m2
            if abs(m3) > l:
                continue
            w = wigner_3j(l, l, l, m1, m2, m3)
            if w != 0.0:
                i1.append(m1 + l)
                i2.append(m2 + l)
                i3.append(m3 + l)
                vals.append(w)
    return np.array(i1), np.array(i2), np.array(i3), np.array(vals)


def ylm(l: int, vectors) -> np.ndarray:
    """Y_lm of the directions of ``vectors`` (B, 3): shape (2l+1, B), m = -l..l."""
    v = np.asarray(vectors, dtype=float)
    rr = np.sqrt(np.einsum("ij,ij->i", v, v))
    theta = np.arccos(np.clip(v[:, 2] / rr, -1.0, 1.0))
    phi = np.arctan2(v[:, 1], v[:, 0])
    mp = np.arange(0, l + 1)[:, None]
    pos = sph_harm_y(l, mp, theta[None, :], phi[None, :])  # m = 0..l
    # Y_{l,-m} = (-1)^m conj(Y_lm)
    neg = (np.where(np.arange(1, l + 1) % 2, -1.0, 1.0)[:, None] * np.conj(pos[1:]))[::-1]
    return np.concatenate([neg, pos], axis=0)


def invariants(l: int, qlm) -> tuple[float, float, float]:
    """(Q_l, W_l, Ŵ_l) of averaged harmonics Q̄_lm, m = -l..l."""
    qlm = np.asarray(qlm)
    s2 = float(np.sum(np.abs(qlm) ** 2))
    Q = math.sqrt(4 * math.pi / (2 * l + 1) * s2)
    i1, i2, i3, w = _w3j_table(l)
    W = float(np.real(np.sum(w * qlm[i1] * qlm[i2] * qlm[i3])))
    What = W / s2 ** 1.5 if s2 > 0 else math.nan
    return Q, W, What


class Steinhardt:
    """Global Q_l, W_l and Ŵ_l for several l.

    Parameters
    ----------
    sigma : diameter [m]
    l : sequence of degrees (default 4, 6, 8, 10)
    r_max : bond cut-off [m] (default 1.2σ)
    backend : neighbour search, "freud" | "scipy" | None
    average : "bonds" (default; SPEC eq 3.15: one mean over all bonds) or "particles" (freud's
        system-wide ``order``: each particle's q_lm(i) averaged over its own bonds, then the mean
        over the particles that have bonds)

    ``compute(points, L, le_offset=0, periodic_z=True, z_range=None)`` uses one frame (N, 3);
    ``compute_bonds(vectors)`` uses explicit bond vectors (B, 3) (e.g. one cluster). Both return
    self and replace the previous result. Results: ``l`` (k,), ``Q`` (k,), ``W`` (k,), ``W_hat``
    (k,), ``qlm`` {l: (2l+1,) complex}, ``n_bonds``, ``n_particles``.
    """

    def __init__(self, sigma: float = 1.0, l=DEFAULT_L, r_max: float | None = None,
                 backend: str | None = None, average: str = "bonds"):
        if average not in ("bonds", "particles"):
            raise ValueError(f"average must be 'bonds' or 'particles', not {average!r}")
        self.average = average
        self.sigma = float(sigma)
        self._l = tuple(int(x) for x in np.atleast_1d(l))
        self.r_max = float(r_max) if r_max is not None else 1.2 * self.sigma
        self.backend = backend
        self._res = None

    def bonds(self, points, L, le_offset=0.0, periodic_z=True, z_range=None):
        """(bond vectors (B, 3), owner index (B,), number of particles in ``z_range``)."""
        r = np.asarray(points, dtype=float)
        L = np.asarray(L, dtype=float)
        i, j, dr = pairs(r, L, self.r_max, le_offset, periodic_z, self.backend)
        if z_range is None:
            return dr, i, len(r)
        z0, z1 = z_range
        z = np.mod(r[:, 2], L[2]) if periodic_z else r[:, 2]
        inside = (z >= z0) & (z < z1)
        return dr[inside[i]], i[inside[i]], int(inside.sum())

    def compute(self, points, L, le_offset: float = 0.0, periodic_z: bool = True,
                z_range=None) -> "Steinhardt":
        if self.average == "bonds" and all(l % 2 == 0 for l in self._l):
            # even l: Y_lm(-r) = Y_lm(r), so each unordered pair is evaluated once, weighted by
            # how many of its two directed bonds belong to the region
            r = np.asarray(points, dtype=float)
            L = np.asarray(L, dtype=float)
            i, j, dr = pairs(r, L, self.r_max, le_offset, periodic_z, self.backend)
            half = i < j
            i, j, dr = i[half], j[half], dr[half]
            if z_range is None:
                w, n = None, len(r)
            else:
                z = np.mod(r[:, 2], L[2]) if periodic_z else r[:, 2]
                inside = (z >= z_range[0]) & (z < z_range[1])
                w = inside[i].astype(float) + inside[j]
                keep = w > 0
                dr, w, n = dr[keep], w[keep], int(inside.sum())
            return self.compute_bonds(dr, n_particles=n, weights=w, _pairs=True)
        dr, owner, n = self.bonds(points, L, le_offset, periodic_z, z_range)
        return self.compute_bonds(dr, n_particles=n, owner=owner)

    def compute_bonds(self, vectors, n_particles: int | None = None, owner=None,
                      weights=None, _pairs: bool = False) -> "Steinhardt":
        """Use explicit bond vectors (B, 3); ``owner`` (B,) names each bond's particle (needed
        for ``average="particles"``); ``weights`` (B,) counts each vector that many times."""
        v = np.asarray(vectors, dtype=float).reshape(-1, 3)
        if _pairs:  # unordered pairs: each stands for two directed bonds (or w of them)
            nb = 2 * len(v) if weights is None else int(round(np.sum(weights)))
        else:
            nb = len(v) if weights is None else int(round(np.sum(weights)))
        res = {"qlm": {}, "Q": [], "W": [], "W_hat": [], "n_bonds": nb,
               "n_particles": n_particles}
        if weights is not None:
            weight = np.asarray(weights, float) / np.sum(weights)
        elif self.average == "particles":
            if owner is None:
                raise ValueError("average='particles' needs the owner of each bond")
            _, inv, cnt = np.unique(np.asarray(owner), return_inverse=True, return_counts=True)
            weight = 1.0 / (cnt[inv] * len(cnt))  # Σ_i (1/n_i Σ_b∈i Y)/N_with_bonds
        else:
            weight = None
        for l in self._l:
            if len(v):
                Y = ylm(l, v)
                q = Y.mean(axis=1) if weight is None else Y @ weight
                Q, W, Wh = invariants(l, q)
            else:
                q, Q, W, Wh = np.zeros(2 * l + 1, complex), math.nan, math.nan, math.nan
            res["qlm"][l] = q
            res["Q"].append(Q)
            res["W"].append(W)
            res["W_hat"].append(Wh)
        self._res = res
        return self

    def _get(self, key):
        if self._res is None:
            raise NotComputedError("Steinhardt: call compute() first")
        v = self._res[key]
        return np.asarray(v) if isinstance(v, list) else v

    @property
    def l(self) -> np.ndarray:
        return np.asarray(self._l)

    @property
    def Q(self) -> np.ndarray:
        """Q_l for each l, (k,)."""
        return self._get("Q")

    @property
    def W(self) -> np.ndarray:
        """Unnormalised W_l, (k,)."""
        return self._get("W")

    @property
    def W_hat(self) -> np.ndarray:
        """Normalised Ŵ_l, (k,)."""
        return self._get("W_hat")

    @property
    def qlm(self) -> dict:
        """{l: Q̄_lm, m = -l..l}."""
        return self._get("qlm")

    @property
    def n_bonds(self) -> int:
        return self._get("n_bonds")

    @property
    def n_particles(self):
        return self._get("n_particles")

    def as_dict(self) -> dict:
        return {"l": list(self._l), "Q": self.Q.tolist(), "W_hat": self.W_hat.tolist(),
                "n_bonds": int(self.n_bonds)}


def order_series(run_dir, l: int = 6, z_range=None, frames="all", r_max=None, stride: int = 1,
                 backend=None):
    """Q_l and Ŵ_l of a region over the frames of a run: (times (F,), Q (F,), W_hat (F,)).

    ``z_range`` as (z0, z1) in metres; ``frames`` as for :meth:`RunData.frame_indices`;
    every ``stride``-th frame is used.
    """
    from .run import RunData

    with RunData(run_dir) as run:
        st = Steinhardt(run.case.sigma, l=(l,), r_max=r_max, backend=backend)
        idx = run.frame_indices(frames)[::stride]
        t = run.frame_times
        Q, W = [], []
        for k in idx:
            r = run.frame(k, ("position",))
            st.compute(r, run.L, run.le_offset(k), run.periodic_z, z_range)
            Q.append(st.Q[0])
            W.append(st.W_hat[0])
        return t[idx], np.asarray(Q), np.asarray(W)
