"""Global bond-orientational order Q_l and normalised Ŵ_l (Steinhardt et al.; docs/physics.md §6).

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

Alongside, the local (per-particle) order of each particle i of the region with n_i ≥ 1 bonds,

    q_lm(i) = (1/n_i) Σ_{b of i} Y_lm(θ_b, ϕ_b),   q_l(i) = [ 4π/(2l+1) Σ_m |q_lm(i)|² ]^{1/2}

and its mean ⟨q_l⟩ over those particles (freud's ``particle_order`` and its mean). Both are 0.5745
(l = 6) in a perfect fcc crystal; in a fluid the global Q_6 falls as N_b^{-1/2} while ⟨q_6⟩ stays
near 0.3–0.6, the order of a handful of random bonds (docs/physics.md §6 says which to use).

Spheres of several sizes (a mixture of species or a size distribution): a fixed cut-off in units
of one diameter is wrong for every pair but one. With per-particle ``diameters`` a pair (i, j)
is a bond when |r_ij| < c σ_ij, σ_ij = (σ_i + σ_j)/2 the pair's contact distance and c the
``cutoff`` ratio (1.2 by default, the thesis's 1.2σ for one size). With ``species`` the same
invariants come per species too (the bonds owned by the spheres of each species; see
:class:`Steinhardt`).

:class:`Steinhardt` is a frame analysis that replaces its result at each ``compute``
(see :mod:`granflow.analysis.base`); :func:`order_series` evaluates it over a run's frames.
"""
from __future__ import annotations

import math
import os
from collections.abc import Sequence
from fractions import Fraction
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import sph_harm_y

from ..frame import Frame
from .base import Analysis, result, series
from .pairs import pairs

if TYPE_CHECKING:
    from ..io.run_folder import RunFolder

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


