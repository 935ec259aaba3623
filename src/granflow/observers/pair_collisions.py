"""Collision rates per species pair of a mixture run (docs/physics.md §4.6).

:class:`PairCollisionObserver` reads every executed pair collision from the engine's event
buffer, maps its two slots to particle ids (the engine's live ``ids``) and those to species
(:meth:`~granflow.config.Case.species_of_particles`), and counts collisions per unordered
species pair in windows closed at every sample (so the counted time is exactly the time between
the first and the last production sample). At the end it writes ``pair_collisions.json``
(``PairCollisionRates.from_state_dict``) and the summary keys ``pair_collision_rates`` (ν_st,
(S, S) [1/(m³ s)]) and ``pair_collision_rates_enskog``, the Enskog rates with BMCSL contact
values at the run's mean temperature (equipartition k T = m̄ T; exact for an elastic fluid).

It also bins each pair collision by the height of its contact point, per unordered species pair,
on the slices of the run's collision profiles (:class:`~granflow.analysis.CollisionProfiles`,
docs/physics.md §4.4): the dissipation D_st(z) and Γ*_st(z) of each pair type, which add up over
the pairs to the profiles of all collisions. ``pair_collisions.json`` holds them under
``pair_profiles`` (``{"pairs": [[s, t], …], "profiles": [state dicts]}``, read with
:func:`load_pair_profiles`).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._core import codes
from ..analysis.collisions import CollisionProfiles, PairCollisionRates
from .base import Observer


class PairCollisionObserver(Observer):
    """Counts collisions per species pair; see the module docstring.

    Parameters
    ----------
    species : array_like, (N,) int
        Species of each mobile particle by id.
    volume : float
        Box volume [m³].
    engine : Engine
        The run's engine (its ``ids`` map buffer slots to particle ids).
    theory : dict, optional
        ``phi``, ``diameters`` (S,), ``fractions`` (S,), ``masses`` (S,) and ``mean_mass`` of the
        case, for the Enskog rates in the summary.
    profiles : dict, optional
        The :class:`~granflow.analysis.CollisionProfiles` parameters (``n_slices``, ``L``,
        ``sigma``, ``shear_rate``, ``density``) of the per-pair collision profiles; None: none.
    """

    name = "pair_collisions"
    #: the file written at the end of a run
    FILE = "pair_collisions.json"
    #: at most this many windows of the per-pair profiles are kept: beyond it consecutive
    #: windows are merged two by two (:meth:`CollisionProfiles.coarsen`; the means are exact)
    MAX_PROFILE_WINDOWS = 128

    def __init__(self, species, volume: float, engine, theory: dict | None = None,
                 profiles: dict | None = None):
        self.species = np.asarray(species, dtype=np.int64)
        self.n_species = int(self.species.max()) + 1
        self.engine = engine
        self.theory = theory
        self.rates = PairCollisionRates(self.n_species, volume)
        self.active = False
        self.t_window = 0.0
        self.w_counts = np.zeros((self.n_species, self.n_species))
        S = self.n_species
        #: the unordered species pairs (s ≤ t) of the per-pair profiles, and their index table
        self.pairs = [(a, b) for a in range(S) for b in range(a, S)]
        self._pair_index = np.zeros((S, S), dtype=np.int64)
        for k, (a, b) in enumerate(self.pairs):
            self._pair_index[a, b] = self._pair_index[b, a] = k
        self.profile_params = None if profiles is None else dict(profiles)
        self.pair_profiles: list[CollisionProfiles] = []
        if self.profile_params is not None:
            self.pair_profiles = [CollisionProfiles(**self.profile_params) for _ in self.pairs]
        self._clear_profile_window()

    def _clear_profile_window(self) -> None:
        n = self.pair_profiles[0].n_slices if self.pair_profiles else 0
        P = len(self.pairs)
        self.w_dE = np.zeros((P, n))
        self.w_e = np.zeros((P, n))
        self.w_n = np.zeros((P, n))

    @classmethod
    def from_case(cls, case, run) -> PairCollisionObserver | None:
        """Mixture cases only."""
        if not case.mixture:
            return None
        sp = case.species_of_particles()
        first = np.array([np.argmax(sp == s) for s in range(int(sp.max()) + 1)])
        theory = {"phi": float(case.particles.phi), "diameters": case.diameters()[first],
                  "fractions": np.array([e["fraction"] for e in case.particles.species]),
                  "masses": case.masses()[first], "mean_mass": float(case.mass)}
        from ..analysis.profiles import slice_count

        # the slices of the run's CollisionProfileObserver, so the pairs add up to its profiles
        profiles = {"n_slices": slice_count(case), "L": list(case.L), "sigma": case.sigma,
                    "shear_rate": case.apparent_shear_rate, "density": case.particles.density}
        return cls(sp, float(np.prod(case.L)), run.engine, theory, profiles)

    def start(self, t):
        """Begin counting at time ``t`` (start of production)."""
        self.rates.reset()
        self.w_counts[:] = 0.0
        for cp in self.pair_profiles:
            cp.reset()
        self._clear_profile_window()
        self.active = True
        self.t_window = float(t)

    def on_events(self, buf, n):
        """Count the pair collisions among the first ``n`` buffer records into the open
        window.
        """
        if not self.active or n == 0:
            return
        N = len(self.species)
        i, j = buf.i[:n], buf.j[:n]
        pair = (buf.kind[:n] == codes.EVENT_PAIR) & (j >= 0) & (j < N) & (i < N)
        ids = self.engine.ids
        si, sj = self.species[ids[i[pair]]], self.species[ids[j[pair]]]
        self.w_counts += self.rates.histogram(si, sj)
        if self.pair_profiles:
            cp = self.pair_profiles[0]
            n_sl = cp.n_slices
            k = cp.bin_index(buf.position[:n, 2][pair])
            ok = k >= 0
            flat = (self._pair_index[si, sj] * n_sl + k)[ok]
            size = len(self.pairs) * n_sl
            shape = (len(self.pairs), n_sl)
            self.w_dE += np.bincount(flat, weights=buf.dE[:n][pair][ok],
                                     minlength=size).reshape(shape)
            self.w_e += np.bincount(flat, weights=buf.e[:n][pair][ok],
                                    minlength=size).reshape(shape)
            self.w_n += np.bincount(flat, minlength=size).reshape(shape)

    def on_sample(self, frame):
        """Close the open window at the sample's time (when time has passed)."""
        if not self.active:
            return
        t = frame.time
        if t > self.t_window:
            self.rates.add_window(self.w_counts, t - self.t_window)
            self.w_counts = np.zeros_like(self.w_counts)
            for k, cp in enumerate(self.pair_profiles):
                cp.add_window(self.w_dE[k], self.w_e[k], self.w_n[k], t - self.t_window)
                if cp.n_windows > self.MAX_PROFILE_WINDOWS:
                    cp.coarsen()
            self._clear_profile_window()
            self.t_window = float(t)

    def summary(self, so_far: dict) -> dict:
        """``pair_collision_rates`` and ``pair_collision_rates_enskog`` ((S, S) lists)."""
        if not self.rates.n_windows:
            return {}
        out: dict = {"pair_collision_rates": self.rates.rates.tolist()}
        T = so_far.get("T")
        if self.theory is not None and T:
            from ..theory.mixture import enskog_collision_rates

            th = self.theory
            nu = enskog_collision_rates(th["phi"], th["diameters"], th["fractions"],
                                        th["masses"], th["mean_mass"] * T)
            out["pair_collision_rates_enskog"] = nu.tolist()
        return out

    def state_dict(self) -> dict:
        """The closed windows and the open one (for checkpoints)."""
        return {"rates": self.rates.state_dict(), "active": bool(self.active),
                "t_window": self.t_window, "w_counts": self.w_counts.tolist(),
                "pair_profiles": [cp.state_dict() for cp in self.pair_profiles],
                "w_dE": self.w_dE.tolist(), "w_e": self.w_e.tolist(),
                "w_n": self.w_n.tolist()}

    def load_state(self, d: dict) -> None:
        """Restore :meth:`state_dict` (one written before the per-pair profiles existed
        restores the rates and starts the profiles empty).
        """
        self.rates = PairCollisionRates.from_state_dict(d["rates"])
        self.active = bool(d["active"])
        self.t_window = float(d["t_window"])
        self.w_counts = np.asarray(d["w_counts"], dtype=float)
        if d.get("pair_profiles"):
            self.pair_profiles = [CollisionProfiles.from_state_dict(x)
                                  for x in d["pair_profiles"]]
            self.w_dE = np.asarray(d["w_dE"], float)
            self.w_e = np.asarray(d["w_e"], float)
            self.w_n = np.asarray(d["w_n"], float)

    @property
    def result(self) -> PairCollisionRates:
        """The PairCollisionRates of the closed windows."""
        return self.rates

    def write_files(self, out_dir) -> list[Path]:
        """Write ``pair_collisions.json`` into ``out_dir``; returns its path."""
        path = Path(out_dir) / self.FILE
        d = self.rates.state_dict()
        if self.pair_profiles:
            d["pair_profiles"] = {"pairs": [list(p) for p in self.pairs],
                                  "profiles": [cp.state_dict() for cp in self.pair_profiles]}
        path.write_text(json.dumps(d) + "\n")
        return [path]


def load_pair_profiles(path) -> tuple[list[tuple[int, int]], list[CollisionProfiles]] | None:
    """The per-pair collision profiles of a ``pair_collisions.json``: (the pairs (s, t),
    s ≤ t, one :class:`~granflow.analysis.CollisionProfiles` per pair), or None when the file
    holds none (written before they were recorded).
    """
    d = json.loads(Path(path).read_text())
    pp = d.get("pair_profiles")
    if not pp:
        return None
    return ([(int(a), int(b)) for a, b in pp["pairs"]],
            [CollisionProfiles.from_state_dict(x) for x in pp["profiles"]])
