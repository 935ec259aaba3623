"""Figures (matplotlib, Agg backend, PNG): the helpers every figure of granflow is made and
written with (:func:`figure`, :func:`save`), and the figures of a run folder and its analyses.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

__all__ = ["figure", "save", "run_figures", "temperature_history", "profiles_figure",
           "rdf_figure", "order_series_figure", "snapshot_yz", "velocity_field", "view3d",
           "wall_stress_figure", "stress_pdf_figure", "scalogram_figure", "species_color",
           "species_profiles_figure", "partial_rdf_figure", "pair_collisions_figure",
           "species_order_figure", "scaled_rdf_figure"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure(nrows: int = 1, ncols: int = 1, **kwargs):
    """A new figure and its axes on the non-interactive Agg backend (no display needed):
    ``matplotlib.pyplot.subplots(nrows, ncols, **kwargs)``, so ``figsize``, ``sharex``,
    ``sharey``, ``squeeze``, ``subplot_kw`` (e.g. ``{"projection": "3d"}``), ``gridspec_kw`` and
    ``constrained_layout`` work as there. Returns ``(fig, ax)``, or ``(fig, axes)`` for a grid.
    Write it with :func:`save`.
    """
    return _pyplot().subplots(nrows, ncols, **kwargs)


def save(fig, path, dpi: int = 110, tight: bool = True) -> Path:
    """Write ``fig`` as a PNG at ``path`` (parent folders created) and close it; return the path.

    The layout is tightened first (``tight=False`` keeps it as drawn, e.g. for a colorbar shared
    by several axes; a figure made with ``constrained_layout=True`` keeps its own layout).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if tight and fig.get_layout_engine() is None:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _pyplot().close(fig)
    return path


def run_figures(run_dir) -> list[Path]:
    """Write figures/temperature.png, figures/profiles.png and figures/snapshot.png."""
    from ..analysis import SliceProfiles
    from ..config import Case

    run_dir = Path(run_dir)
    case = Case.from_file(run_dir / "case.toml")
    figdir = run_dir / "figures"
    figdir.mkdir(exist_ok=True)
    out = []
    with h5py.File(run_dir / "run.h5", "r") as f:
        obs = f["observables"]
        t = obs["temperature/time"][:]
        T = obs["temperature/value"][:]
        pos = f["particles/all/position/value"]
        last_r = pos[pos.shape[0] - 1]
    prof = SliceProfiles.from_run(run_dir, check=False)  # production frames, slice_count slices

    fig, ax = figure(figsize=(6, 4))
    temperature_history(ax, t, T, case.sigma, case.shear_rate)
    ax.set_title(f"{case.name}: granular temperature")
    out.append(save(fig, figdir / "temperature.png", dpi=120))

    gamma = case.shear_rate
    z = prof.z / case.L[2]
    fig, axes = figure(1, 3, figsize=(11, 4), sharey=True)
    axes[0].errorbar(prof.phi, z, xerr=prof.phi_std, fmt="o-", ms=3)
    axes[0].set_xlabel(r"$\phi$")
    axes[0].set_ylabel("z / H")
    axes[1].errorbar(prof.velocity[:, 0], z, xerr=prof.velocity_std[:, 0], fmt="o-", ms=3)
    if gamma:
        zz = np.linspace(0, 1, 3)
        axes[1].plot(gamma * (zz - 0.5) * case.L[2], zz, "k--", label=r"$\gamma(z - H/2)$")
        axes[1].legend()
    axes[1].set_xlabel(r"$u_x$ [m/s]")
    Tc = prof.temperature_components
    for j, lab in enumerate("xyz"):
        axes[2].plot(Tc[:, j], z, "o-", ms=3, label=f"$T_{lab}$")
    axes[2].set_xlabel(r"T [m$^2$/s$^2$]")
    axes[2].legend()
    fig.suptitle(f"{case.name}: slice profiles, mean of {prof.n_frames} frames")
    out.append(save(fig, figdir / "profiles.png", dpi=120))

    fig, ax = figure(figsize=(5, 5))
    size = (72 * 4.5 * case.sigma / case.L[1]) ** 2 / 4
    if not case.sized:
        ax.scatter(last_r[:, 1], last_r[:, 2], s=size, alpha=0.3, lw=0)
    else:  # each sphere at its own size; a mixture's species in their colours
        s = size * (case.diameters() / case.sigma) ** 2
        sp = case.species_of_particles()
        names = ([str(x["name"]) for x in case.particles.species] if case.mixture
                 else [None])
        for k, name in enumerate(names):
            m = sp == k
            ax.scatter(last_r[m, 1], last_r[m, 2], s=s[m], alpha=0.3, lw=0,
                       c=species_color(k), label=name)
        if case.mixture:
            ax.legend(fontsize=8, loc="upper right")
    ax.set_xlim(0, case.L[1])
    ax.set_ylim(0, case.L[2])
    ax.set_aspect("equal")
    ax.set_xlabel("y [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{case.name}: centres projected on the y-z plane")
    out.append(save(fig, figdir / "snapshot.png", dpi=120))
    return out


