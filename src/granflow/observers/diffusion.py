"""MSD and Green–Kubo on the fly (docs/physics.md §7.1), without writing fine trajectory frames.

At every sample of the production part the observer keeps

* the positions of all particles every ``msd_every`` samples (wrapped, in id order, with the
  Lees–Edwards offset), for :class:`granflow.analysis.MSD`: a particle's peculiar step between
  two of them must stay below half a box;
* the peculiar velocities C = v - γ(z - H/2) x̂ of the first ``vacf_particles`` particles at
  each of the first ``vacf_samples`` samples, for :class:`granflow.analysis.VACF`; its sampling
  criterion, interval ≤ t_col/5, is the run's ``[run] sample_interval`` (checked, reported).

Memory: 24 B per particle per kept position frame, 24 B per VACF particle per sample. The
record is kept in memory only: a resumed run measures from the resume on. At the end of a run
the curves go to ``diffusion_curves.npz`` (:meth:`DiffusionObserver.save`), from which
``granflow analyse --diffusion`` draws the MSD and VACF figures.
"""
from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.diffusion import MSD, VACF, SamplingWarning
from ..frame import Frame, FrameBox
from .base import Observer


class DiffusionObserver(Observer):
    """Keeps positions and peculiar velocities during production; see the module docstring.

    Parameters: box edges ``L`` [m], σ [m], γ [1/s] (0 without shear), the run's
    ``sample_interval`` [s], and the ``[diffusion]`` settings.
    """

    name = "diffusion"
    #: the file written at the end of a run
    FILE = "diffusion_curves.npz"

    def __init__(self, L, sigma, shear_rate, sample_interval, msd_every=10,
                 vacf_particles=2000, vacf_samples=4000):
        self.L = np.asarray(L, float)
        self.sigma = sigma
        self.shear_rate = shear_rate
        self.sample_interval = sample_interval
        self.msd_every = int(msd_every)
        self.vacf_particles = int(vacf_particles)
        self.vacf_samples = int(vacf_samples)
        self.active = False
        self.msd_result = self.vacf_result = None  # of the last summary()
        self._reset()

    @classmethod
    def from_case(cls, case, run) -> DiffusionObserver | None:
        """Runs whose case enables ``[diffusion]``."""
        dif = case.diffusion
        if dif is None or not dif.enabled:
            return None
        return cls(case.L, case.sigma, case.shear_rate, run.intervals.sample, dif.msd_every,
                   dif.vacf_particles, vacf_samples=dif.vacf_samples)

    def _reset(self):
        self.k = 0
        self.t_first = None
        self.r, self.t_r, self.off = [], [], []
        self.C, self.t_v = [], []

    def start(self, t):
        """Forget what was kept and start keeping at production (``t`` [s]: the first sample on
        the grid is the next one).
        """
        self._reset()
        self.active = True

    def on_sample(self, frame):
        """Keep the positions (every ``msd_every`` grid samples) and the peculiar velocities
        C = v - γ(z - H/2) x̂ of the first ``vacf_particles`` particles (up to ``vacf_samples``
        samples) of a sample on the regular grid t_first + k·``sample_interval``; off-grid samples
        are skipped.
        """
        if not self.active:
            return
        t, r, v = frame.time, frame.positions, frame.velocities
        # Only samples on the regular grid t_first + k·dt count: a run also samples where a
        # phase or a collision target ends, and the FFT averages need a fixed interval.
        if self.t_first is None:
            self.t_first = t
        k = round((t - self.t_first) / self.sample_interval)
        t_grid = self.t_first + k * self.sample_interval
        if k < self.k or abs(t - t_grid) > 1e-9 * max(1.0, abs(t)):
            return
        self.k = k
        if self.k % self.msd_every == 0:
            self.r.append(np.array(r, dtype=float))
            self.t_r.append(t)
            self.off.append(frame.box.le_offset)
        self.k += 1
        if len(self.t_v) >= self.vacf_samples:
            return
        n = min(self.vacf_particles, len(v))
        C = np.array(v[:n], dtype=float)
        if self.shear_rate:
            C[:, 0] -= self.shear_rate * (r[:n, 2] - self.L[2] / 2)
        self.C.append(C)
        self.t_v.append(t)

    def summary(self, so_far: dict) -> dict:
        """Diffusion keys, from the collision time 1/f of the keys before (none without it)."""
        if not so_far.get("collision_rate"):
            return {}
        return self.diffusion_summary(1.0 / so_far["collision_rate"])

    def diffusion_summary(self, t_collision) -> dict:
        """D by MSD and Green–Kubo: ``D_msd_{x,y,z}``, ``D_gk_{x,y,z}``, ``D_exp_{x,y,z}``
        [m²/s] with ``_error``; with shear also ``D_star_*`` = D/(σ²γ). The curves behind them
        are kept for :meth:`save`.
        """
        out: dict[str, Any] = {}
        self.msd_result = self.vacf_result = None
        scale = self.sigma ** 2 * self.shear_rate if self.shear_rate else None

        def put(prefix, values, errors=None):
            for a, name in enumerate("xyz"):
                out[f"D_{prefix}_{name}"] = float(values[a])
                if errors is not None:
                    out[f"D_{prefix}_{name}_error"] = float(errors[a])
                if scale:
                    out[f"D_star_{prefix}_{name}"] = float(values[a] / scale)
                    if errors is not None:
                        out[f"D_star_{prefix}_{name}_error"] = float(errors[a] / scale)

        if len(self.t_r) >= 8:
            try:
                msd = MSD(self.sigma, t_collision=t_collision).compute(
                    [Frame(FrameBox(self.L, le_offset=o, shear_rate=self.shear_rate), r, time=t)
                     for r, t, o in zip(self.r, self.t_r, self.off, strict=True)])
                put("msd", msd.D, msd.D_err)
                out["msd_fit_window"] = msd.fit_window.tolist()
                self.msd_result = msd
            except ValueError as exc:
                out["msd_skipped"] = str(exc)
        if len(self.t_v) >= 20:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", SamplingWarning)
                try:
                    # C is already peculiar: a box at rest, positions unused (zero-size views)
                    vacf = VACF(self.sigma, t_collision=t_collision).compute(
                        [Frame(FrameBox(self.L), np.broadcast_to(0.0, C.shape), C, t)
                         for C, t in zip(self.C, self.t_v, strict=True)])
                except (ValueError, RuntimeError) as exc:
                    out["gk_skipped"] = str(exc)
                    return out
            put("gk", vacf.D_gk, vacf.D_gk_err)
            put("exp", vacf.D_exp, vacf.D_exp_err)
            out["vacf_a"] = vacf.a.tolist()
            out["vacf_b"] = vacf.b.tolist()
            out["vacf_sampling_ratio"] = vacf.sampling_ratio.tolist()
            out["vacf_warnings"] = [str(w.message) for w in caught]
            self.vacf_result = vacf
        return out

    def curves(self) -> dict:
        """The MSD and VACF curves of the last :meth:`summary` (arrays; empty if none):
        ``msd_lag`` (M,) [s], ``msd`` (M, 3) [m²], ``msd_fit_window`` (2,), ``msd_slope``,
        ``msd_intercept`` (3,); ``vacf_lag`` (K,) [s], ``vacf`` (K, 3) [m²/s²],
        ``vacf_integral`` (K, 3) [m²/s], ``vacf_a`` [m²/s²], ``vacf_b`` [1/s] (3,) with their block
        errors ``vacf_a_err``, ``vacf_b_err``, ``vacf_plateau`` (3, 2).
        """
        out: dict[str, Any] = {}
        m = self.msd_result
        if m is not None:
            out.update(msd_lag=m.lag_times, msd=m.msd, msd_fit_window=m.fit_window,
                       msd_slope=m.slope, msd_intercept=m.intercept, msd_D=m.D,
                       msd_D_err=m.D_err)
        v = self.vacf_result
        if v is not None:
            out.update(vacf_lag=v.lag_times, vacf=v.vacf, vacf_integral=v.running_integral,
                       vacf_a=v.a, vacf_b=v.b, vacf_a_err=v.a_err, vacf_b_err=v.b_err,
                       vacf_plateau=v.plateau_window, vacf_D=v.D_gk, vacf_D_err=v.D_gk_err)
        if out:
            out.update(sigma=self.sigma, shear_rate=self.shear_rate)
        return out

    def write_files(self, out_dir) -> list[Path]:
        """Write ``diffusion_curves.npz`` into ``out_dir`` when there are curves; returns the
        paths written (empty otherwise).
        """
        path = Path(out_dir) / self.FILE
        return [path] if self.save(path) else []

    def save(self, path) -> bool:
        """Write :meth:`curves` to ``path`` (.npz) for ``granflow analyse --diffusion``."""
        c = self.curves()
        if c:
            np.savez_compressed(path, **c)
        return bool(c)

    def state_dict(self) -> dict:
        """Whether production has started and everything kept so far: the grid index, the
        positions (M, N, 3) [m] with their times and Lees–Edwards offsets, the peculiar
        velocities (K, n, 3) [m/s] with their times; arrays go into the checkpoint as datasets,
        so a resumed run measures MSD and VACF over the whole production, as unbroken.
        """
        d: dict[str, Any] = {"active": self.active, "k": self.k, "t_first": self.t_first,
                             "t_r": list(self.t_r), "off": list(self.off),
                             "t_v": list(self.t_v)}
        if self.r:
            d["r"] = np.stack(self.r)
        if self.C:
            d["C"] = np.stack(self.C)
        return d

    def load_state(self, d: dict) -> None:
        """Restore the state written by :meth:`state_dict` (a checkpoint written before the
        record was kept restores only whether production had started, with an empty record).
        """
        self.active = d.get("active", False)
        self._reset()
        if "k" not in d:
            return
        self.k, self.t_first = int(d["k"]), d["t_first"]
        self.t_r, self.off, self.t_v = list(d["t_r"]), list(d["off"]), list(d["t_v"])
        self.r = list(np.asarray(d["r"], float)) if "r" in d else []
        self.C = list(np.asarray(d["C"], float)) if "C" in d else []
