"""Per-slice dissipation rate Γ* and mean restitution from collision records (SPEC §4.4).

A collision is assigned to the slab holding its contact point. Over a window of length Δt, in the
slab of width Δz and area A = L_x L_y,

    D(z)  = Σ_{coll in slab} ΔE / (A Δz Δt)                [W/m³]
    Γ*(z) = D(z) / (ρ_s σ² γ³)                             (3.9)
    ē(z)  = Σ e / N_c                                        (mean normal restitution)

In homogeneous simple shear the energy balance gives Γ* = S*_xz (the dimensionless shear stress).
"""
from __future__ import annotations

import numpy as np

from ..errors import NotComputedError
from .profiles import _Slices


class CollisionProfiles(_Slices):
    """Γ*, D and ē per slice, accumulated over windows.

    Parameters
    ----------
    n_slices : int
    L : (3,) box edges [m]
    sigma : diameter [m]
    shear_rate : γ [1/s]; 0 gives Γ* = nan (D is still defined)
    density : ρ_s [kg/m³]
    z_range : (z0, z1), default (0, H)

    ``compute(z, dE, e, duration)`` adds one window: the contact heights z (n,) [m], energies lost
    dE (n,) [J] and restitutions e (n,) of the collisions that happened during ``duration`` [s].
    Collisions with z outside ``z_range`` are ignored. Results are the duration-weighted means
    over windows; ``*_std`` the standard deviation of the per-window values and ``*_sem`` the
    standard error std/√(windows).
    """

    def __init__(self, n_slices: int, L, sigma: float, shear_rate: float = 0.0,
                 density: float = 1.0, z_range=None):
        self.n_slices = int(n_slices)
        self.L = np.asarray(L, dtype=float)
        self.sigma = float(sigma)
        self.shear_rate = float(shear_rate)
        self.density = float(density)
        z0, z1 = (0.0, self.L[2]) if z_range is None else map(float, z_range)
        self.edges = np.linspace(z0, z1, self.n_slices + 1)
        self.reset()

    def reset(self):
        self._dE: list[np.ndarray] = []
        self._e: list[np.ndarray] = []
        self._n: list[np.ndarray] = []
        self._dt: list[float] = []

    def bin_index(self, z) -> np.ndarray:
        """Slice of each height (-1 outside the range)."""
        z = np.asarray(z, dtype=float)
        z0, z1 = self.edges[0], self.edges[-1]
        k = np.floor((z - z0) / (z1 - z0) * self.n_slices).astype(np.int64)
        k = np.where(k == self.n_slices, self.n_slices - 1, k)  # z == z1 exactly
        return np.where((z >= z0) & (z <= z1), k, -1)

    def histogram(self, z, dE, e):
        """(Σ dE, Σ e, count) per slice for the collisions given; each (n_slices,)."""
        k = self.bin_index(z)
        ok = k >= 0
        k = k[ok]
        n = self.n_slices
        return (np.bincount(k, weights=np.asarray(dE, float)[ok], minlength=n),
                np.bincount(k, weights=np.asarray(e, float)[ok], minlength=n),
                np.bincount(k, minlength=n).astype(float))

    def compute(self, z, dE, e, duration: float) -> "CollisionProfiles":
        """Add one window of collisions; returns self."""
        sdE, se, cnt = self.histogram(z, dE, e)
        return self.add_window(sdE, se, cnt, duration)

    def add_window(self, sum_dE, sum_e, count, duration: float) -> "CollisionProfiles":
        """Add a window already binned (as the on-the-fly observer does)."""
        if duration <= 0:
            raise ValueError("window duration must be > 0")
        self._dE.append(np.asarray(sum_dE, float))
        self._e.append(np.asarray(sum_e, float))
        self._n.append(np.asarray(count, float))
        self._dt.append(float(duration))
        return self

    # --- results ------------------------------------------------------------------------------
    def _arrays(self):
        if not self._dt:
            raise NotComputedError("CollisionProfiles: call compute() first")
        return np.stack(self._dE), np.stack(self._e), np.stack(self._n), np.asarray(self._dt)

    @property
    def n_windows(self) -> int:
        return len(self._dt)

    @property
    def duration(self) -> float:
        """Total time covered [s]."""
        return float(np.sum(self._arrays()[3]))

    @property
    def _scale(self) -> float:
        """ρ_s σ² γ³ [W/m³]."""
        return self.density * self.sigma ** 2 * self.shear_rate ** 3

    @property
    def slab_volume(self) -> float:
        return float(self.L[0] * self.L[1] * self.dz)

    @property
    def collisions(self) -> np.ndarray:
        """Collisions per slice, (n_slices,)."""
        return self._arrays()[2].sum(axis=0)

    @property
    def dissipation_rate(self) -> np.ndarray:
        """D(z), (n_slices,) [W/m³]."""
        dE, _, _, dt = self._arrays()
        return dE.sum(axis=0) / (self.slab_volume * dt.sum())

    def _window_rates(self):
        dE, _, _, dt = self._arrays()
        return dE / (self.slab_volume * dt[:, None])

    @property
    def dissipation_rate_std(self) -> np.ndarray:
        """(n_slices,) [W/m³]"""
        return self._window_rates().std(axis=0)

    @property
    def gamma_star(self) -> np.ndarray:
        """Γ*(z), (n_slices,); nan without shear."""
        self._arrays()
        if not self.shear_rate:
            return np.full(self.n_slices, np.nan)
        return self.dissipation_rate / self._scale

    @property
    def gamma_star_std(self) -> np.ndarray:
        """(n_slices,)"""
        self._arrays()
        if not self.shear_rate:
            return np.full(self.n_slices, np.nan)
        return self.dissipation_rate_std / self._scale

    @property
    def gamma_star_sem(self) -> np.ndarray:
        """(n_slices,)"""
        return self.gamma_star_std / np.sqrt(self.n_windows)

    @property
    def gamma_star_mean(self) -> float:
        """Γ* of the whole range (all slices together)."""
        return float(np.mean(self.gamma_star))

    @property
    def mean_e(self) -> np.ndarray:
        """Mean restitution of the collisions in each slice, (n_slices,) (nan if none)."""
        _, e, n, _ = self._arrays()
        with np.errstate(invalid="ignore", divide="ignore"):
            return e.sum(axis=0) / n.sum(axis=0)

    @property
    def mean_e_std(self) -> np.ndarray:
        """Standard deviation of the per-window mean e, (n_slices,)."""
        _, e, n, _ = self._arrays()
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.nanstd(e / n, axis=0)

    # --- persistence ---------------------------------------------------------------------------
    def state_dict(self) -> dict:
        """JSON-serialisable parameters and windows."""
        return {"n_slices": self.n_slices, "L": self.L.tolist(), "sigma": self.sigma,
                "shear_rate": self.shear_rate, "density": self.density,
                "z_range": [float(self.edges[0]), float(self.edges[-1])],
                "sum_dE": [a.tolist() for a in self._dE], "sum_e": [a.tolist() for a in self._e],
                "count": [a.tolist() for a in self._n], "duration": list(self._dt)}

    @classmethod
    def from_state_dict(cls, d: dict) -> "CollisionProfiles":
        cp = cls(d["n_slices"], d["L"], d["sigma"], d["shear_rate"], d["density"],
                 d.get("z_range"))
        for a, b, c, t in zip(d["sum_dE"], d["sum_e"], d["count"], d["duration"]):
            cp.add_window(a, b, c, t)
        return cp

    def as_dict(self) -> dict:
        return {"z": self.z.tolist(), "gamma_star": self.gamma_star.tolist(),
                "gamma_star_std": self.gamma_star_std.tolist(),
                "dissipation_rate": self.dissipation_rate.tolist(),
                "mean_e": self.mean_e.tolist(), "collisions": self.collisions.tolist(),
                "n_windows": self.n_windows, "duration": self.duration}


def load_collision_profiles(path) -> CollisionProfiles:
    """Read a ``collision_profiles.json`` written by the observer's ``save``."""
    import json
    from pathlib import Path

    return CollisionProfiles.from_state_dict(json.loads(Path(path).read_text()))


CollisionProfiles.load = staticmethod(load_collision_profiles)