# --- analysis figures (granflow analyse) --------------------------------------------------------
def temperature_history(ax, t, T, sigma, gamma, star_label=r"$T^* = T/(\sigma\gamma)^2$"):
    """Plot the granular temperature T(t) on ``ax``: as T* against t* = γt under shear
    (``gamma`` ≠ 0), in SI units otherwise.
    """
    if gamma:
        ax.plot(t * gamma, T / (sigma * gamma) ** 2)
        ax.set_xlabel(r"$t^* = \gamma t$")
        ax.set_ylabel(star_label)
    else:
        ax.plot(t, T)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(r"T [m$^2$/s$^2$]")


def profiles_figure(prof, path, collisions=None, title="", shear_rate=0.0, H=None):
    """Slice profiles with fluctuation bars (±1 standard deviation of the per-frame profiles),
    in the style of the thesis's Fig. 4.1: φ, u_x, T_j and, if ``collisions`` (a
    CollisionProfiles) is given, Γ* and mean e, all against z/H.
    """
    H = H or prof.box.L[2]
    z = prof.z / H
    n = 3 + (2 if collisions is not None else 0)
    # many slices: light bars so the profile itself stays readable
    style = dict(fmt="o-", ms=3, capsize=2) if prof.n_slices <= 40 else dict(
        fmt=".-", ms=2, lw=0.8, elinewidth=0.4, capsize=0, ecolor="0.7")
    fig, axes = figure(1, n, figsize=(3.0 * n, 4), sharey=True)
    axes[0].errorbar(prof.phi, z, xerr=prof.phi_std, **style)
    axes[0].set_xlabel(r"$\phi$")
    axes[0].set_ylabel("z / H")
    axes[1].errorbar(prof.velocity[:, 0], z, xerr=prof.velocity_std[:, 0], **style)
    if shear_rate:
        zz = np.linspace(0, 1, 3)
        axes[1].plot(shear_rate * (zz - 0.5) * H, zz, "k--", label=r"$\gamma(z - H/2)$")
        axes[1].legend(fontsize=8)
    axes[1].set_xlabel(r"$u_x$ [m/s]")
    Tc = prof.temperature_components
    Ts = prof.temperature_components_std
    for j, lab in enumerate("xyz"):
        axes[2].errorbar(Tc[:, j], z, xerr=Ts[:, j], **style, label=f"$T_{lab}$")
    axes[2].set_xlabel(r"T [m$^2$/s$^2$]")
    axes[2].legend(fontsize=8)
    if collisions is not None:
        zc = collisions.z / H
        axes[3].errorbar(collisions.gamma_star, zc, xerr=collisions.gamma_star_std, **style)
        axes[3].set_xlabel(r"$\Gamma^*$")
        axes[4].errorbar(collisions.mean_e, zc, xerr=collisions.mean_e_std, **style)
        axes[4].set_xlabel(r"mean $e$")
    fig.suptitle(f"{title} slice profiles, {prof.n_frames} frames (bars: ±1 s.d.)")
    return save(fig, path)


