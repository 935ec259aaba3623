"""``granflow analyse DIR --diffusion``: self-diffusion of a run three ways (docs/physics.md §7).

* MSD (Einstein) fitted over t ≥ 10 t_col (:class:`analysis.MSD`), and
* Green–Kubo (:class:`analysis.VACF`), each from the production frames when there are enough
  of them (the VACF needs frames every ≤ t_col/5), else from the curves a ``[diffusion]`` run
  measured on the fly (``diffusion_curves.npz``); otherwise reported as not measurable, with
  the reason;
* nonequilibrium labelling from the run's on-the-fly record (a case with ``[labelling]``).

A mixture (``[particles] species``) also gets the MSD and D of each species alone
(docs/physics.md §7.3) from the frames: ``D_species_msd`` (S, 3) with errors,
``figures/msd_species.png``, and for an elastic periodic box the Chapman–Enskog tracer D_s of
(7.3.1) beside them (``D_species_enskog``).

Writes ``figures/msd.png``, ``figures/vacf.png``, ``figures/labelling.png`` (what applies),
``diffusion.json``, and adds ``D_msd_z``, ``D_gk_z`` [m²/s], under shear ``D_star_msd_z``,
``D_star_gk_z``, and ``D_star_labelling`` (each with an ``_error`` from block averages) to
``summary.json``.
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from ..analysis import MSD
from ..analysis.diffusion import VACF, SamplingWarning
from ..io.run_folder import RunFolder
from . import figures


def analyse_diffusion(run_dir) -> dict:
    """Measure the self-diffusion of the run in ``run_dir`` three ways; see the module docstring.

    Writes the figures into ``run_dir/figures``, ``diffusion.json``, and the headline keys into
    ``summary.json``.

    Returns
    -------
    dict
        What ``diffusion.json`` holds: D by MSD and Green–Kubo [m²/s] (3,) with errors (and D* under
        shear), the labelling D*, the figure paths under ``"figures"``, and ``*_skipped`` reasons for
        what could not be measured.
    """
    run_dir = Path(run_dir)
    figdir = run_dir / "figures"
    figdir.mkdir(exist_ok=True)
    out: dict = {"figures": {}}
    with RunFolder(run_dir) as run:
        case = run.case
        s = run.summary
        rate = s.get("collision_rate")
        t_col = 1.0 / rate if rate else None
        prod = run.frame_indices("production")
        times = run.frame_times[prod]
        title = f"{case.name}:"
        gamma = case.shear_rate
        if len(prod) >= 8 and t_col is not None and not case.walled:
            frames = list(run.frames(prod, ("position",)))
            try:
                msd = MSD(case.sigma, t_collision=t_col,
                          species=run.species if case.mixture else None).compute(frames)
                out["source_msd"] = "frames"
                out["D_msd"], out["D_msd_error"] = msd.D.tolist(), msd.D_err.tolist()
                out["msd_fit_window"] = msd.fit_window.tolist()
                out["figures"]["msd"] = msd_figure(
                    msd.lag_times, msd.msd, msd.fit_window, msd.slope, msd.intercept, msd.D,
                    msd.D_err, case.sigma, gamma, figdir / "msd.png", title)
                if case.mixture:
                    out.update(_species_diffusion(case, s, msd))
                    out["figures"]["msd_species"] = msd_species_figure(
                        msd.lag_times, msd.msd_species, msd.fit_window, msd.D_species,
                        out["species"], case.sigma, gamma, figdir / "msd_species.png", title)
            except ValueError as exc:
                out["msd_skipped"] = str(exc)
            dt = float(np.median(np.diff(times)))
            if dt <= t_col / 5:
                frames = list(run.frames(prod, ("position", "velocity")))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", SamplingWarning)
                    vacf = VACF(case.sigma, t_collision=t_col).compute(frames)
                out["source_gk"] = "frames"
                out["D_gk"], out["D_gk_error"] = vacf.D_gk.tolist(), vacf.D_gk_err.tolist()
                out["figures"]["vacf"] = vacf_figure(
                    vacf.lag_times, vacf.vacf, vacf.running_integral, vacf.a, vacf.b,
                    vacf.plateau_window, vacf.D_gk, case.sigma, gamma, figdir / "vacf.png",
                    title)
            else:
                out["gk_skipped"] = (f"frames every {dt:.3g} s > t_col/5 = {t_col / 5:.3g} s: "
                                     "set [run] frame_interval smaller, or [diffusion] "
                                     "enabled = true to measure on the fly")
        curves_path = run_dir / "diffusion_curves.npz"
        if curves_path.exists():
            with np.load(curves_path) as c:
                if "msd" in c and "D_msd" not in out:
                    out["source_msd"] = "on the fly ([diffusion])"
                    out["D_msd"], out["D_msd_error"] = c["msd_D"].tolist(), c["msd_D_err"].tolist()
                    out["msd_fit_window"] = c["msd_fit_window"].tolist()
                    out["figures"]["msd"] = msd_figure(
                        c["msd_lag"], c["msd"], c["msd_fit_window"], c["msd_slope"],
                        c["msd_intercept"], c["msd_D"], c["msd_D_err"], case.sigma, gamma,
                        figdir / "msd.png", title)
                if "vacf" in c and "D_gk" not in out:
                    out.pop("gk_skipped", None)
                    out["source_gk"] = "on the fly ([diffusion])"
                    out["D_gk"], out["D_gk_error"] = c["vacf_D"].tolist(), c["vacf_D_err"].tolist()
                    out["figures"]["vacf"] = vacf_figure(
                        c["vacf_lag"], c["vacf"], c["vacf_integral"], c["vacf_a"], c["vacf_b"],
                        c["vacf_plateau"], c["vacf_D"], case.sigma, gamma, figdir / "vacf.png",
                        title)
        lab = s.get("labelling")
        if lab:
            out["labelling"] = lab
            out["figures"]["labelling"] = _labelling_figure(lab, figdir / "labelling.png", title)
    keys = {}
    scale = case.sigma ** 2 * gamma if gamma else None
    for method in ("msd", "gk"):
        if f"D_{method}" in out:
            keys[f"D_{method}_z"] = out[f"D_{method}"][2]
            keys[f"D_{method}_z_error"] = out[f"D_{method}_error"][2]
            if scale:
                keys[f"D_star_{method}_z"] = out[f"D_{method}"][2] / scale
                keys[f"D_star_{method}_z_error"] = out[f"D_{method}_error"][2] / scale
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


def _species_diffusion(case, summary: dict, msd) -> dict:
    """The per-species D of a mixture's MSD (docs/physics.md §7.3) for ``diffusion.json``:
    names, D and its error (S, 3) [m²/s], the direction mean (S,), D* under shear (scaled by
    the mean σ̄ as every D* of the run) and, for an elastic periodic box, the Chapman–Enskog
    tracer D_s of (7.3.1) at the run's T (k T = m̄ T).
    """
    names = [str(sp["name"]) for sp in case.particles.species]
    out: dict = {"species": names, "D_species_msd": msd.D_species.tolist(),
                 "D_species_msd_error": msd.D_species_err.tolist(),
                 "D_species_msd_mean": np.mean(msd.D_species, axis=1).tolist()}
    gamma = case.shear_rate
    if gamma:
        out["D_star_species_msd_z"] = (msd.D_species[:, 2] / (case.sigma ** 2 * gamma)).tolist()
    T = summary.get("T")
    if not gamma and not case.walled and case.collision.e0 >= 1.0 and T:
        from ..theory.mixture import enskog_tracer_diffusion

        sp = case.particles.species
        d = np.array([x["diameter"] for x in sp])
        m = np.array([x["density"] for x in sp]) * math.pi * d ** 3 / 6
        out["D_species_enskog"] = enskog_tracer_diffusion(
            case.particles.phi, d, [x["fraction"] for x in sp], m, case.mass * T).tolist()
    return out


def msd_species_figure(lag, msd_species, window, D_species, names, sigma, gamma, path, title):
    """MSD along z of each species alone (:attr:`granflow.analysis.MSD.msd_species`) in its
    species colour, with the slope 2D_s over the fit window (dashed).
    """
    fig, ax = figures.figure(figsize=(6, 3.8))
    w0, w1 = window
    for k, name in enumerate(names):
        c = figures.species_color(k)
        m = msd_species[k, :, 2]
        ax.plot(lag, m, color=c, label=f"{name}: D = {D_species[k, 2]:.4g} m²/s"
                + (f" (D* = {D_species[k, 2] / (sigma ** 2 * gamma):.3f})" if gamma else ""))
        sel = (lag >= w0) & (lag <= w1)
        if sel.any():
            tt = lag[sel]
            icpt = float(np.mean(m[sel] - 2 * D_species[k, 2] * tt))
            ax.plot(tt, 2 * D_species[k, 2] * tt + icpt, "--", color=c, lw=1)
    ax.axvspan(w0, w1, color="0.9", zorder=0)
    ax.set_xlabel("lag [s]")
    ax.set_ylabel("MSD along z [m²]")
    ax.legend(fontsize=8)
    ax.set_title(f"{title} mean-square displacement per species")
    return figures.save(fig, path)


def _d_label(D, D_err, sigma, gamma):
    """'D* = … ± …' under shear, else 'D = … ± … m²/s'."""
    if gamma:
        return f"D* = {D / (sigma ** 2 * gamma):.3f} ± {D_err / (sigma ** 2 * gamma):.3f}"
    return f"D = {D:.4g} ± {D_err:.2g} m²/s"


def msd_figure(lag, msd, window, slope, intercept, D, D_err, sigma, gamma, path, title):
    """MSD per direction (peculiar x, y, z) with the linear fit of z over its window
    (thesis Fig. 4.4 style). Arrays as :class:`granflow.analysis.MSD` returns them.
    """
    fig, ax = figures.figure(figsize=(6, 3.8))
    for a, name in enumerate(("x (peculiar)" if gamma else "x", "y", "z")):
        ax.plot(lag, msd[:, a], label=f"MSD {name}")
    w0, w1 = window
    tt = np.linspace(w0, w1, 50)
    ax.plot(tt, slope[2] * tt + intercept[2], "k--", lw=1,
            label=f"fit z: {_d_label(D[2], D_err[2], sigma, gamma)}")
    ax.axvspan(w0, w1, color="0.9", zorder=0)
    ax.set_xlabel("lag [s]")
    ax.set_ylabel("MSD [m²]")
    ax.legend(fontsize=8)
    ax.set_title(f"{title} mean-square displacement")
    return figures.save(fig, path)


def vacf_figure(lag, vacf, integral, a, b, plateau, D_gk, sigma, gamma, path, title):
    """VACF per direction with its exponential fit a·e^(−bt) (thesis Figs. 4.5–4.6 style),
    and the running Green–Kubo integral with the plateau window it is averaged over.
    Arrays as :class:`granflow.analysis.VACF` returns them.
    """
    fig, axes = figures.figure(1, 2, figsize=(10, 3.8))
    for j, name in enumerate("xyz"):
        c = vacf[:, j]
        line, = axes[0].plot(lag, c / c[0], label=f"{name}" + (" (peculiar)" if j == 0 and gamma else ""))
        if np.isfinite(a[j]) and np.isfinite(b[j]):
            axes[0].plot(lag, a[j] * np.exp(-b[j] * lag) / c[0], "--", lw=1,
                         color=line.get_color(),
                         label=f"fit {name}: a = {a[j]:.3g}, b = {b[j]:.3g} 1/s")
        scale = sigma ** 2 * gamma if gamma else 1.0
        axes[1].plot(lag, integral[:, j] / scale, color=line.get_color(),
                     label=f"{name}: {D_gk[j] / scale:.4g}")
        axes[1].axvspan(*plateau[j], color=line.get_color(), alpha=0.08, zorder=0)
    axes[0].axhline(0.0, color="0.5", lw=0.5)
    axes[0].set_xlim(0, min(lag[-1], 6.0 / np.nanmin(b)) if np.isfinite(np.nanmin(b)) else None)
    axes[0].set_xlabel("lag [s]")
    axes[0].set_ylabel("⟨C(0)C(t)⟩ / ⟨C²⟩")
    axes[0].legend(fontsize=7)
    axes[0].set_title("velocity autocorrelation, exponential fits")
    axes[1].set_xlabel("lag [s]")
    axes[1].set_ylabel("∫⟨C(0)C(s)⟩ds" + (" / (σ²γ)" if gamma else " [m²/s]"))
    axes[1].legend(fontsize=7, title="plateau (shaded window)")
    axes[1].set_title("Green–Kubo running integral")
    fig.suptitle(f"{title} Green–Kubo (thesis eq. 3.28)")
    return figures.save(fig, path)


def _labelling_figure(lab, path, title):
    fig, axes = figures.figure(1, 2, figsize=(10, 3.8))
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
    fig.suptitle(f"{title} nonequilibrium labelling (docs/physics.md §7.2)")
    return figures.save(fig, path)
