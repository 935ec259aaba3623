"""Collision rates per species pair of a mixture run (docs/physics.md §4.6).

:class:`PairCollisionObserver` reads every executed pair collision from the engine's event
buffer, maps its two slots to particle ids (the engine's live ``ids``) and those to species
(:meth:`~granflow.config.Case.species_of_particles`), and counts collisions per unordered
species pair in windows closed at every sample (so the counted time is exactly the time between
the first and the last production sample). At the end it writes ``pair_collisions.json``
(``PairCollisionRates.from_state_dict``) and the summary keys ``pair_collision_rates`` (ν_st,
(S, S) [1/(m³ s)]) and ``pair_collision_rates_enskog``, the Enskog rates with BMCSL contact
values at the run's mean temperature (equipartition k T = m̄ T; exact for an elastic fluid).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._core import codes
from ..analysis.collisions import PairCollisionRates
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
    """

    name = "pair_collisions"
    #: the file written at the end of a run
    FILE = "pair_collisions.json"

    def __init__(self, species, volume: float, engine, theory: dict | None = None):
        self.species = np.asarray(species, dtype=np.int64)
        self.n_species = int(self.species.max()) + 1
        self.engine = engine
        self.theory = theory
        self.rates = PairCollisionRates(self.n_species, volume)
        self.active = False
        self.t_window = 0.0
        self.w_counts = np.zeros((self.n_species, self.n_species))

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
        return cls(sp, float(np.prod(case.L)), run.engine, theory)

    def start(self, t):
        """Begin counting at time ``t`` (start of production)."""
        self.rates.reset()
        self.w_counts[:] = 0.0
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
        self.w_counts += self.rates.histogram(self.species[ids[i[pair]]],
                                              self.species[ids[j[pair]]])

    def on_sample(self, frame):
        """Close the open window at the sample's time (when time has passed)."""
        if not self.active:
            return
        t = frame.time
        if t > self.t_window:
            self.rates.add_window(self.w_counts, t - self.t_window)
            self.w_counts = np.zeros_like(self.w_counts)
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
                "t_window": self.t_window, "w_counts": self.w_counts.tolist()}

    def load_state(self, d: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.rates = PairCollisionRates.from_state_dict(d["rates"])
        self.active = bool(d["active"])
        self.t_window = float(d["t_window"])
        self.w_counts = np.asarray(d["w_counts"], dtype=float)

    @property
    def result(self) -> PairCollisionRates:
        """The PairCollisionRates of the closed windows."""
        return self.rates

    def write_files(self, out_dir) -> list[Path]:
        """Write ``pair_collisions.json`` into ``out_dir``; returns its path."""
        path = Path(out_dir) / self.FILE
        path.write_text(json.dumps(self.rates.state_dict()) + "\n")
        return [path]