def rdf_figure(rdf, path, comparison=None, title=""):
    """g(r) against r/σ with the extrapolated contact value and the g0 forms of
    docs/physics.md §5.
    """
    fig, ax = figure(figsize=(6, 4))
    x = rdf.bin_centers / rdf.sigma
    ax.plot(x, rdf.rdf, "-", lw=1)
    ax.axhline(1.0, color="0.6", lw=0.8)
    if comparison:
        ax.plot([1.0], [comparison["measured"]], "ko", label=f"g(σ⁺) = {comparison['measured']:.3f}")
        for name, mk in (("carnahan-starling", "s"), ("goldshtein", "^"), ("lun-savage", "v"),
                         ("ma-ahmadi", "d")):
            val = comparison.get(name)
            if val is not None:
                ax.plot([1.0], [val], mk, mfc="none", label=f"{name} {val:.3f}")
        ax.legend(fontsize=8)
    ax.set_xlabel(r"$r/\sigma$")
    ax.set_ylabel(r"$g(r)$")
    ax.set_xlim(0, x[-1])
    ax.set_title(f"{title} radial distribution, {rdf.n_frames} frames")
    return save(fig, path)


def order_series_figure(t, Q, path, l=6, title="", shear_rate=0.0, label=None):
    """Q_l against t (or t* = γt) with the fcc and random-gas levels for reference."""
    fig, ax = figure(figsize=(6, 3.5))
    ax.plot(t * shear_rate if shear_rate else t, Q, "-", lw=1, label=label)
    _order_axes(ax, l, shear_rate, f"$Q_{{{l}}}$", f"{title} bond order Q{l} over time")
    return save(fig, path)


def _order_axes(ax, l, shear_rate, ylabel, title):
    """Axes of a Q_l time series: the fcc level (Q6 = 0.57452), t or t* = γt, legend, title."""
    if l == 6:
        ax.axhline(0.57452, color="0.5", ls="--", lw=0.8, label="fcc 0.575")
    ax.set_xlabel(r"$t^* = \gamma t$" if shear_rate else "t [s]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.set_title(title)


def _marker_size(ax, fig, sigma, extent):
    """Marker size (points²) for a circle of diameter σ in data units along an axis of length
    ``extent`` drawn in the axes' width.
    """
    width_in = ax.get_position().width * fig.get_figwidth()
    d_pt = 72.0 * width_in * sigma / extent
    return d_pt ** 2


def species_color(k: int) -> str:
    """The colour of species ``k`` in every figure of a mixture (matplotlib's cycle C0, C1, …)."""
    return f"C{int(k) % 10}"


def snapshot_yz(r, L, sigma, path, x_range=None, labels=None, title="", color=None,
                diameters=None, species=None, names=None):
    """Centres projected on the y–z plane: the whole box, a layer ``x_range`` = (x0, x1), and/or
    a labelled subset (``labels``: boolean (N,) drawn in colour over the rest in grey).

    Spheres of several sizes: ``diameters`` (N,) [m] draws each disc at its own diameter (else
    all at ``sigma``); ``species`` (N,) int colours each species in :func:`species_color`, with
    a legend of ``names``.
    """
    r = np.asarray(r)
    sel = np.ones(len(r), bool)
    if x_range is not None:
        sel &= (r[:, 0] >= x_range[0]) & (r[:, 0] < x_range[1])
    fig, ax = figure(figsize=(5, 5 * L[2] / L[1] if L[2] <= 2 * L[1] else 10))
    ax.set_xlim(0, L[1])
    ax.set_ylim(0, L[2])
    ax.set_aspect("equal")
    s = _marker_size(ax, fig, sigma, L[1])
    if diameters is not None:
        # marker area scales with the square of each sphere's own diameter
        s = s * (np.asarray(diameters, float) / sigma) ** 2
    if labels is None and species is not None:
        sp = np.asarray(species)
        for k in range(int(sp.max()) + 1):
            m = sel & (sp == k)
            name = names[k] if names is not None else str(k)
            ax.scatter(r[m, 1], r[m, 2], s=s[m] if np.ndim(s) else s, c=species_color(k),
                       alpha=0.45, lw=0, label=f"{name} ({int(m.sum())})")
        ax.legend(fontsize=8, loc="upper right", markerscale=0.5)
    elif labels is None:
        c = color[sel] if color is not None else "C0"
        ax.scatter(r[sel, 1], r[sel, 2], s=s[sel] if np.ndim(s) else s, c=c, alpha=0.4, lw=0)
    elif np.ndim(s):
        lab = np.asarray(labels, bool)
        ax.scatter(r[sel & ~lab, 1], r[sel & ~lab, 2], s=s[sel & ~lab], c="0.75", alpha=0.3,
                   lw=0)
        ax.scatter(r[sel & lab, 1], r[sel & lab, 2], s=s[sel & lab], c="C3", alpha=0.8, lw=0,
                   label=f"labelled ({int((sel & lab).sum())})")
        ax.legend(fontsize=8, loc="upper right")
    else:
        lab = np.asarray(labels, bool)
        ax.scatter(r[sel & ~lab, 1], r[sel & ~lab, 2], s=s, c="0.75", alpha=0.3, lw=0)
        ax.scatter(r[sel & lab, 1], r[sel & lab, 2], s=s, c="C3", alpha=0.8, lw=0,
                   label=f"labelled ({int((sel & lab).sum())})")
        ax.legend(fontsize=8, loc="upper right")
    ax.set_xlabel("y [m]")
    ax.set_ylabel("z [m]")
    what = "" if x_range is None else f", layer {x_range[0]:.3g} ≤ x < {x_range[1]:.3g}"
    ax.set_title(f"{title} y–z projection{what} ({int(sel.sum())} particles)", fontsize=9)
    return save(fig, path)


def velocity_field(r, v, L, path, n=(16, 16), shear_rate=0.0, title=""):
    """Mean velocity (u_x, u_z) on an x–z grid (averaged over y) as arrows, coloured by u_x."""
    r = np.asarray(r)
    v = np.asarray(v)
    nx, nz = n
    ix = np.clip((r[:, 0] / L[0] * nx).astype(int), 0, nx - 1)
    iz = np.clip((r[:, 2] / L[2] * nz).astype(int), 0, nz - 1)
    k = ix * nz + iz
    cnt = np.bincount(k, minlength=nx * nz)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = np.bincount(k, v[:, 0], nx * nz) / cnt
        uz = np.bincount(k, v[:, 2], nx * nz) / cnt
    X, Z = np.meshgrid((np.arange(nx) + 0.5) * L[0] / nx, (np.arange(nz) + 0.5) * L[2] / nz,
                       indexing="ij")
    fig, ax = figure(figsize=(6, 5))
    q = ax.quiver(X.ravel(), Z.ravel(), ux, uz, ux, cmap="coolwarm")
    fig.colorbar(q, ax=ax, label=r"$u_x$ [m/s]")
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[2])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{title} velocity field (mean over y)", fontsize=9)
    return save(fig, path)


