"""MSD and Green–Kubo on the fly (SPEC §7.1), without writing fine trajectory frames.

At every sample of the production part the observer keeps

* the positions of all particles every ``msd_every`` samples (wrapped, in id order, with the
  Lees–Edwards offset), for :class:`granflow.analysis.MSD`: a particle's peculiar step between
  two of them must stay below half a box;
* the peculiar velocities C = v - γ(z - H/2) x̂ of the first ``vacf_particles`` particles at
  each of the first ``vacf_samples`` samples, for :class:`granflow.analysis.VACF`; its sampling
  criterion, interval ≤ t_col/5, is the run's ``[run] sample_interval`` (checked, reported).

Memory: 24 B per particle per kept position frame, 24 B per VACF particle per sample. The
record is kept in memory only: a resumed run measures from the resume on.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..analysis.diffusion import MSD, VACF, SamplingWarning


class DiffusionObserver:
    def __init__(self, L, sigma, shear_rate, sample_interval, msd_every=10,
                 vacf_particles=2000, le_offset=None, vacf_samples=4000):
        self.L = np.asarray(L, float)
        self.sigma = sigma
        self.shear_rate = shear_rate
        self.sample_interval = sample_interval
        self.msd_every = int(msd_every)
        self.vacf_particles = int(vacf_particles)
        self.vacf_samples = int(vacf_samples)
        self.le_offset = le_offset or (lambda t: 0.0)
        self.active = False
        self._reset()

    def _reset(self):
        self.k = 0
        self.r, self.t_r, self.off = [], [], []
        self.C, self.t_v = [], []

    def start(self, t):
        self._reset()
        self.active = True

    def on_events(self, buf, n):
        pass

    def on_sample(self, t, r, v, omega, energy):
        if not self.active:
            return
        if self.k % self.msd_every == 0:
            self.r.append(np.array(r, dtype=float))
            self.t_r.append(t)
            self.off.append(self.le_offset(t))
        self.k += 1
        if len(self.t_v) >= self.vacf_samples:
            return
        n = min(self.vacf_particles, len(v))
        C = np.array(v[:n], dtype=float)
        if self.shear_rate:
            C[:, 0] -= self.shear_rate * (r[:n, 2] - self.L[2] / 2)
        self.C.append(C)
        self.t_v.append(t)

    def summary(self, t_collision) -> dict:
        out = {}
        scale = self.sigma ** 2 * self.shear_rate if self.shear_rate else float("nan")
        if len(self.t_r) >= 8:
            try:
                msd = MSD(self.L, self.sigma, self.shear_rate, t_collision=t_collision).compute(
                    np.stack(self.r), np.asarray(self.t_r), np.asarray(self.off))
                for a, name in enumerate("xyz"):
                    out[f"D_star_msd_{name}"] = float(msd.D_star[a])
                    out[f"D_star_msd_{name}_error"] = float(msd.D_star_err[a])
                out["msd_fit_window"] = msd.fit_window.tolist()
            except ValueError as exc:
                out["msd_skipped"] = str(exc)
        if len(self.t_v) >= 20:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", SamplingWarning)
                try:
                    vacf = VACF(self.L, self.sigma, 0.0, t_collision=t_collision).compute(
                        np.stack(self.C), np.asarray(self.t_v))
                except (ValueError, RuntimeError) as exc:
                    out["gk_skipped"] = str(exc)
                    return out
            for a, name in enumerate("xyz"):
                out[f"D_star_gk_{name}"] = float(vacf.D_gk[a] / scale)
                out[f"D_star_gk_{name}_error"] = float(vacf.D_gk_err[a] / scale)
                out[f"D_star_exp_{name}"] = float(vacf.D_exp[a] / scale)
            out["vacf_a"] = vacf.a.tolist()
            out["vacf_b"] = vacf.b.tolist()
            out["vacf_sampling_ratio"] = vacf.sampling_ratio.tolist()
            out["vacf_warnings"] = [str(w.message) for w in caught]
        return out

    def state_dict(self) -> dict:
        return {"active": self.active}

    def load_state_dict(self, d: dict) -> None:
        self.active = d.get("active", False)
        self._reset()
