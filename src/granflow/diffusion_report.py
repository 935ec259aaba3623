"""``granflow analyse DIR --diffusion``: self-diffusion of a run three ways (SPEC §7).

* MSD (Einstein) from the production frames, fitted over t ≥ 10 t_col (:class:`analysis.MSD`);
* Green–Kubo from the frames' velocities when they are sampled finely enough (interval ≤ t_col/5,
  :class:`analysis.VACF`); otherwise it is reported as not measurable, with the reason;
* nonequilibrium labelling from the run's on-the-fly record (a case with ``[labelling]``).

Writes ``figures/msd.png``, ``figures/vacf.png``, ``figures/labelling.png`` (what applies),
``diffusion.json``, and adds ``D_star_msd_z``, ``D_star_gk_z``, ``D_star_labelling`` (each with
an ``_error`` from block averages) to ``summary.json``.
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from . import plots
from .analysis import MSD, RunData
from .analysis.diffusion import VACF, SamplingWarning


def analyse_diffusion(run_dir) -> dict:
    run_dir = Path(run_dir)
    figdir = run_dir / "figures"
    figdir.mkdir(exist_ok=True)
    out: dict = {"figures": {}}
    with RunData(run_dir) as run:
        case = run.case
        s = run.summary
        gamma = case.apparent_shear_rate
        rate = s.get("collision_rate")
        t_col = 1.0 / rate if rate else None
        prod = run.frame_indices("production")
        times = run.frame_times[prod]
        title = f"{case.name}:"
        if len(prod) >= 8 and t_col is not None and not case.walls:
            r = np.stack([run.frame(int(k), ("position",)) for k in prod])
            offsets = np.array([run.le_offset(int(k)) for k in prod])
            try:
                msd = MSD(case.L, case.sigma, case.shear_rate, t_collision=t_col).compute(
                    r, times, offsets)
                out["D_star_msd"] = msd.D_star.tolist()
                out["D_star_msd_error"] = msd.D_star_err.tolist()
                out["msd_fit_window"] = msd.fit_window.tolist()
                out["figures"]["msd"] = _msd_figure(msd, figdir / "msd.png", title)
            except ValueError as exc:
                out["msd_skipped"] = str(exc)
            dt = float(np.median(np.diff(times)))
            if dt <= t_col / 5:
                v = np.stack([run.frame(int(k), ("velocity",)) for k in prod])
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", SamplingWarning)
                    vacf = VACF(case.L, case.sigma, case.shear_rate, t_collision=t_col).compute(
                        v, times, r)
                out["D_star_gk"] = vacf.D_star.tolist()
                out["figures"]["vacf"] = plots.vacf_figure(vacf, figdir / "vacf.png", title) \
                    if hasattr(plots, "vacf_figure") else None
            else:
                out["gk_skipped"] = (f"frames every {dt:.3g} s > t_col/5 = {t_col / 5:.3g} s: "
                                     "set [run] frame_interval smaller for Green–Kubo")
        lab = s.get("labelling")
        if lab:
            out["labelling"] = lab
            out["figures"]["labelling"] = _labelling_figure(lab, figdir / "labelling.png", title)
    keys = {}
    if "D_star_msd" in out:
        keys["D_star_msd_z"] = out["D_star_msd"][2]
        keys["D_star_msd_z_error"] = out["D_star_msd_error"][2]
    if "D_star_gk" in out:
        keys["D_star_gk_z"] = out["D_star_gk"][2]
    if lab:
        keys["D_star_labelling"] = s.get("D_star_labelling")
        keys["D_star_labelling_error"] = s.get("D_star_labelling_error")
    out.update(keys)
    out["figures"] = {k: str(Path(v).relative_to(run_dir)) for k, v in out["figures"].items() if v}
    (run_dir / "diffusion.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        summ = json.loads(summary_path.read_text())
        summ.update(keys)
        summary_path.write_text(json.dumps(summ, indent=2) + "\n")
    return out


def _msd_figure(msd, path, title):
    plt = plots._plt()
    fig, ax = plt.subplots(figsize=(6, 3.8))
    t = msd.lag_times
    for a, name in enumerate(("x (peculiar)", "y", "z")):
        ax.plot(t, msd.msd[:, a], label=f"MSD {name}")
    w0, w1 = msd.fit_window
    tt = np.linspace(w0, w1, 50)
    ax.plot(tt, msd.slope[2] * tt + msd.intercept[2], "k--", lw=1,
            label=f"fit z: D* = {msd.D_star[2]:.3f} ± {msd.D_star_err[2]:.3f}")
    ax.axvspan(w0, w1, color="0.9", zorder=0)
    ax.set_xlabel("lag [s]")
    ax.set_ylabel("MSD [m²]")
    ax.legend(fontsize=8)
    ax.set_title(f"{title} mean-square displacement")
    return plots._save(fig, path, plt)


def _labelling_figure(lab, path, title):
    plt = plots._plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    z = np.asarray(lab["z"])
    for k, p in enumerate(lab["p"]):
        c = np.asarray(lab["concentration"][k])
        line, = axes[0].plot(c, z, "o", label=f"p = {p:g}: D* = {lab['D_star'][k]:.3f}")
        fit = np.polyfit(z, c, 1)
        axes[0].plot(np.polyval(fit, z), z, "-", color=line.get_color(), lw=1)
        u = np.asarray(lab["velocity"][k], float)
        axes[1].plot(u, z, "o", color=line.get_color(), label=f"p = {p:g}")
        a1, a2, zs = lab["hyperbolic"][k]
        if all(map(math.isfinite, (a1, a2, zs))):
            zz = np.linspace(z.min(), z.max(), 100)
            axes[1].plot(a1 + a2 / (zz - zs), zz, "-", color=line.get_color(), lw=1)
    axes[0].set_xlabel("labelled number density C_L [1/m³]")
    axes[0].set_ylabel("z [m]")
    axes[0].legend(fontsize=8)
    axes[0].set_title("concentration, linear fits")
    axes[1].set_xlabel("labelled mean velocity u_z,L [m/s]")
    axes[1].set_title("velocity, fits a1 + a2/(z - z0*)")
    axes[1].legend(fontsize=8)
    fig.suptitle(f"{title} nonequilibrium labelling (SPEC §7.2)")
    return plots._save(fig, path, plt)