def view3d(r, L, sigma, path, title="", color=None, max_points=20000, diameters=None,
           species=None, names=None):
    """3D scatter of the centres, coloured by z (or ``color``); with ``species`` (N,) int each
    species in its :func:`species_color` (legend from ``names``), with ``diameters`` (N,) [m]
    each point sized by its sphere.
    """
    r = np.asarray(r)
    idx = np.arange(len(r))
    if len(r) > max_points:
        idx = np.random.default_rng(0).choice(len(r), max_points, replace=False)
    fig, ax = figure(figsize=(6, 6), subplot_kw={"projection": "3d"})
    s = max(1.0, (200 * sigma / max(L)) ** 2)
    if diameters is not None:
        s = np.maximum(1.0, (200 * np.asarray(diameters, float)[idx] / max(L)) ** 2)
    if species is not None:
        sp = np.asarray(species)[idx]
        for k in range(int(sp.max()) + 1):
            m = sp == k
            ax.scatter(r[idx[m], 0], r[idx[m], 1], r[idx[m], 2], c=species_color(k),
                       s=s[m] if np.ndim(s) else s, depthshade=True, lw=0,
                       label=names[k] if names is not None else str(k))
        ax.legend(fontsize=8, loc="upper left")
    else:
        c = r[idx, 2] if color is None else np.asarray(color)[idx]
        ax.scatter(r[idx, 0], r[idx, 1], r[idx, 2], c=c, s=s, cmap="viridis", depthshade=True,
                   lw=0)
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[1])
    ax.set_zlim(0, L[2])
    ax.set_box_aspect(tuple(L))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(f"{title} 3D view", fontsize=9)
    return save(fig, path)


