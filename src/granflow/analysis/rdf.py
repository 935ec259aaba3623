"""Radial distribution function g(r) and its contact value (docs/physics.md §5).

For N particles in volume V (n = N/V) the histogram of pair distances is normalised by the count
an ideal gas would give,

    g(r_k) = H_k / ( N (N - 1)/V · V_shell,k )             (periodic and Lees–Edwards boxes)

with H_k the number of ordered pairs in bin k. For a box bounded in z (walls at z0, z1) the shell
around particle i is cut by the walls; by Archimedes' hat-box theorem the sphere of radius r
about height z_i has the area 2πr [min(r, z1 - z_i) + min(r, z_i - z0)] between the walls, so
the ideal count is Σ_i (N - 1)/V · ∫_shell 2πr [min(r, z1 - z_i) + min(r, z_i - z0)] dr, done
exactly. V = Lx Ly (z1 - z0).

The contact value g(σ⁺) is extrapolated by a least-squares polynomial in (r - σ) over the bins
in [σ, σ + fit_width] (bins must have σ as an edge: with r_min = 0 the default bin width σ/50
does), and compared with the g0 forms of :mod:`granflow.theory`.

:class:`RDF` is a frame analysis that accumulates (see :mod:`granflow.analysis.base`).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..frame import Frame
from .base import Analysis, result
from .pairs import default_backend, freud_box, freud_points, pairs


def _G(r: ArrayLike, c: ArrayLike) -> np.ndarray:
    """∫_0^r 2π s min(s, c) ds (c ≥ 0), elementwise."""
    r = np.asarray(r, float)
    c = np.asarray(c, float)
    inner = r ** 3 / 3
    outer = c ** 3 / 3 + 0.5 * c * (r * r - c * c)
    return 2 * np.pi * np.where(r <= c, inner, outer)


class FrameAveragedRDF(Analysis):
    """Base of the pair correlations that average one g per frame (:class:`RDF`,
    :class:`~granflow.analysis.mixture.PartialRDF`,
    :class:`~granflow.analysis.mixture.ContactScaledRDF`): ``compute`` appends the frame's g to
    ``self._g`` (``reset`` empties it), and the average, its spread and the frame count are
    the same for all three.
    """

    _g: list[np.ndarray]

    def _has_result(self) -> bool:
        return bool(self._g)

    @property
    def n_frames(self) -> int:
        """Frames in the average (0 before compute)."""
        return len(self._g)

    @result
    def rdf(self) -> np.ndarray:
        """g at the bin centres averaged over the frames: (bins,) for g(r) and g(r/σ_ij),
        (S, S, bins) for the partial g_st(r), symmetric in s, t.
        """
        return np.stack(self._g).mean(axis=0)

    @result
    def rdf_std(self) -> np.ndarray:
        """Standard deviation of the per-frame g, shaped as :attr:`rdf`."""
        return np.stack(self._g).std(axis=0)


class RDF(FrameAveragedRDF):
    """g(r) averaged over frames (docs/physics.md §5).

    A frame analysis that accumulates: each ``compute(frame)`` adds one frame to the average
    until :meth:`reset`.

    Parameters
    ----------
    sigma : float
        Particle diameter [m] (sets the default binning).
    r_max : float, optional
        Largest r [m] (default 3σ); below half the smallest periodic box width.
    bins : int, optional
        Number of bins (default: width σ/50).
    r_min : float
        Smallest r [m] (default 0).
    backend : "freud" | "scipy" | None
        Neighbour search (None: freud when installed).
    z_range : (z0, z1), optional
        For a box not periodic in z: the slab the centres can occupy [m], which sets the
        wall-cut shell volumes (default (0, Lz) of the frame's box). Ignored for periodic z.

    Attributes
    ----------
    bin_edges : ndarray, (bins + 1,) [m]
    """

    accumulates = True

    def __init__(self, sigma: float, r_max: float | None = None, bins: int | None = None,
                 r_min: float = 0.0, backend: str | None = None,
                 z_range: Sequence[float] | None = None):
        self.sigma = float(sigma)
        self.r_max = float(r_max) if r_max is not None else 3.0 * self.sigma
        self.r_min = float(r_min)
        if bins is None:
            bins = int(round((self.r_max - self.r_min) / (self.sigma / 50)))
        self.bins = int(bins)
        self.bin_edges = np.linspace(self.r_min, self.r_max, self.bins + 1)
        self.backend = backend
        self.z_range = None if z_range is None else tuple(map(float, z_range))
        self.reset()

    def reset(self) -> RDF:
        """Forget every frame; returns self."""
        self._g: list[np.ndarray] = []
        self._phi: list[float] = []
        return self

    @property
    def bin_centers(self) -> np.ndarray:
        """Bin centres, (bins,) [m]."""
        return 0.5 * (self.bin_edges[1:] + self.bin_edges[:-1])

    def compute(self, frame: Frame) -> RDF:
        """Add one frame to the average; returns self.

        Parameters
        ----------
        frame : Frame
            Positions (N, 3) [m] and box (periodic axes, Lees–Edwards offset).
        """
        box = frame.box
        r = frame.positions
        L = box.L
        N = len(r)
        backend = self.backend or default_backend()
        if backend == "freud" and box.periodic_z:
            # freud's own histogram (no neighbour list is built: about twice as fast); its
            # bin_counts are the ordered-pair counts, normalised here as for the other path
            import freud

            if self.r_max >= 0.5 * float(np.min(L)):
                raise ValueError("r_max must be below half the box width")
            fbox = freud_box(box)
            fr = freud.density.RDF(self.bins, self.r_max, self.r_min)
            fr.compute((fbox, freud_points(r, box, fbox)))
            H = np.asarray(fr.bin_counts, dtype=float)
        else:
            i, j, d = pairs(frame, self.r_max, backend, vectors=False)
            # uniform bins: direct index (np.histogram's edge search is slower)
            e0, de = self.bin_edges[0], self.bin_edges[1] - self.bin_edges[0]
            k = np.floor((d - e0) / de).astype(np.int64)
            k = k[(k >= 0) & (k < self.bins)]
            H = np.bincount(k, minlength=self.bins).astype(float)
        e = self.bin_edges
        if box.periodic_z:
            V = box.volume
            ideal = N * (N - 1) / V * (4 * np.pi / 3) * (e[1:] ** 3 - e[:-1] ** 3)
        else:
            z0, z1 = (0.0, L[2]) if self.z_range is None else self.z_range
            V = L[0] * L[1] * (z1 - z0)
            z = r[:, 2]
            up = np.clip(z1 - z, 0, None)[:, None]
            down = np.clip(z - z0, 0, None)[:, None]
            shell = (_G(e[None, 1:], up) - _G(e[None, :-1], up)
                     + _G(e[None, 1:], down) - _G(e[None, :-1], down)).sum(axis=0)
            ideal = (N - 1) / V * shell
        with np.errstate(invalid="ignore", divide="ignore"):
            self._g.append(H / ideal)
        self._phi.append(N * np.pi * self.sigma ** 3 / 6 / V)
        return self

    @result
    def phi_frames(self) -> np.ndarray:
        """Solid fraction N π σ³/(6V) of each frame, (n_frames,)."""
        return np.asarray(self._phi)

    @result
    def phi(self) -> float:
        """Mean solid fraction of the frames, N π σ³/(6V)."""
        return float(np.mean(self._phi))

    def contact_value(self, fit_width: float = 0.15, order: int = 2) -> tuple[float, float]:
        """The contact value g(σ⁺) extrapolated from the first bins (docs/physics.md §5).

        Parameters
        ----------
        fit_width : float
            The fit uses the bins inside [σ, σ(1 + fit_width)].
        order : int
            Degree of the polynomial in (r - σ), weighted by the per-frame scatter.

        Returns
        -------
        (float, float)
            g(σ⁺) and its standard error.
        """
        self._require("contact_value")
        g = np.stack(self._g)
        e = self.bin_edges
        sel = (e[:-1] >= self.sigma * (1 - 1e-9)) & (e[1:] <= self.sigma * (1 + fit_width) + 1e-12)
        if sel.sum() < order + 2:
            raise ValueError("too few bins in the contact fit range; use narrower bins")
        x = self.bin_centers[sel] - self.sigma
        y = g[:, sel].mean(axis=0)
        err = g[:, sel].std(axis=0) / np.sqrt(max(len(g) - 1, 1))
        w = 1.0 / np.where(err > 0, err, np.max(err) if np.any(err > 0) else 1.0)
        coef, cov = np.polyfit(x, y, order, w=w, cov="unscaled")
        return float(coef[-1]), float(np.sqrt(cov[-1, -1]))

    def contact_comparison(self, phi: float | None = None) -> dict:
        """g(σ⁺) measured and from each g0 form of docs/physics.md §5.

        Parameters
        ----------
        phi : float, optional
            Solid fraction for the g0 forms (default: the frames' mean :attr:`phi`).

        Returns
        -------
        dict
            ``phi``, ``measured``, ``measured_err`` and one value per g0 form (None where a
            form is undefined at φ).
        """
        from ..theory import G0_MODELS, g0

        phi = self.phi if phi is None else phi
        gc, err = self.contact_value()
        out = {"phi": phi, "measured": gc, "measured_err": err}
        for name in G0_MODELS:
            if name == "cs":  # alias of carnahan-starling
                continue
            try:
                out[name] = float(g0(phi, name))
            except (ValueError, TypeError):
                out[name] = None
        return out
