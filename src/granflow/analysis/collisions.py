"""Per-slice dissipation rate Γ* and mean restitution from collision records (docs/physics.md §4.4).

A collision is assigned to the slab holding its contact point. Over a window of length Δt, in the
slab of width Δz and area A = L_x L_y,

    D(z)  = Σ_{coll in slab} ΔE / (A Δz Δt)                [W/m³]
    Γ*(z) = D(z) / (ρ_s σ² γ³)                             (3.9)
    ē(z)  = Σ e / N_c                                        (mean normal restitution)

In homogeneous simple shear the energy balance gives Γ* = S*_xz (the dimensionless shear stress).

:class:`CollisionProfiles` is a signal analysis (its input is collision windows, not frames)
that accumulates (see :mod:`granflow.analysis.base`).
"""
from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .base import Analysis, result


class CollisionProfiles(Analysis):
    """Γ*, D and ē per slice, accumulated over windows of collisions (docs/physics.md §4.4).

    A signal analysis that accumulates: each ``compute(z, dE, e, duration)`` (or
    :meth:`add_window`) adds one window until :meth:`reset`.

    Parameters
    ----------
    n_slices : int
        Number of slices (:func:`~granflow.analysis.profiles.slice_count` chooses it for a run).
    L : array_like, (3,)
        Box edges [m].
    sigma : float
        Diameter [m].
    shear_rate : float
        γ [1/s]; 0 gives Γ* = nan (D is still defined).
    density : float
        ρ_s [kg/m³].
    z_range : (z0, z1), optional
        Default (0, H) [m].

    Notes
    -----
    Results are the duration-weighted means over windows; ``*_std`` the standard deviation of
    the per-window values and ``*_sem`` the standard error std/√(windows).
    """

    accumulates = True

    def __init__(self, n_slices: int, L: ArrayLike, sigma: float, shear_rate: float = 0.0,
                 density: float = 1.0, z_range: Sequence[float] | None = None):
        self.n_slices = int(n_slices)
        self.L = np.asarray(L, dtype=float)
        self.sigma = float(sigma)
        self.shear_rate = float(shear_rate)
        self.density = float(density)
        z0, z1 = (0.0, self.L[2]) if z_range is None else map(float, z_range)
        self.z_range = (z0, z1)
        self.edges = np.linspace(z0, z1, self.n_slices + 1)
        self.reset()

    def reset(self) -> CollisionProfiles:
        """Forget every window; returns self."""
        self._dE: list[np.ndarray] = []
        self._e: list[np.ndarray] = []
        self._n: list[np.ndarray] = []
        self._dt: list[float] = []
        return self

    def _has_result(self) -> bool:
        return bool(self._dt)

    @property
    def z(self) -> np.ndarray:
        """Slice centres, (n_slices,) [m]."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def dz(self) -> float:
        """Slice width Δz [m]."""
        return float(self.edges[1] - self.edges[0])

    def bin_index(self, z: ArrayLike) -> np.ndarray:
        """Slice of each height z (n,) [m]: (n,) int, -1 outside the range."""
        z = np.asarray(z, dtype=float)
        z0, z1 = self.edges[0], self.edges[-1]
        k = np.floor((z - z0) / (z1 - z0) * self.n_slices).astype(np.int64)
        k = np.where(k == self.n_slices, self.n_slices - 1, k)  # z == z1 exactly
        return np.where((z >= z0) & (z <= z1), k, -1)

    def histogram(self, z: ArrayLike, dE: ArrayLike,
                  e: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Σ dE [J], Σ e, count) per slice for the collisions given; each (n_slices,).

        Parameters: contact heights z (n,) [m], energies lost dE (n,) [J], restitutions e (n,).
        """
        k = self.bin_index(z)
        ok = k >= 0
        k = k[ok]
        n = self.n_slices
        return (np.bincount(k, weights=np.asarray(dE, float)[ok], minlength=n),
                np.bincount(k, weights=np.asarray(e, float)[ok], minlength=n),
                np.bincount(k, minlength=n).astype(float))

    def compute(self, z: ArrayLike, dE: ArrayLike, e: ArrayLike,
                duration: float) -> CollisionProfiles:
        """Add one window of collisions; returns self.

        Parameters
        ----------
        z : array_like, (n,)
            Contact heights [m]; collisions outside ``z_range`` are ignored.
        dE : array_like, (n,)
            Energies lost [J].
        e : array_like, (n,)
            Normal restitutions.
        duration : float
            Length of the window [s] (> 0).
        """
        sdE, se, cnt = self.histogram(z, dE, e)
        return self.add_window(sdE, se, cnt, duration)

    def add_window(self, sum_dE: ArrayLike, sum_e: ArrayLike, count: ArrayLike,
                   duration: float) -> CollisionProfiles:
        """Add a window already binned (as the on-the-fly observer does): Σ dE [J], Σ e and the
        count per slice, each (n_slices,), over ``duration`` [s]; returns self.
        """
        if duration <= 0:
            raise ValueError("window duration must be > 0")
        self._dE.append(np.asarray(sum_dE, float))
        self._e.append(np.asarray(sum_e, float))
        self._n.append(np.asarray(count, float))
        self._dt.append(float(duration))
        return self

    def coarsen(self) -> CollisionProfiles:
        """Merge consecutive windows two by two (an odd last one stays as it is); returns self.

        The totals, and so every mean (Γ*, D, ē, counts), are unchanged; the ``*_std`` become
        those of windows twice as long. Bounds the record of a long run.
        """
        def merged(a: list) -> list:
            out = [a[k] + a[k + 1] for k in range(0, len(a) - 1, 2)]
            return out + ([a[-1]] if len(a) % 2 else [])

        self._dE, self._e, self._n = merged(self._dE), merged(self._e), merged(self._n)
        self._dt = merged(self._dt)
        return self

    # --- results ------------------------------------------------------------------------------
    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return np.stack(self._dE), np.stack(self._e), np.stack(self._n), np.asarray(self._dt)

    @property
    def n_windows(self) -> int:
        """Windows in the average (0 before compute)."""
        return len(self._dt)

    @result
    def duration(self) -> float:
        """Total time covered [s]."""
        return float(np.sum(self._arrays()[3]))

    @property
    def _scale(self) -> float:
        """ρ_s σ² γ³ [W/m³]."""
        return self.density * self.sigma ** 2 * self.shear_rate ** 3

    @property
    def slab_volume(self) -> float:
        """A Δz [m³]."""
        return float(self.L[0] * self.L[1] * self.dz)

    @result
    def collisions(self) -> np.ndarray:
        """Collisions per slice, (n_slices,)."""
        return self._arrays()[2].sum(axis=0)

    @result
    def dissipation_rate(self) -> np.ndarray:
        """D(z), (n_slices,) [W/m³]."""
        dE, _, _, dt = self._arrays()
        return dE.sum(axis=0) / (self.slab_volume * dt.sum())

    def _window_rates(self) -> np.ndarray:
        dE, _, _, dt = self._arrays()
        return dE / (self.slab_volume * dt[:, None])

    @result
    def dissipation_rate_std(self) -> np.ndarray:
        """Standard deviation of the per-window D, (n_slices,) [W/m³]."""
        return self._window_rates().std(axis=0)

    @result
    def gamma_star(self) -> np.ndarray:
        """Γ*(z), (n_slices,); nan without shear."""
        if not self.shear_rate:
            return np.full(self.n_slices, np.nan)
        return self.dissipation_rate / self._scale

    @result
    def gamma_star_std(self) -> np.ndarray:
        """Standard deviation of the per-window Γ*, (n_slices,)."""
        if not self.shear_rate:
            return np.full(self.n_slices, np.nan)
        return self.dissipation_rate_std / self._scale

    @result
    def gamma_star_sem(self) -> np.ndarray:
        """Standard error of the mean Γ*, (n_slices,)."""
        return self.gamma_star_std / np.sqrt(self.n_windows)

    @result
    def gamma_star_mean(self) -> float:
        """Γ* of the whole range (all slices together)."""
        return float(np.mean(self.gamma_star))

    @result
    def mean_e(self) -> np.ndarray:
        """Mean restitution of the collisions in each slice, (n_slices,) (nan if none)."""
        _, e, n, _ = self._arrays()
        with np.errstate(invalid="ignore", divide="ignore"):
            return e.sum(axis=0) / n.sum(axis=0)

    @result
    def mean_e_std(self) -> np.ndarray:
        """Standard deviation of the per-window mean e, (n_slices,)."""
        _, e, n, _ = self._arrays()
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.nanstd(e / n, axis=0)

    # --- persistence ---------------------------------------------------------------------------
    def state_dict(self) -> dict:
        """JSON-serialisable parameters and windows (read back by :meth:`from_state_dict`)."""
        return {"n_slices": self.n_slices, "L": self.L.tolist(), "sigma": self.sigma,
                "shear_rate": self.shear_rate, "density": self.density,
                "z_range": [float(self.edges[0]), float(self.edges[-1])],
                "sum_dE": [a.tolist() for a in self._dE], "sum_e": [a.tolist() for a in self._e],
                "count": [a.tolist() for a in self._n], "duration": list(self._dt)}

    @classmethod
    def from_state_dict(cls, d: dict) -> CollisionProfiles:
        """The CollisionProfiles of a :meth:`state_dict`."""
        cp = cls(d["n_slices"], d["L"], d["sigma"], d["shear_rate"], d["density"],
                 d.get("z_range"))
        for a, b, c, t in zip(d["sum_dE"], d["sum_e"], d["count"], d["duration"], strict=True):
            cp.add_window(a, b, c, t)
        return cp

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> CollisionProfiles:
        """Read a ``collision_profiles.json`` written by the observer's ``save``."""
        return cls.from_state_dict(json.loads(Path(path).read_text()))

    def as_dict(self) -> dict:
        """Results as plain lists, for JSON."""
        return {"z": self.z.tolist(), "gamma_star": self.gamma_star.tolist(),
                "gamma_star_std": self.gamma_star_std.tolist(),
                "dissipation_rate": self.dissipation_rate.tolist(),
                "mean_e": self.mean_e.tolist(), "collisions": self.collisions.tolist(),
                "n_windows": self.n_windows, "duration": self.duration}