@cache
def _w3j_table(l: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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


def ylm(l: int, vectors: ArrayLike) -> np.ndarray:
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


def invariants(l: int, qlm: ArrayLike) -> tuple[float, float, float]:
    """(Q_l, W_l, Ŵ_l) of averaged harmonics Q̄_lm, m = -l..l."""
    qlm = np.asarray(qlm)
    s2 = float(np.sum(np.abs(qlm) ** 2))
    Q = math.sqrt(4 * math.pi / (2 * l + 1) * s2)
    i1, i2, i3, w = _w3j_table(l)
    W = float(np.real(np.sum(w * qlm[i1] * qlm[i2] * qlm[i3])))
    What = W / s2 ** 1.5 if s2 > 0 else math.nan
    return Q, W, What


def _particle_ql(l: int, Y: np.ndarray, ends: tuple[np.ndarray, ...],
                 n_slots: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-particle q_l(i) = [4π/(2l+1) Σ_m |q_lm(i)|²]^{1/2}, q_lm(i) the mean of Y_lm over the
    bonds of i (docs/physics.md (6.0.5)).

    Y : (2l+1, B) harmonics of the bonds; bond b belongs to particle e[b] for each e in ``ends``.
    Returns (q_l (n_slots,), mask (n_slots,) of the particles with at least one bond).
    """
    cnt = np.zeros(n_slots)
    re = np.zeros((2 * l + 1, n_slots))
    im = np.zeros((2 * l + 1, n_slots))
    for e in ends:
        cnt += np.bincount(e, minlength=n_slots)
        for m in range(2 * l + 1):
            re[m] += np.bincount(e, weights=Y[m].real, minlength=n_slots)
            im[m] += np.bincount(e, weights=Y[m].imag, minlength=n_slots)
    has = cnt > 0
    s2 = np.zeros(n_slots)
    s2[has] = np.sum(re[:, has] ** 2 + im[:, has] ** 2, axis=0) / cnt[has] ** 2
    return np.sqrt(4 * math.pi / (2 * l + 1) * s2), has


class Steinhardt(Analysis):
    """Global Q_l, W_l, Ŵ_l and per-particle q_l for several l (docs/physics.md §6, thesis
    eqs. 3.15–3.17).

    A frame analysis that replaces its result: ``compute(frame)`` uses the bonds of one frame;
    ``compute_bonds(vectors)`` uses explicit bond vectors (e.g. one cluster).

    Parameters
    ----------
    sigma : float
        Diameter [m].
    l : sequence of int
        Degrees (default 4, 6, 8, 10).
    r_max : float, optional
        Bond cut-off [m] (default 1.2σ).
    backend : "freud" | "scipy" | None
        Neighbour search (:func:`granflow.analysis.pairs.pairs`).
    average : "bonds" | "particles"
        "bonds" (default; thesis eq. 3.15: one mean over all bonds) or "particles" (freud's
        system-wide ``order``: each particle's q_lm(i) averaged over its own bonds, then the
        mean over the particles that have bonds).
    z_range : (z0, z1), optional
        A region [m]: only the bonds of particles with z0 ≤ z < z1 count (their neighbours may
        lie outside it). Default: the whole box.
    diameters : array_like, (N,), optional
        σ_i [m] of each particle (in id order) when the spheres differ in size. A pair is then a
        bond when |r_ij| < ``cutoff`` · σ_ij, σ_ij = (σ_i + σ_j)/2; ``r_max`` must not be
        given. Without it every pair is cut at ``r_max``.
    cutoff : float
        c in |r_ij| < c σ_ij with ``diameters`` (default 1.2, the thesis's 1.2σ).
    species : array_like, (N,) int, optional
        Species index of each particle (id order): adds the per-species results (Notes).
    species_bonds : "like" | "all"
        Which bonds of a sphere of species s enter the per-species invariants: "like" (default)
        only those to spheres of species s, so that Q_l,s measures the order of the species'
        own arrangement (does one species crystallise while the other stays fluid?); "all"
        every bond of the sphere (its whole first shell, whatever the neighbour's species).

    Notes
    -----
    The neighbour criterion of a mixture. The choice is a cut-off that scales with each pair's
    contact distance σ_ij. The alternatives freud offers were rejected: its Voronoi neighbours
    (``freud.locality.Voronoi``) come from the plain, unweighted tessellation of the centres,
    whose faces bisect centre-to-centre lines and not the gap between two surfaces, so a small
    sphere next to a large one gets faces (and bonds) that belong to the large one's shell;
    solid-angle (SANN) and RAD neighbours are likewise defined on centres only. The scaled
    cut-off is size-aware, reduces to the thesis's 1.2σ for one size (identical bonds and
    numbers), and for hard spheres it is a contact criterion: a bond is a pair within 20 % of
    touching, whatever the two sizes.

    Per species (with ``species``; S species): ``Q_species``, ``W_hat_species`` (S, k) of the
    mean harmonics over the bonds owned by the spheres of each species in the region (per
    ``species_bonds``; nan for a species without bonds) and ``n_bonds_species`` (S,). A perfect
    fcc sublattice of one species gives Q_6,s = 0.57452 with ``species_bonds="like"``, whatever
    the other species does.

    Results (k degrees): ``Q``, ``W``, ``W_hat`` (k,) of the region's averaged Q̄_lm (per
    ``average``), ``qlm`` {l: (2l+1,)}, ``n_bonds``, ``n_particles``; the per-particle
    ``q_particle`` (N, k) (nan outside the region or without bonds), its mean ``q_mean`` (k,)
    and ``n_bonded``, the particles averaged in it. The per-particle values do not depend on
    ``average``.
    """

    def __init__(self, sigma: float = 1.0, l: int | Sequence[int] = DEFAULT_L,
                 r_max: float | None = None, backend: str | None = None, average: str = "bonds",
                 z_range: Sequence[float] | None = None, diameters: ArrayLike | None = None,
                 cutoff: float = 1.2, species: ArrayLike | None = None,
                 species_bonds: str = "like"):
        if average not in ("bonds", "particles"):
            raise ValueError(f"average must be 'bonds' or 'particles', not {average!r}")
        if species_bonds not in ("like", "all"):
            raise ValueError(f"species_bonds must be 'like' or 'all', not {species_bonds!r}")
        self.average = average
        self.sigma = float(sigma)
        self._l = tuple(int(x) for x in np.atleast_1d(l))
        self.cutoff = float(cutoff)
        if not self.cutoff > 0:
            raise ValueError(f"cutoff = {cutoff!r}: expected a ratio > 0 (default 1.2)")
        self.diameters = None if diameters is None else np.asarray(diameters, dtype=float)
        if self.diameters is not None:
            if r_max is not None:
                raise ValueError("give r_max (one cut-off for every pair) or diameters (a "
                                 "cut-off of cutoff·σ_ij per pair), not both")
            if self.diameters.ndim != 1 or not np.all(self.diameters > 0):
                raise ValueError("diameters must be (N,) values > 0")
            # the search radius: the largest pair cut-off; each pair is cut at its own below
            self.r_max = self.cutoff * float(self.diameters.max())
        else:
            self.r_max = float(r_max) if r_max is not None else 1.2 * self.sigma
        self.species = None if species is None else np.asarray(species, dtype=np.int64)
        if self.species is not None and (self.species.ndim != 1 or self.species.min() < 0):
            raise ValueError("species must be (N,) integer indices ≥ 0")
        self.species_bonds = species_bonds
        self.backend = backend
        self.z_range = None if z_range is None else tuple(map(float, z_range))

    def _pairs(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Directed bonds (i, j, r_j - r_i) of one frame: closer than ``r_max``, or with
        ``diameters`` closer than cutoff·σ_ij.
        """
        i, j, dr = pairs(frame, self.r_max, self.backend)
        if self.diameters is None:
            return i, j, dr
        d = self.diameters
        if d.shape != (frame.N,):
            raise ValueError(f"diameters has shape {d.shape}; the frame has N = {frame.N}")
        lim = self.cutoff * 0.5 * (d[i] + d[j])
        keep = np.einsum("ij,ij->i", dr, dr) < lim * lim
        return i[keep], j[keep], dr[keep]

    def _inside(self, frame: Frame) -> np.ndarray:
        """Mask (N,) of the particles in ``z_range`` (z wrapped into the box if periodic)."""
        r = frame.positions
        z = np.mod(r[:, 2], frame.box.L[2]) if frame.box.periodic_z else r[:, 2]
        assert self.z_range is not None  # called only with a region
        return (z >= self.z_range[0]) & (z < self.z_range[1])

    def bonds(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, int]:
        """The bonds of one frame that belong to the region.

        Parameters
        ----------
        frame : Frame

        Returns
        -------
        vectors : ndarray, (B, 3) [m]
            Bond vectors r_j - r_i (nearest image).
        owner : ndarray, (B,) int
            The particle i of each bond.
        n_particles : int
            Particles in ``z_range`` (all N without one).
        """
        i, j, dr = self._pairs(frame)
        if self.z_range is None:
            return dr, i, frame.N
        inside = self._inside(frame)
        return dr[inside[i]], i[inside[i]], int(inside.sum())

    def compute(self, frame: Frame) -> Steinhardt:
        """Q_l, W_l, Ŵ_l and the per-particle q_l of the bonds of one frame (replacing the
        previous result); returns self.

        Parameters
        ----------
        frame : Frame
            Positions (N, 3) [m] and box (periodic axes, Lees–Edwards offset).
        """
        species_res: dict[str, Any] = {}
        if self.average == "bonds" and all(l % 2 == 0 for l in self._l):
            # even l: Y_lm(-r) = Y_lm(r), so each unordered pair is evaluated once, weighted by
            # how many of its two directed bonds belong to the region, and counted as a bond of
            # both of its particles
            i, j, dr = self._pairs(frame)
            if self.species is not None:
                species_res = self._species_invariants(frame, i, j, dr)
            half = i < j
            i, j, dr = i[half], j[half], dr[half]
            inside = None
            if self.z_range is None:
                w, n = None, frame.N
            else:
                inside = self._inside(frame)
                w = inside[i].astype(float) + inside[j]
                keep = w > 0  # pairs with both ends outside are no bond of any particle inside
                i, j, dr, w, n = i[keep], j[keep], dr[keep], w[keep], int(inside.sum())
            nb = 2 * len(dr) if w is None else int(round(np.sum(w)))
            weight = None if w is None else w / np.sum(w)
            self._evaluate(dr, nb, weight, (i, j), frame.N, inside, n)
        else:
            dr, owner, n = self.bonds(frame)
            inside = None if self.z_range is None else self._inside(frame)
            if self.species is not None:
                i, j, d = self._pairs(frame)
                species_res = self._species_invariants(frame, i, j, d)
            self._evaluate(dr, len(dr), self._particle_weights(owner), (owner,), frame.N,
                           inside, n)
        if species_res:
            assert self._res is not None
            self._res.update(species_res)
        return self

    def _species_invariants(self, frame: Frame, i: np.ndarray, j: np.ndarray,
                            dr: np.ndarray) -> dict[str, Any]:
        """Q_l and Ŵ_l (S, k) of the bonds owned by each species' spheres (in the region;
        with ``species_bonds="like"`` only bonds to the same species), and the bond counts (S,).
        """
        assert self.species is not None
        sp = self.species
        if sp.shape != (frame.N,):
            raise ValueError(f"species has shape {sp.shape}; the frame has N = {frame.N}")
        S = int(sp.max()) + 1
        keep = np.ones(len(i), bool) if self.z_range is None else self._inside(frame)[i]
        if self.species_bonds == "like":
            keep &= sp[i] == sp[j]
        owner = sp[i][keep]
        v = dr[keep]
        k = len(self._l)
        Q = np.full((S, k), np.nan)
        Wh = np.full((S, k), np.nan)
        counts = np.bincount(owner, minlength=S)
        for a, l in enumerate(self._l):
            if not len(v):
                break
            Y = ylm(l, v)
            for s in range(S):
                sel = owner == s
                if sel.any():
                    Q[s, a], _, Wh[s, a] = invariants(l, Y[:, sel].mean(axis=1))
        return {"Q_species": Q, "W_hat_species": Wh, "n_bonds_species": counts}

    def _particle_weights(self, owner: np.ndarray | None) -> np.ndarray | None:
        """Bond weights of ``average="particles"``: 1/(n_i N_bonded) for a bond of particle i
        with n_i bonds (the mean over particles of their own bond means); None for "bonds".
        """
        if self.average != "particles":
            return None
        if owner is None:
            raise ValueError("average='particles' needs the owner of each bond")
        _, inv, cnt = np.unique(np.asarray(owner), return_inverse=True, return_counts=True)
        return 1.0 / (cnt[inv] * len(cnt))  # Σ_i (1/n_i Σ_b∈i Y)/N_with_bonds

    def compute_bonds(self, vectors: ArrayLike, n_particles: int | None = None,
                      owner: ArrayLike | None = None,
                      weights: ArrayLike | None = None) -> Steinhardt:
        """Q_l, W_l, Ŵ_l of explicit bond vectors (replacing the previous result); returns self.

        Parameters
        ----------
        vectors : array_like, (B, 3)
            Bond vectors (only their directions count).
        n_particles : int, optional
            Reported as :attr:`n_particles`.
        owner : array_like, (B,) int, optional
            Each bond's particle (needed for ``average="particles"`` and for the per-particle
            :attr:`q_mean`, :attr:`q_particle`; their rows are the distinct owners in
            ascending order). Without it the per-particle results are nan.
        weights : array_like, (B,), optional
            Counts each vector that many times (in Q_l, W_l, Ŵ_l).
        """
        v = np.asarray(vectors, dtype=float).reshape(-1, 3)
        nb = len(v) if weights is None else int(round(np.sum(weights)))
        if weights is not None:
            weight: np.ndarray | None = np.asarray(weights, float) / np.sum(weights)
        else:
            weight = self._particle_weights(None if owner is None else np.asarray(owner))
        if owner is None:
            return self._evaluate(v, nb, weight, None, 0, None, n_particles)
        ids, slot = np.unique(np.asarray(owner), return_inverse=True)
        return self._evaluate(v, nb, weight, (slot,), len(ids), None, n_particles)

    def _evaluate(self, v: np.ndarray, nb: int, weight: np.ndarray | None,
                  ends: tuple[np.ndarray, ...] | None, n_slots: int, inside: np.ndarray | None,
                  n_particles: int | None) -> Steinhardt:
        """Global and per-particle invariants of the bond vectors ``v`` (B, 3).

        ``weight`` (B,) sums to 1 (None: the plain mean); each bond b is a bond of the particles
        ``e[b]`` for every e in ``ends`` (slots 0..n_slots-1); ``inside`` (n_slots,) marks the
        particles of the region (None: all).
        """
        qlm: dict[int, np.ndarray] = {}
        Qs: list[float] = []
        Ws: list[float] = []
        W_hats: list[float] = []
        q_part = np.full((n_slots, len(self._l)), np.nan)
        n_bonded = 0
        for k, l in enumerate(self._l):
            if len(v):
                Y = ylm(l, v)
                q = Y.mean(axis=1) if weight is None else Y @ weight
                Q, W, Wh = invariants(l, q)
                if ends is not None:
                    q_part[:, k], has = _particle_ql(l, Y, ends, n_slots)
                    if inside is not None:
                        has &= inside
                    q_part[~has, k] = np.nan
                    n_bonded = int(has.sum())
            else:
                q, Q, W, Wh = np.zeros(2 * l + 1, complex), math.nan, math.nan, math.nan
            qlm[l] = q
            Qs.append(Q)
            Ws.append(W)
            W_hats.append(Wh)
        with np.errstate(invalid="ignore"):
            q_mean = (np.nanmean(q_part, axis=0) if n_bonded
                      else np.full(len(self._l), np.nan))
        self._res = {"qlm": qlm, "Q": Qs, "W": Ws, "W_hat": W_hats, "n_bonds": nb,
                     "n_particles": n_particles, "q_particle": q_part, "q_mean": q_mean,
                     "n_bonded": n_bonded}
        return self

    @property
    def l(self) -> np.ndarray:  # noqa: E743 -- l is the angular degree (papers' notation, cf. E741)
        """The degrees l, (k,)."""
        return np.asarray(self._l)

    def _value(self, key: str) -> Any:
        v = self._out[key]
        return np.asarray(v) if isinstance(v, list) else v

    @result
    def Q(self) -> np.ndarray:
        """Q_l for each l, (k,) (thesis eq. 3.16)."""
        return self._value("Q")

    @result
    def W(self) -> np.ndarray:
        """Unnormalised W_l, (k,)."""
        return self._value("W")

    @result
    def W_hat(self) -> np.ndarray:
        """Normalised Ŵ_l, (k,) (thesis eq. 3.17)."""
        return self._value("W_hat")

    @result
    def qlm(self) -> dict:
        """{l: Q̄_lm, (2l+1,) complex, m = -l..l} (thesis eq. 3.15)."""
        return self._value("qlm")

    @result
    def q_mean(self) -> np.ndarray:
        """⟨q_l(i)⟩: the mean of the per-particle q_l over the region's particles with at least
        one bond, (k,) (docs/physics.md (6.0.6); the mean of freud's ``particle_order``).
        """
        return self._value("q_mean")

    @result
    def q_particle(self) -> np.ndarray:
        """Per-particle q_l(i), (N, k): nan for particles outside ``z_range`` or without bonds
        (for :meth:`compute_bonds`: one row per distinct owner, ascending).
        """
        return self._value("q_particle")

    @result
    def n_bonded(self) -> int:
        """Particles of the region with at least one bond (those averaged in :attr:`q_mean`)."""
        return self._value("n_bonded")

    @result
    def n_bonds(self) -> int:
        """Directed bonds averaged over."""
        return self._value("n_bonds")

    @result
    def n_particles(self) -> int | None:
        """Particles in the region (None for explicit bonds without a count)."""
        return self._value("n_particles")

    @result
    def Q_species(self) -> np.ndarray:
        """Q_l of the bonds owned by each species (per ``species_bonds``), (S, k); needs
        ``species``.
        """
        return self._species_value("Q_species")

    @result
    def W_hat_species(self) -> np.ndarray:
        """Ŵ_l of the bonds owned by each species, (S, k); needs ``species``."""
        return self._species_value("W_hat_species")

    @result
    def n_bonds_species(self) -> np.ndarray:
        """Directed bonds owned by each species (per ``species_bonds``), (S,); needs
        ``species``.
        """
        return self._species_value("n_bonds_species")

    def _species_value(self, key: str) -> Any:
        if key not in self._out:
            raise ValueError(f"Steinhardt.{key}: give species=(N,) indices to Steinhardt(...)")
        return self._out[key]

    def as_dict(self) -> dict:
        """``l``, ``Q``, ``W_hat`` (lists) and ``n_bonds``, for JSON; with ``species`` also
        ``Q_species``, ``W_hat_species`` (S × k lists), ``n_bonds_species`` and
        ``species_bonds``.
        """
        out = {"l": list(self._l), "Q": self.Q.tolist(), "W_hat": self.W_hat.tolist(),
               "n_bonds": int(self.n_bonds)}
        if self.species is not None:
            out.update(Q_species=self.Q_species.tolist(),
                       W_hat_species=self.W_hat_species.tolist(),
                       n_bonds_species=self.n_bonds_species.tolist(),
                       species_bonds=self.species_bonds)
        return out


def order_series(run_dir: str | os.PathLike[str] | RunFolder, l: int = 6,
                 z_range: Sequence[float] | None = None, frames: str | Sequence[int] = "all",
                 r_max: float | None = None, stride: int = 1,
                 backend: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Q_l and Ŵ_l of a region over the frames of a run folder.

    Parameters
    ----------
    run_dir : path or RunFolder
    l : int
        Degree.
    z_range : (z0, z1), optional
        Region [m] (:class:`Steinhardt`).
    frames : "production" | "all" | sequence of int
        As for :meth:`RunFolder.frame_indices <granflow.io.run_folder.RunFolder.frame_indices>`.
    r_max, backend : float, str
        As for :class:`Steinhardt` (spheres of several sizes and no ``r_max``: each pair is cut
        at 1.2 σ_ij).
    stride : int
        Every ``stride``-th of the chosen frames is used.

    Returns
    -------
    times : ndarray, (F,) [s]
    Q : ndarray, (F,)
    W_hat : ndarray, (F,)
    """
    from ..io.run_folder import RunFolder

    with RunFolder.open(run_dir) as run:
        # spheres of several sizes: each pair cut at 1.2 σ_ij unless one r_max is asked for
        diam = run.case.diameters() if (run.case.sized and r_max is None) else None
        st = Steinhardt(run.case.sigma, l=(l,), r_max=r_max, backend=backend, z_range=z_range,
                        diameters=diam)
        idx = run.frame_indices(frames)[::stride]
        s = series(run.frames(idx, ("position",)), st, Q=lambda a: a.Q[0],
                   W_hat=lambda a: a.W_hat[0])
        return s["time"], s["Q"], s["W_hat"]
