"""Production averages of a run: temperature, pressure, stress, collision statistics.

Reads the event buffer (every collision's impulse J on j and contact normal k from i to j) and
periodic samples of the velocities. With r_ij = σ k the contact vector and Δt the production
time, the pressure tensor is (Allen & Tildesley, hard spheres; docs/physics.md §4.4)

    P_ab = (1/V) [ ⟨Σ_i m C_a C_b⟩ + (1/Δt) Σ_coll σ k_a J_b ]

where C is the peculiar velocity (under Lees–Edwards C = v - γ(z - H/2) x̂, docs/physics.md §3.5). Hence
Z = P/(n m T) = 1 + Σ σ k·J / (3 N m T Δt), the shear stress S_xz = -P_xz, and the collision rate
per particle 2 N_c/(N Δt) (each collision counts for both particles), comparable with the Enskog
4 n σ² g0 √(πT) (docs/physics.md §4.5).

In a mixture the contact vector is r_ij = ((σ_i + σ_j)/2) k, the kinetic part weighs each
sphere by its own mass m_i, and T is the temperature per unit mass of the mean mass m̄,
T = Σ m_i C_i²/(3 N m̄) (so that n m̄ T = n k T in equipartition).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..engine import kinetic_energy
from .base import Observer


class ThermoObserver(Observer):
    """Accumulates the headline averages of ``summary.json`` over the production part.

    Parameters: N mobile particles of mass ``mass`` [kg] and diameter ``sigma`` [m] in a box of
    edges ``L``; ``shear_rate`` γ [1/s] (0 for periodic runs); ``density`` ρ_s [kg/m³]. A
    mixture also gives ``masses`` and ``diameters`` (N,) by particle id (``mass`` and ``sigma``
    are then the means) and ``radius``, the engine's radii by slot (a live view: the buffer's
    i, j are slots); a mixture of species gives ``species`` (N,) by particle id, and the
    summary then holds ``T_species`` (S,), k T_s/m̄ = Σ_{i∈s} m_i C_i²/(3 N_s m̄) [m²/s²]
    (Σ_s x_s T_s = T), and for two species ``temperature_ratio`` T_0/T_1.
    """

    FIELDS = ("active", "n_coll", "sum_e", "virial", "virial_xz", "sum_dE", "n_samples", "sum_T",
              "sum_Tx", "sum_Ty", "sum_Tz", "sum_kin_xz", "E_first", "E_last", "t_start", "t_end")

    name = "thermo"

    # the accumulators of FIELDS (set by reset, checkpointed as floats)
    active: float
    n_coll: float
    sum_e: float
    virial: float
    virial_xz: float
    sum_dE: float
    n_samples: float
    sum_T: float
    sum_Tx: float
    sum_Ty: float
    sum_Tz: float
    sum_kin_xz: float
    E_first: float
    E_last: float
    t_start: float
    t_end: float

    def __init__(self, N, mass, sigma, L, shear_rate, density, K=0.4, elastic=False,
                 masses=None, diameters=None, radius=None, species=None):
        self.masses = None if masses is None else np.asarray(masses, dtype=float)
        # species index by particle id (mixtures of [particles] species); None: one species
        self.species = None if species is None else np.asarray(species, dtype=np.intp)
        self.n_species = 0 if self.species is None else int(self.species.max()) + 1
        self.diameters = None if diameters is None else np.asarray(diameters, dtype=float)
        self.radius = radius
        self.elastic = bool(elastic)
        self.N = N
        self.mass = mass
        self.sigma = sigma
        self.L = np.asarray(L, dtype=float)
        self.shear_rate = shear_rate
        self.density = density
        self.K = K
        self.reset()

    @classmethod
    def from_case(cls, case, run) -> ThermoObserver:
        """Every run has one."""
        mix = {}
        if case.sized:
            mix = dict(masses=case.masses(), diameters=case.diameters(),
                       radius=run.engine.p.radius)
            if case.particles.species is not None:
                mix["species"] = case.species_of_particles()
        return cls(case.N, case.mass, case.sigma, case.L, case.shear_rate,
                   case.particles.density, case.collision.K, elastic=case.is_elastic, **mix)

    #: a significant trend smaller than this relative drift still counts as steady
    STEADY_DRIFT = 0.02

    def reset(self):
        """Zero every accumulator (the initial energy and the last energy become nan)."""
        # per-sample production series for the steady-state test: time, T, cumulative
        # collisional σ k_x J_z, kinetic m Σ C_x C_z
        self.trace: dict[str, list[float]] = {"t": [], "T": [], "virial_xz": [], "kin_xz": []}
        for name in self.FIELDS:
            setattr(self, name, 0.0)
        # Σ over samples of each species' ⟨(m_i/m̄) C_i²⟩/3 (mixtures)
        self.sum_T_species = np.zeros(self.n_species)
        self.active = 0.0
        self.E_first = math.nan
        self.E_last = math.nan

    def start(self, t):
        """Begin accumulating at time ``t`` (start of production)."""
        self.reset()
        self.active = 1.0
        self.t_start = t
        self.t_end = t

    # --- inputs -----------------------------------------------------------------------------------
    def on_events(self, buf, n):
        """Add the pair collisions among the first ``n`` buffer records: their count, Σe, the
        virial Σ σ k·J and its xz part Σ σ k_x J_z [kg m²/s], and the energy lost Σ ΔE [J] (all
        events).
        """
        if not self.active:
            return
        # collisions between particles (wall slots, if any, are numbered from N on; recorded
        # plane crossings have j = -1)
        j = buf.j[:n]
        pair = (j >= 0) & (j < self.N)
        k = buf.normal[:n][pair]
        J = buf.impulse[:n][pair]
        self.n_coll += int(pair.sum())
        self.sum_e += float(np.sum(buf.e[:n][pair]))
        if self.radius is not None:
            d = self.radius[buf.i[:n][pair]] + self.radius[j[pair]]
            self.virial += float(np.sum(d * np.sum(k * J, axis=1)))
            self.virial_xz += float(np.sum(d * k[:, 0] * J[:, 2]))
        else:
            self.virial += self.sigma * float(np.sum(k * J))
            self.virial_xz += self.sigma * float(np.sum(k[:, 0] * J[:, 2]))
        self.sum_dE += float(np.sum(buf.dE[:n]))

    def peculiar(self, r, v):
        """Peculiar velocities C = v - γ(z - H/2) x̂ - ⟨·⟩ [m/s], (N, 3), from positions ``r`` and
        velocities ``v`` (N, 3).
        """
        C = v.copy()
        if self.shear_rate:
            C[:, 0] -= self.shear_rate * (r[:, 2] - self.L[2] / 2)
        if self.masses is not None:  # the mixture's centre-of-mass velocity
            C -= np.sum(self.masses[:, None] * C, axis=0) / self.masses.sum()
        else:
            C -= C.mean(axis=0)
        return C

    def _weights(self):
        """m_i/m̄ of each particle (mixture), or 1."""
        return 1.0 if self.masses is None else (self.masses / self.mass)[:, None]

    def temperature(self, r, v):
        """Granular temperature per unit mass, T = ⟨C²⟩/3 [m²/s²] (mixture: ⟨m C²⟩/(3 m̄))."""
        C = self.peculiar(r, v)
        return float(np.mean(np.sum(self._weights() * C ** 2, axis=1)) / 3)

    def kinetic_energy(self, v, omega) -> float:
        """Translational plus rotational kinetic energy [J] (:func:`granflow.engine.kinetic_energy`)."""
        if self.masses is not None and self.diameters is not None:
            return kinetic_energy(self.masses, v, omega, self.K, self.diameters)
        return kinetic_energy(self.mass, v, omega, self.K, self.sigma)

    def on_sample(self, frame):
        """Add one sample: the mean ⟨C_a²⟩ per axis and ⟨C²⟩/3 [m²/s²], the kinetic xz stress
        Σ m C_x C_z [kg m²/s²], and the kinetic energy [J] (first and last, for the drift).
        """
        if not self.active:
            return
        t, r, v = frame.time, frame.positions, frame.velocities
        energy = self.kinetic_energy(v, frame.omega) if frame.omega is not None else (
            self.kinetic_energy(v, np.zeros_like(v)))
        C = self.peculiar(r, v)
        C2 = np.mean(self._weights() * C ** 2, axis=0)
        self.n_samples += 1
        if self.species is not None:
            e2 = np.sum(self._weights() * C ** 2, axis=1)
            self.sum_T_species += (np.bincount(self.species, weights=e2, minlength=self.n_species)
                                   / (3 * np.bincount(self.species, minlength=self.n_species)))
        self.sum_Tx += float(C2[0])
        self.sum_Ty += float(C2[1])
        self.sum_Tz += float(C2[2])
        self.sum_T += float(C2.sum() / 3)
        kin_xz = self.mass * float(np.sum(self._weights()[..., 0] * C[:, 0] * C[:, 2])
                                   if self.masses is not None else np.sum(C[:, 0] * C[:, 2]))
        self.sum_kin_xz += kin_xz
        for key, value in (("t", t), ("T", float(C2.sum() / 3)), ("virial_xz", self.virial_xz),
                           ("kin_xz", kin_xz)):
            self.trace[key].append(float(value))
        if math.isnan(self.E_first):
            self.E_first = energy
        self.E_last = energy
        self.t_end = t

    # --- results ----------------------------------------------------------------------------------
    def summary(self, so_far: dict | None = None) -> dict:
        """Production averages: T (and per axis), P, Z, the collision rate, mean e, the
        dissipation rate, and under shear T*, P*_xz, p*, Γ*; the energy drift of elastic runs.
        """
        elastic = self.elastic
        dt = self.t_end - self.t_start
        N, m, sigma = self.N, self.mass, self.sigma
        V = float(np.prod(self.L))
        out: dict[str, Any] = {"production_time": dt, "production_collisions": int(self.n_coll),
               "samples": int(self.n_samples)}
        if self.n_samples == 0 or dt <= 0:
            return out
        T = self.sum_T / self.n_samples
        out["T"] = T
        out["T_x"] = self.sum_Tx / self.n_samples
        out["T_y"] = self.sum_Ty / self.n_samples
        out["T_z"] = self.sum_Tz / self.n_samples
        if self.species is not None:
            # partial temperatures per unit mass of the mean mass, k T_s/m̄ (docs/physics.md
            # §4.7): T_s = T for all s at equipartition
            T_s = self.sum_T_species / self.n_samples
            out["T_species"] = T_s.tolist()
            if self.n_species == 2:
                out["temperature_ratio"] = float(T_s[0] / T_s[1])
        P = N * m * T / V + self.virial / (3 * V * dt)
        out["P"] = P
        out["Z"] = 1.0 + self.virial / (3 * N * m * T * dt)
        out["collision_rate"] = 2 * self.n_coll / (N * dt)
        out["mean_e"] = self.sum_e / self.n_coll if self.n_coll else None
        out["dissipation_rate"] = self.sum_dE / (V * dt)  # [W/m³]
        if self.shear_rate:
            scale = self.density * sigma ** 2 * self.shear_rate ** 2
            P_xz = (self.sum_kin_xz / self.n_samples + self.virial_xz / dt) / V
            out["T_star"] = T / (sigma * self.shear_rate) ** 2
            out["pxz_star"] = -P_xz / scale
            out["p_star"] = P / scale
            out["Gamma_star"] = self.sum_dE / (V * dt) / (self.density * sigma ** 2
                                                          * self.shear_rate ** 3)
        else:
            out["T_star"] = None
            out["pxz_star"] = None
        out["steady_state"] = self.steady_state()
        if elastic and self.E_first and not math.isnan(self.E_first):
            out["energy_drift"] = abs(self.E_last - self.E_first) / self.E_first
        else:
            out["energy_drift"] = None
        return out

    def steady_state(self) -> dict:
        """Trend tests of the production temperature and, under shear, of the shear stress
        (:func:`granflow.analysis.steady_state.steady_state_check`, 10 blocks, α = 0.01).

        A quantity counts as steady when its trend is not significant or its relative drift
        (second-half against first-half mean) is below :attr:`STEADY_DRIFT`; ``steady`` is True
        when every tested quantity is. Too short a production (fewer than 20 samples) is
        reported as ``"untested"``.
        """
        from ..analysis.steady_state import steady_state_check

        tr = {k: np.asarray(v) for k, v in self.trace.items()}
        if len(tr["t"]) < 20:
            return {"steady": None, "untested": f"{len(tr['t'])} production samples (< 20)"}
        series = {"T": (tr["t"], tr["T"])}
        if self.shear_rate and np.all(np.diff(tr["t"]) > 0):
            # the stress carried between consecutive samples: collisional part over the
            # interval plus the kinetic part at its end, P_xz = (Δ(σ k_x J_z)/Δt + m Σ C_x C_z)/V
            V = float(np.prod(self.L))
            p_xz = (np.diff(tr["virial_xz"]) / np.diff(tr["t"]) + tr["kin_xz"][1:]) / V
            series["pxz"] = (tr["t"][1:], -p_xz)
        out: dict = {}
        for name, (t, x) in series.items():
            try:
                res = steady_state_check(t, x, n_blocks=10, alpha=0.01)
            except ValueError as exc:
                out[name] = {"steady": None, "untested": str(exc)}
                continue
            drift = res["relative_drift"]
            steady = bool(res["steady"] or (math.isfinite(drift)
                                            and abs(drift) < self.STEADY_DRIFT))
            out[name] = {"steady": steady, "relative_drift": float(drift),
                         "p_value": float(res["p_value"]), "slope": float(res["slope"])}
        verdicts = [v["steady"] for v in out.values() if v.get("steady") is not None]
        out["steady"] = all(verdicts) if verdicts else None
        return out

    def state_dict(self) -> dict:
        """The accumulators of :attr:`FIELDS` as floats, JSON-serialisable (for checkpoints)."""
        d: dict = {name: float(getattr(self, name)) for name in self.FIELDS}
        d["trace"] = self.trace
        d["sum_T_species"] = self.sum_T_species.tolist()
        return d

    def load_state(self, d: dict) -> None:
        """Restore the state written by :meth:`state_dict`."""
        for name in self.FIELDS:
            setattr(self, name, float(d[name]))
        self.sum_T_species = np.asarray(d.get("sum_T_species", np.zeros(self.n_species)),
                                        dtype=float)
        self.trace = {k: list(v) for k, v in d.get("trace", self.trace).items()}