def wall_stress_figure(ws, path, title="", star=True):
    """S_j(t) of each wall (S* if a shear rate was given) and the friction ratios."""
    S = ws.stress_star if (star and ws.shear_rate) else ws.stress
    fig, axes = figure(2, 1, figsize=(7, 5), sharex=True)
    for a, w in enumerate(ws.walls):
        for j, lab in enumerate("xyz"):
            axes[0].plot(ws.times, S[a, :, j], lw=0.8, label=f"wall {w}: $S_{lab}$")
        fr = ws.friction_series[a]
        axes[1].plot(ws.times, fr[:, 0], lw=0.8, label=f"wall {w}: $S_x/S_z$")
        axes[1].plot(ws.times, fr[:, 1], lw=0.8, label=f"wall {w}: $S_y/S_z$")
    axes[0].set_ylabel("$S^*_j$" if (star and ws.shear_rate) else "$S_j$ [Pa]")
    axes[1].set_ylabel("friction ratio")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(fontsize=7, ncol=3)
    axes[0].set_title(f"{title} wall stress at {ws.sample_rate:g} Hz", fontsize=9)
    return save(fig, path)


def stress_pdf_figure(pdf, path, title=""):
    """Histogram of a stress signal on a log density axis with the whole-PDF Gaussian and
    exponential fits (solid) and the tail fits above the threshold (dashed); ``pdf`` is a
    computed :class:`granflow.analysis.StressPDF`.
    """
    c, d = pdf.bin_centers, pdf.density
    e = pdf.bin_edges
    s = np.linspace(e[0], e[-1], 400)
    fig, ax = figure(figsize=(6, 4.2))
    m = d > 0
    ax.plot(c[m], d[m], "ko", ms=3.5, mfc="none", label=f"histogram (n = {pdf.n})")
    mu, sd = pdf.gaussian_params
    loc, scale = pdf.exponential_params
    aic = pdf.aic
    ax.plot(s, pdf.gaussian_pdf(s), "C0-", lw=1.2,
            label=rf"Gaussian $\mu$ = {mu:.3g}, $\sigma$ = {sd:.3g} (AIC {aic['gaussian']:.4g})")
    ax.plot(s, pdf.exponential_pdf(s), "C3-", lw=1.2,
            label=rf"exponential $s_0$ = {loc:.3g}, $1/\lambda$ = {scale:.3g} "
                  f"(AIC {aic['exponential']:.4g})")
    if pdf.n_tail >= 2:
        st = s[s > pdf.tail_threshold]
        ax.plot(st, pdf.tail_pdf(st, "gaussian"), "C0--", lw=1,
                label=rf"tail Gaussian $\sigma_t$ = {pdf.tail_sigma:.3g}")
        ax.plot(st, pdf.tail_pdf(st, "exponential"), "C3--", lw=1,
                label=rf"tail exponential $1/\lambda_t$ = {1 / pdf.tail_rate:.3g}")
    ax.axvline(pdf.mean, color="0.5", lw=0.8, ls=":")
    ax.set_yscale("log")
    if np.any(m):
        ax.set_ylim(0.3 * d[m].min(), 3 * d[m].max())
    ax.set_xlim(e[0], e[-1])
    ax.set_xlabel("stress")
    ax.set_ylabel("PDF")
    ax.legend(fontsize=7)
    ax.set_title(f"{title} PDF: best {pdf.best_fit}, tail {pdf.tail_best_fit}, "
                 f"peak/mean {pdf.peak_to_mean:.3g}", fontsize=9)
    return save(fig, path)