def load_collision_profiles(path: str | os.PathLike[str]) -> CollisionProfiles:
    """Read a ``collision_profiles.json`` written by the observer's ``save``
    (:meth:`CollisionProfiles.load`).
    """
    return CollisionProfiles.load(path)


class PairCollisionRates(Analysis):
    """Collision rates per species pair of a mixture, accumulated over windows of collision
    records (docs/physics.md §4.6).

    A signal analysis that accumulates: each ``compute(species_i, species_j, duration)`` adds
    one window (the species of the two partners of every pair collision in it) until
    :meth:`reset`. Over the total time Δt in a volume V, with N_st the collisions between
    species s and t (each collision counted once, in either order),

        ν_st = N_st/(V Δt)                       [1/(m³ s)]

    the quantity :func:`granflow.theory.mixture.enskog_collision_rates` predicts; a sphere of
    species s collides (1 + δ_st) ν_st/n_s times per unit time with species t
    (:meth:`frequency_per_particle`).

    Parameters
    ----------
    n_species : int
        Number of species S (species indices 0 … S-1).
    volume : float
        V [m³] (the box).
    """

    accumulates = True

    def __init__(self, n_species: int, volume: float):
        self.n_species = int(n_species)
        self.volume = float(volume)
        if self.n_species < 1 or self.volume <= 0:
            raise ValueError("n_species must be ≥ 1 and volume > 0")
        self.reset()

    def reset(self) -> PairCollisionRates:
        """Forget every window; returns self."""
        self._counts = np.zeros((self.n_species, self.n_species))
        self._windows: list[np.ndarray] = []
        self._dt: list[float] = []
        return self

    def _has_result(self) -> bool:
        return bool(self._dt)

    def histogram(self, species_i: ArrayLike, species_j: ArrayLike) -> np.ndarray:
        """Collisions per unordered species pair, (S, S) symmetric, of the partners' species
        (n,) and (n,) (each collision once: the off-diagonal entries count s–t and t–s
        together).
        """
        a = np.asarray(species_i, dtype=np.int64)
        b = np.asarray(species_j, dtype=np.int64)
        if a.shape != b.shape:
            raise ValueError("species_i and species_j must have the same shape")
        S = self.n_species
        if a.size and (min(a.min(), b.min()) < 0 or max(a.max(), b.max()) >= S):
            raise ValueError(f"species indices must lie in 0 … {S - 1}")
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        c = np.bincount(lo * S + hi, minlength=S * S).reshape(S, S).astype(float)
        return c + np.triu(c, 1).T

    def compute(self, species_i: ArrayLike, species_j: ArrayLike,
                duration: float) -> PairCollisionRates:
        """Add one window of pair collisions; returns self.

        Parameters
        ----------
        species_i, species_j : array_like, (n,) int
            Species of the two partners of each collision.
        duration : float
            Length of the window [s] (> 0).
        """
        return self.add_window(self.histogram(species_i, species_j), duration)

    def add_window(self, counts: ArrayLike, duration: float) -> PairCollisionRates:
        """Add a window already counted: (S, S) symmetric collisions per species pair (as
        :meth:`histogram` gives) over ``duration`` [s]; returns self.
        """
        c = np.asarray(counts, dtype=float)
        if c.shape != (self.n_species,) * 2:
            raise ValueError(f"counts must be ({self.n_species}, {self.n_species})")
        if duration <= 0:
            raise ValueError("window duration must be > 0")
        self._windows.append(c)
        self._dt.append(float(duration))
        return self

    @property
    def n_windows(self) -> int:
        """Windows in the average (0 before compute)."""
        return len(self._dt)

    @result
    def duration(self) -> float:
        """Total time Δt [s]."""
        return float(np.sum(self._dt))

    @result
    def counts(self) -> np.ndarray:
        """Collisions per species pair N_st, (S, S) symmetric."""
        return np.sum(self._windows, axis=0)

    @result
    def rates(self) -> np.ndarray:
        """ν_st = N_st/(V Δt), (S, S) symmetric [1/(m³ s)]."""
        return self.counts / (self.volume * self.duration)

    @result
    def rates_sem(self) -> np.ndarray:
        """Standard error of ν_st from the scatter of the per-window rates, (S, S)
        [1/(m³ s)] (nan with one window).
        """
        if self.n_windows < 2:
            return np.full((self.n_species,) * 2, np.nan)
        w = np.stack(self._windows) / (self.volume * np.asarray(self._dt))[:, None, None]
        return w.std(axis=0, ddof=1) / np.sqrt(self.n_windows)

    def frequency_per_particle(self, counts_per_species: ArrayLike) -> np.ndarray:
        """f_st = (1 + δ_st) N_st/(N_s Δt): collisions per unit time of one sphere of species s
        with species t, (S, S) [1/s], given the number of spheres N_s of each species (S,).
        """
        self._require("frequency_per_particle")
        Ns = np.asarray(counts_per_species, dtype=float)
        return self.counts * (1 + np.eye(self.n_species)) / (Ns[:, None] * self.duration)

    def state_dict(self) -> dict:
        """JSON-serialisable parameters and windows (read back by :meth:`from_state_dict`)."""
        return {"n_species": self.n_species, "volume": self.volume,
                "counts": [w.tolist() for w in self._windows], "duration": list(self._dt)}

    @classmethod
    def from_state_dict(cls, d: dict) -> PairCollisionRates:
        """The PairCollisionRates of a :meth:`state_dict`."""
        pc = cls(d["n_species"], d["volume"])
        for c, t in zip(d["counts"], d["duration"], strict=True):
            pc.add_window(c, t)
        return pc

    def as_dict(self) -> dict:
        """Results as plain lists, for JSON."""
        return {"counts": self.counts.tolist(), "rates": self.rates.tolist(),
                "duration": self.duration, "volume": self.volume, "n_windows": self.n_windows}
