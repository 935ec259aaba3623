"""Per-species measurements of a mixture: partial temperatures and partial pair correlations
(docs/physics.md §5.1, §8.7).

Species are integer indices 0 … S-1 per particle, in particle-id order (a case's
:meth:`~granflow.config.Case.species_of_particles`, or ``frame.species``).

* :func:`species_temperatures`: k T_s = m_s ⟨|C|²⟩_s/3 [J] of each species, C = v - u the
  peculiar velocity about the centre-of-mass velocity u = Σ m v/Σ m.
* :class:`PartialRDF`: g_st(r), the density of species t at distance r from a sphere of
  species s divided by the mean density n_t of species t, computed with
  ``freud.density.RDF`` (species t as the points, species s as the query points; between
  walls from the neighbour pairs with wall-cut shells), and its contact value g_st(σ_st⁺)
  extrapolated from the first bins beyond σ_st = (σ_s + σ_t)/2.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..frame import Frame
from .base import result
from .pairs import freud_box, freud_points
from .rdf import FrameAveragedRDF

__all__ = ["ContactScaledRDF", "PartialRDF", "species_temperatures"]


def _species_index(species: ArrayLike, N: int) -> np.ndarray:
    s = np.asarray(species, dtype=np.int64)
    if s.shape != (N,) or (N and s.min() < 0):
        raise ValueError(f"species must be (N,) = ({N},) non-negative ints, got {s.shape}")
    return s


def species_temperatures(velocities: ArrayLike, masses: ArrayLike, species: ArrayLike,
                         n_species: int | None = None) -> np.ndarray:
    """Partial temperatures k T_s = Σ_{i∈s} m_i |v_i - u|²/(3 N_s), (S,) [J].

    Parameters
    ----------
    velocities : array_like, (N, 3)
        Velocities [m/s] (periodic box: no mean flow besides the uniform drift u, which is
        removed: u = Σ m_i v_i/Σ m_i).
    masses : array_like, (N,)
        m_i [kg].
    species : array_like, (N,) int
        Species index of each particle.
    n_species : int, optional
        S (default: the largest index + 1); a species with no particles gives nan.

    Notes
    -----
    In a one-temperature fluid k T_s = k T for every s (equipartition, whatever the masses); a
    granular mixture cooling freely breaks it (docs/physics.md §8.7). Dividing by m̄ gives the
    per-unit-mass temperature of the rest of granflow.
    """
    v = np.asarray(velocities, dtype=float)
    m = np.asarray(masses, dtype=float)
    N = len(v)
    if v.shape != (N, 3) or m.shape != (N,):
        raise ValueError("velocities must be (N, 3) and masses (N,)")
    s = _species_index(species, N)
    S = int(s.max()) + 1 if n_species is None else int(n_species)
    u = np.sum(m[:, None] * v, axis=0) / m.sum()
    e2 = m * np.sum((v - u) ** 2, axis=1)
    cnt = np.bincount(s, minlength=S).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.bincount(s, weights=e2, minlength=S) / (3 * cnt)


class PartialRDF(FrameAveragedRDF):
    """Partial radial distribution functions g_st(r) of a mixture in a periodic (or
    Lees–Edwards) box, averaged over frames (docs/physics.md §5.1).

    A frame analysis that accumulates: each ``compute(frame)`` adds one frame until
    :meth:`reset`. For N_s spheres of species s and N_t of species t in volume V, with H_k the
    number of (s, t) pairs (a sphere of s, one of t) at a distance in bin k,

        g_st(r_k) = H_k / (N_s N'_t/V · (4π/3)(r_{k+1}³ - r_k³)),   N'_t = N_t - δ_st

    (the histogram is ``freud.density.RDF``'s ``bin_counts``, species t the points and species s
    the query points). g_st = g_ts, g_st → 1 at large r in a fluid, and the BMCSL contact values
    of :func:`granflow.theory.mixture.bmcsl_contact_values` predict g_st(σ_st⁺).

    Between walls (a box not periodic in z) the shell about a sphere is cut by the walls, as for
    the g(r) of one size (docs/physics.md (5.0.7), :class:`granflow.analysis.RDF`): the ideal
    count of the (s, t) pairs is Σ_{i∈s} (N_t - δ_st)/V · v_k(z_i), v_k(z_i) the part of shell k
    about z_i between z0 and z1 (Archimedes' hat-box theorem, integrated exactly), V = A (z1 - z0);
    with H_k^{st} the pairs whose first sphere is of species s,

        g_st(r_k) = (H_k^{st} + H_k^{ts}) / (ideal_k^{st} + ideal_k^{ts})

    which is symmetric and counts every pair from both of its spheres.

    Parameters
    ----------
    diameters : array_like, (S,)
        σ_s [m] of each species (the contact distances σ_st = (σ_s + σ_t)/2).
    species : array_like, (N,) int, optional
        Species of each particle in id order; default ``frame.species``.
    r_max : float, optional
        Largest r [m] (default 3 max σ_s); below half the smallest box width.
    bins : int, optional
        Number of bins in [0, r_max] (default: width min σ_s/50).
    z_range : (z0, z1), optional
        For a box not periodic in z: the slab the centres can occupy [m] (default (0, Lz) of the
        frame's box, as :class:`granflow.analysis.RDF`). Ignored for periodic z.
    """

    accumulates = True

    def __init__(self, diameters: ArrayLike, species: ArrayLike | None = None,
                 r_max: float | None = None, bins: int | None = None,
                 z_range: Sequence[float] | None = None):
        self.z_range = None if z_range is None else tuple(map(float, z_range))
        self.diameters = np.atleast_1d(np.asarray(diameters, dtype=float))
        if np.any(self.diameters <= 0):
            raise ValueError("diameters must be > 0")
        self.n_species = self.diameters.size
        self.species = None if species is None else np.asarray(species, dtype=np.int64)
        self.r_max = float(r_max) if r_max is not None else 3.0 * float(self.diameters.max())
        if bins is None:
            bins = int(round(self.r_max / (float(self.diameters.min()) / 50)))
        self.bins = int(bins)
        self.bin_edges = np.linspace(0.0, self.r_max, self.bins + 1)
        self.reset()

    def reset(self) -> PartialRDF:
        """Forget every frame; returns self."""
        self._g: list[np.ndarray] = []
        return self

    @property
    def bin_centers(self) -> np.ndarray:
        """Bin centres, (bins,) [m]."""
        return 0.5 * (self.bin_edges[1:] + self.bin_edges[:-1])

    @property
    def contact_distances(self) -> np.ndarray:
        """σ_st = (σ_s + σ_t)/2, (S, S) [m]."""
        d = self.diameters
        return (d[:, None] + d[None, :]) / 2

    def compute(self, frame: Frame, species: ArrayLike | None = None) -> PartialRDF:
        """Add one frame; returns self.

        Parameters
        ----------
        frame : Frame
            Positions (N, 3) [m] and a box periodic along all three axes.
        species : array_like, (N,) int, optional
            Overrides the species given to ``__init__`` and ``frame.species``.
        """
        import freud

        box = frame.box
        widths = box.L if box.periodic_z else box.L[:2]
        if self.r_max >= 0.5 * float(np.min(widths)):
            raise ValueError("r_max must be below half the box width")
        r = frame.positions
        N = len(r)
        sp = species if species is not None else (
            self.species if self.species is not None else frame.species)
        if sp is None:
            raise ValueError("no species: give them to PartialRDF(...) or in the frame")
        s = _species_index(sp, N)
        if s.max() >= self.n_species:
            raise ValueError(f"species index {s.max()} but {self.n_species} diameters")
        if not box.periodic_z:
            self._g.append(self._walled(frame, s))
            return self
        fbox = freud_box(box)
        pts = freud_points(r, box, fbox)
        V = box.volume
        shell = 4 * np.pi / 3 * np.diff(self.bin_edges ** 3)
        S = self.n_species
        g = np.full((S, S, self.bins), np.nan)
        for a in range(S):
            pa = pts[s == a]
            for b in range(a, S):
                pb = pts[s == b]
                if len(pa) == 0 or len(pb) == 0 or (a == b and len(pa) < 2):
                    continue
                fr = freud.density.RDF(self.bins, self.r_max)
                if a == b:
                    fr.compute((fbox, pa))  # the points themselves: self-pairs excluded
                    ideal = len(pa) * (len(pa) - 1) / V * shell
                else:
                    fr.compute((fbox, pb), query_points=pa)
                    ideal = len(pa) * len(pb) / V * shell
                g[a, b] = g[b, a] = np.asarray(fr.bin_counts, dtype=float) / ideal
        self._g.append(g)
        return self

    def _walled(self, frame: Frame, s: np.ndarray) -> np.ndarray:
        """g_st of one frame between walls, (S, S, bins) (see the class docstring)."""
        from .pairs import pairs
        from .rdf import _G

        r = frame.positions
        L = frame.box.L
        z0, z1 = (0.0, float(L[2])) if self.z_range is None else self.z_range
        V = float(L[0] * L[1]) * (z1 - z0)
        i, j, d = pairs(frame, self.r_max, vectors=False)
        e = self.bin_edges
        de = e[1] - e[0]
        k = np.floor(d / de).astype(np.int64)
        ok = (k >= 0) & (k < self.bins)
        S, nb = self.n_species, self.bins
        # directed pairs (i, j): H[s_i, s_j, k]; each unordered pair appears in both orders
        H = np.bincount((s[i[ok]] * S + s[j[ok]]) * nb + k[ok],
                        minlength=S * S * nb).reshape(S, S, nb).astype(float)
        z = r[:, 2]
        up = np.clip(z1 - z, 0, None)[:, None]
        down = np.clip(z - z0, 0, None)[:, None]
        shell = (_G(e[None, 1:], up) - _G(e[None, :-1], up)
                 + _G(e[None, 1:], down) - _G(e[None, :-1], down))  # (N, bins) [m³]
        per_species = np.stack([shell[s == a].sum(axis=0) for a in range(S)])  # (S, bins)
        counts = np.bincount(s, minlength=S).astype(float)
        ideal = per_species[:, None, :] * (counts[None, :, None]
                                           - np.eye(S)[:, :, None]) / V  # ideal[s, t]
        num = H + np.transpose(H, (1, 0, 2))
        den = ideal + np.transpose(ideal, (1, 0, 2))
        with np.errstate(invalid="ignore", divide="ignore"):
            g = num / den
        empty = (counts[:, None] == 0) | (counts[None, :] == 0) | (
            np.eye(S, dtype=bool) & (counts[:, None] < 2))
        g[empty] = np.nan
        return g

    def contact_values(self, fit_width: float = 0.15,
                       order: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """g_st(σ_st⁺) extrapolated to contact, and its standard error, each (S, S).

        A least-squares polynomial of degree ``order`` in r - σ_st, weighted by the frame-to-frame
        scatter, through the bins that lie wholly in [σ_st, σ_st + fit_width·σ_st] (as
        :meth:`granflow.analysis.rdf.RDF.contact_value`, docs/physics.md §5).
        """
        self._require("contact_values")
        g = np.stack(self._g)
        e = self.bin_edges
        S = self.n_species
        out = np.full((S, S), np.nan)
        err = np.full((S, S), np.nan)
        for a in range(S):
            for b in range(a, S):
                sig = self.contact_distances[a, b]
                sel = (e[:-1] >= sig * (1 - 1e-9)) & (e[1:] <= sig * (1 + fit_width) + 1e-12)
                if sel.sum() < order + 2:
                    raise ValueError("too few bins in the contact fit range; use more bins")
                x = self.bin_centers[sel] - sig
                y = g[:, a, b, sel].mean(axis=0)
                sd = g[:, a, b, sel].std(axis=0) / np.sqrt(max(len(g) - 1, 1))
                w = 1.0 / np.where(sd > 0, sd, np.max(sd) if np.any(sd > 0) else 1.0)
                coef, cov = np.polyfit(x, y, order, w=w, cov="unscaled")
                out[a, b] = out[b, a] = coef[-1]
                err[a, b] = err[b, a] = np.sqrt(cov[-1, -1])
        return out, err

    def large_r_mean(self, r_range: Sequence[float]) -> np.ndarray:
        """Mean of g_st(r) over the bins with centres in [r0, r1] [m], (S, S) (→ 1 in a fluid
        beyond a few diameters).
        """
        self._require("large_r_mean")
        r0, r1 = map(float, r_range)
        sel = (self.bin_centers >= r0) & (self.bin_centers <= r1)
        return self.rdf[:, :, sel].mean(axis=-1)


class ContactScaledRDF(FrameAveragedRDF):
    """The pair correlation of spheres of many sizes against the scaled distance
    x = r_ij/σ_ij, σ_ij = (σ_i + σ_j)/2, in a periodic (or Lees–Edwards) box, averaged over
    frames (docs/physics.md §5.2).

    A continuous size distribution has no species to split g(r) by, and the g(r) of all pairs
    against one mean σ spreads the contact peak over every σ_ij of the sample. Scaling each
    pair's distance by its own contact distance puts every contact at x = 1:

        g(x_k) = H_k / ( (4π/3)(x_{k+1}³ - x_k³) Σ_{i≠j} σ_ij³ / V )

    with H_k the ordered pairs with r_ij/σ_ij in bin k (the denominator is the ideal-gas count,
    each pair's shell scaled by σ_ij³). Its contact value is the σ_ij³-weighted mean of the pair
    contact values, ḡ = Σ σ_ij³ g_ij(σ_ij⁺)/Σ σ_ij³, which gives the virial pressure
    Z = 1 + (2π/3) n ⟨σ_ij³⟩ ḡ of the hard spheres (:meth:`pressure_contact`) and which
    :func:`granflow.theory.mixture.bmcsl_scaled_contact` predicts. With one size it is g(r/σ).
    Written here because freud's RDF bins one distance scale; the pairs come from
    :func:`granflow.analysis.pairs.pairs` (freud's AABB query or scipy's cKDTree).

    Parameters
    ----------
    diameters : array_like, (N,)
        σ_i [m] of each particle in id order.
    x_max : float
        Largest x (default 2.5); x_max max σ_i must be below half the box width.
    bins : int, optional
        Bins in [0, x_max] (default: width 0.02).
    backend : "freud" | "scipy" | None
        Neighbour search.
    """

    accumulates = True

    def __init__(self, diameters: ArrayLike, x_max: float = 2.5, bins: int | None = None,
                 backend: str | None = None):
        self.diameters = np.asarray(diameters, dtype=float)
        if self.diameters.ndim != 1 or self.diameters.size < 2 or np.any(self.diameters <= 0):
            raise ValueError("diameters must be (N,) values > 0, N ≥ 2")
        self.x_max = float(x_max)
        if not self.x_max > 1:
            raise ValueError(f"x_max = {x_max!r}: expected a scaled distance > 1")
        self.bins = int(bins) if bins is not None else int(round(self.x_max / 0.02))
        self.bin_edges = np.linspace(0.0, self.x_max, self.bins + 1)
        self.backend = backend
        d = self.diameters
        N = d.size
        M1, M2, M3 = (float(np.sum(d ** k)) for k in (1, 2, 3))
        #: Σ_{i≠j} σ_ij³ over ordered pairs [m³]
        self.pair_cube_sum = (2 * N * M3 + 6 * M1 * M2) / 8 - M3
        self.reset()

    def reset(self) -> ContactScaledRDF:
        """Forget every frame; returns self."""
        self._g: list[np.ndarray] = []
        self._n: list[float] = []
        return self

    @property
    def bin_centers(self) -> np.ndarray:
        """Bin centres x, (bins,) (dimensionless)."""
        return 0.5 * (self.bin_edges[1:] + self.bin_edges[:-1])

    @property
    def mean_pair_cube(self) -> float:
        """⟨σ_ij³⟩ = Σ_{i≠j} σ_ij³/(N(N - 1)) [m³]."""
        N = self.diameters.size
        return self.pair_cube_sum / (N * (N - 1))

    def compute(self, frame: Frame) -> ContactScaledRDF:
        """Add one frame; returns self.

        Parameters
        ----------
        frame : Frame
            Positions (N, 3) [m]; a box periodic along all three axes.
        """
        from .pairs import pairs

        box = frame.box
        if not box.periodic_z:
            raise ValueError("ContactScaledRDF needs a box periodic along all three axes")
        d = self.diameters
        if d.shape != (frame.N,):
            raise ValueError(f"{d.size} diameters for N = {frame.N} particles")
        i, j, r = pairs(frame, self.x_max * float(d.max()), self.backend, vectors=False)
        x = r / (0.5 * (d[i] + d[j]))
        k = np.floor(x / (self.bin_edges[1] - self.bin_edges[0])).astype(np.int64)
        k = k[(k >= 0) & (k < self.bins)]
        H = np.bincount(k, minlength=self.bins).astype(float)
        V = box.volume
        ideal = 4 * np.pi / 3 * np.diff(self.bin_edges ** 3) * self.pair_cube_sum / V
        self._g.append(H / ideal)
        self._n.append(frame.N / V)
        return self

    @result
    def number_density(self) -> float:
        """n = N/V of the frames [1/m³]."""
        return float(np.mean(self._n))

    def contact_value(self, fit_width: float = 0.15, order: int = 2) -> tuple[float, float]:
        """ḡ = g(x → 1⁺) and its standard error: a least-squares polynomial of degree
        ``order`` in x - 1 through the bins inside [1, 1 + fit_width], weighted by the
        frame-to-frame scatter (as :meth:`granflow.analysis.RDF.contact_value`).
        """
        self._require("contact_value")
        g = np.stack(self._g)
        e = self.bin_edges
        sel = (e[:-1] >= 1 - 1e-9) & (e[1:] <= 1 + fit_width + 1e-12)
        if sel.sum() < order + 2:
            raise ValueError("too few bins in the contact fit range; use more bins")
        y = g[:, sel].mean(axis=0)
        sd = g[:, sel].std(axis=0) / np.sqrt(max(len(g) - 1, 1))
        w = 1.0 / np.where(sd > 0, sd, np.max(sd) if np.any(sd > 0) else 1.0)
        coef, cov = np.polyfit(self.bin_centers[sel] - 1.0, y, order, w=w, cov="unscaled")
        return float(coef[-1]), float(np.sqrt(cov[-1, -1]))

    def pressure_contact(self, Z: float) -> float:
        """The ḡ that a measured compressibility factor Z implies through the virial
        Z = 1 + (2π/3) n ⟨σ_ij³⟩ ḡ (elastic hard spheres).
        """
        self._require("pressure_contact")
        return (float(Z) - 1.0) / (2 * np.pi / 3 * self.number_density * self.mean_pair_cube)