def scalogram_figure(sc, path, title="", signal=None, max_columns=1500):
    """Morlet scalogram of a computed :class:`granflow.analysis.Scalogram`: modulus |C| and phase
    θ against time and scale (log axis), the dominant-scale ridge overlaid and the cone of
    influence shaded; ``signal`` (same length as ``sc.times``) adds a panel on top. At most
    ``max_columns`` time columns are drawn (every k-th).
    """
    t, a = sc.times, sc.scales
    step = max(1, int(np.ceil(len(t) / max_columns)))
    ts = t[::step]
    order = np.argsort(a)
    A = a[order]
    mod = sc.modulus[order][:, ::step]
    ph = sc.phase[order][:, ::step]
    ridge = sc.dominant_scale
    coi = sc.cone_of_influence
    n_rows = 3 if signal is not None else 2
    ratios = [1, 2, 2] if signal is not None else [2, 2]
    fig, axes = figure(n_rows, 1, figsize=(8, 2.2 * n_rows + 0.6), sharex=True,
                             gridspec_kw={"height_ratios": ratios})
    if signal is not None:
        axes[0].plot(t, np.asarray(signal, float), "k-", lw=0.6)
        axes[0].set_ylabel("signal")
    ax_m, ax_p = axes[-2], axes[-1]
    im = ax_m.pcolormesh(ts, A, mod, shading="auto", cmap="viridis", rasterized=True)
    fig.colorbar(im, cax=ax_m.inset_axes([1.01, 0, 0.015, 1]), label="|C|")
    im2 = ax_p.pcolormesh(ts, A, ph, shading="auto", cmap="twilight", vmin=-np.pi, vmax=np.pi,
                          rasterized=True)
    fig.colorbar(im2, cax=ax_p.inset_axes([1.01, 0, 0.015, 1]), label=r"$\theta$ [rad]")
    for ax in (ax_m, ax_p):
        ax.plot(t, ridge, "w-" if ax is ax_m else "k-", lw=0.8, label="dominant scale")
        ax.fill_between(t, np.minimum(coi, A[-1]), A[-1], where=coi < A[-1], color="w",
                        alpha=0.35, lw=0)
        ax.set_yscale("log")
        ax.set_ylim(A[0], A[-1])
        ax.set_ylabel("scale a [s]")
    ax_m.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{title} scalogram ({sc.wavelet}, {sc.normalisation})", fontsize=9)
    return save(fig, path)


# --- mixtures: figures per species -----------------------------------------------------------
def species_profiles_figure(prof, path, title="", shear_rate=0.0, H=None):
    """Slice profiles per species of a mixture (:class:`granflow.analysis.SliceProfiles` with
    ``species``): φ_s, u_x,s and T_s against z/H, each species in its :func:`species_color`
    and the mixture's φ, u_x and T in black (dashed) for reference (docs/physics.md §4.7).
    """
    H = H or prof.box.L[2]
    z = prof.z / H
    names = prof.species_names
    fig, axes = figure(1, 3, figsize=(10, 4), sharey=True)
    for k, name in enumerate(names):
        c = species_color(k)
        axes[0].errorbar(prof.species_phi[k], z, xerr=prof.species_phi_std[k], fmt=".-",
                         ms=3, lw=1, elinewidth=0.5, capsize=0, color=c, label=name)
        axes[1].plot(prof.species_velocity[k, :, 0], z, ".-", ms=3, lw=1, color=c,
                     label=name)
        axes[2].plot(prof.species_temperature[k], z, ".-", ms=3, lw=1, color=c, label=name)
    axes[0].plot(prof.phi, z, "k--", lw=0.8, label="mixture")
    axes[1].plot(prof.velocity[:, 0], z, "k--", lw=0.8, label="mixture")
    axes[2].plot(prof.temperature, z, "k--", lw=0.8, label="mixture")
    if shear_rate:
        zz = np.linspace(0, 1, 3)
        axes[1].plot(shear_rate * (zz - 0.5) * H, zz, ":", color="0.5", lw=0.8,
                     label=r"$\gamma(z - H/2)$")
    axes[0].set_xlabel(r"$\phi_s$")
    axes[0].set_ylabel("z / H")
    axes[1].set_xlabel(r"$u_{x,s}$ [m/s]")
    axes[2].set_xlabel(r"$T_s$ [m$^2$/s$^2$]")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle(f"{title} profiles per species, {prof.n_frames} frames")
    return save(fig, path)


def partial_rdf_figure(prdf, path, names, sigma_mean, contact=None, theory=None, title=""):
    """Partial g_st(r) of a computed :class:`granflow.analysis.PartialRDF` against r/σ̄ (σ̄ the
    number-mean diameter), one line per pair s ≤ t, a dotted line at each pair's contact
    distance σ_st, the extrapolated contact values (filled) and ``theory`` (S, S) (open).
    """
    fig, ax = figure(figsize=(6.5, 4.2))
    x = prdf.bin_centers / sigma_mean
    S = prdf.n_species
    k = 0
    for a in range(S):
        for b in range(a, S):
            c = f"C{k % 10}"
            sig = prdf.contact_distances[a, b] / sigma_mean
            ax.plot(x, prdf.rdf[a, b], "-", lw=1, color=c, label=f"{names[a]}–{names[b]}")
            ax.axvline(sig, color=c, ls=":", lw=0.8)
            if contact is not None and np.isfinite(contact[a][b]):
                ax.plot([sig], [contact[a][b]], "o", color=c, ms=5)
            if theory is not None:
                ax.plot([sig], [theory[a][b]], "s", mfc="none", color=c, ms=6)
            k += 1
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$r/\bar\sigma$")
    ax.set_ylabel(r"$g_{st}(r)$")
    ax.set_xlim(0, x[-1])
    ax.legend(fontsize=8, title="pair (dots: contact, squares: BMCSL)", title_fontsize=7)
    ax.set_title(f"{title} partial radial distributions, {prdf.n_frames} frames")
    return save(fig, path)


def pair_collisions_figure(z, gamma_star, total, pair_names, path, title="", H=1.0,
                           label=r"$\Gamma^*$"):
    """Dissipation per slice of each species pair (``gamma_star`` (P, n_slices)) and their sum
    against the collision profiles' total (``total`` (n_slices,)), against z/H.
    """
    fig, ax = figure(figsize=(5, 4))
    zz = np.asarray(z) / H
    g = np.asarray(gamma_star, float)
    for k, name in enumerate(pair_names):
        ax.plot(g[k], zz, ".-", lw=1, ms=3, color=f"C{k % 10}", label=name)
    ax.plot(g.sum(axis=0), zz, "k-", lw=1.2, label="sum of pairs")
    if total is not None:
        ax.plot(total, zz, "o", mfc="none", color="0.4", ms=4, label="all collisions")
    ax.set_xlabel(label)
    ax.set_ylabel("z / H")
    ax.legend(fontsize=7)
    ax.set_title(f"{title} dissipation per species pair", fontsize=9)
    return save(fig, path)


def species_order_figure(t, Q_species, names, path, l=6, title="", shear_rate=0.0):
    """Q_l of each species' own bonds (``Q_species`` (S, F)) against t (or γt), with the fcc
    level.
    """
    fig, ax = figure(figsize=(6, 3.5))
    x = t * shear_rate if shear_rate else t
    for k, name in enumerate(names):
        ax.plot(x, Q_species[k], "-", lw=1, color=species_color(k), label=name)
    _order_axes(ax, l, shear_rate, f"$Q_{{{l},s}}$", f"{title} bond order Q{l} per species (like bonds)")
    return save(fig, path)


def scaled_rdf_figure(a, path, contact=None, theory=None, virial=None, title=""):
    """The contact-scaled g(r/σ_ij) of a computed
    :class:`granflow.analysis.mixture.ContactScaledRDF` with its contact value (dot), the
    BMCSL value for the sample (square) and the value the measured pressure implies (triangle).
    """
    fig, ax = figure(figsize=(6, 4))
    x = a.bin_centers
    ax.plot(x, a.rdf, "-", lw=1)
    ax.axhline(1.0, color="0.6", lw=0.8)
    if contact is not None:
        ax.plot([1.0], [contact], "ko", label=f"contact {contact:.3f}")
    if theory is not None:
        ax.plot([1.0], [theory], "s", mfc="none", color="C3", label=f"BMCSL {theory:.3f}")
    if virial is not None:
        ax.plot([1.0], [virial], "^", mfc="none", color="C2", label=f"from Z {virial:.3f}")
    ax.set_xlabel(r"$r_{ij}/\sigma_{ij}$")
    ax.set_ylabel(r"$g(r/\sigma_{ij})$")
    ax.set_xlim(0, x[-1])
    ax.legend(fontsize=8)
    ax.set_title(f"{title} pair correlation, contact-scaled, {a.n_frames} frames")
    return save(fig, path)
