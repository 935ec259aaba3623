"""Matplotlib figures (PNG) for the char-particle and two-body solvers, made and written with
:func:`granflow.report.figures.figure` and :func:`granflow.report.figures.save`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..report.figures import figure, save

__all__ = ["concentration_map", "profiles_figure", "conversion_figure", "conversion_profiles_figure",
           "conversion_variants_figure",
           "convergence_figure", "family_figure", "order_figure", "dead_core_figure", "twobody_figures",
           "outline", "mirror", "DPI"]

DPI = 120  #: resolution of the mass-transfer figures


def outline(ax, body, **kw):
    """Draw the meridian outline of an axisymmetric ``body`` (its generating curve and the
    curve's mirror image at r < 0) on ``ax``; ``kw`` go to ``ax.plot``.
    """
    t = np.linspace(0, np.pi, 200)
    r, z = body.point(t)
    ax.plot(r, z, **kw)
    ax.plot(-r, z, **kw)


def mirror(r, C):
    """Reflect a meridian-plane field ``C`` on radii ``r >= 0`` (columns) to r < 0 for a full
    cross-section; returns the radii and the field on both sides.
    """
    return np.concatenate((-r[::-1], r)), np.concatenate((C[:, ::-1], C), axis=1)


def concentration_map(sol, path, n: int = 70, extent: float = 2.2, title: str | None = None):
    """Concentration in the meridian plane (mirrored to r < 0), particle outline in white."""
    p = sol.problem
    body = p.body
    R = extent * max(body.a, body.c)
    if p.outer_radius is not None:
        R = min(R, p.outer_radius)
    if not p.external:
        R = 1.02 * max(body.a, body.c)
    r = np.linspace(1e-3 * R, R, n)
    z = np.linspace(body.z0 - R, body.z0 + R, 2 * n)
    RR, ZZ = np.meshgrid(r, z)
    C = sol.concentration(RR, ZZ)
    if p.outer_radius is not None:
        C = np.where(np.hypot(RR, ZZ - body.z0) < p.outer_radius, C, np.nan)
    fig, ax = figure(figsize=(5.2, 4.8))
    full_r, full_C = mirror(r, C)
    levels = np.linspace(np.nanmin(full_C), np.nanmax(full_C), 21)
    cs = ax.contourf(full_r, z, full_C, levels=levels, cmap="viridis")
    ax.contour(full_r, z, full_C, levels=levels[::2], colors="k", linewidths=0.3)
    outline(ax, body, color="w", lw=1.2)
    ax.set_aspect("equal")
    ax.set_xlabel("r / R_eq")
    ax.set_ylabel("z / R_eq")
    fig.colorbar(cs, ax=ax, label="C / C_b")
    ax.set_title(title or f"{body.kind} e={body.eccentricity:.2f}  eta={sol.eta:.4f}")
    return save(fig, path, dpi=DPI)


def profiles_figure(sol, path):
    """Surface concentration / local rate / local Sh versus the polar angle, and axis profiles."""
    p = sol.problem
    s = sol.surface_profile(181)
    a = sol.axis_profiles(121)
    fig, axs = figure(1, 3, figsize=(12, 3.6))
    th = np.degrees(s["t"])
    axs[0].plot(th, s["C"], label="C_s / C_b")
    axs[0].plot(th, s["rate"] / p.k, label="local rate / k C_b^m")
    axs[0].set_xlabel("surface parameter t (deg, 0 = pole)")
    axs[0].legend()
    axs[1].plot(th, s["sherwood_local"], color="C2")
    axs[1].set_xlabel("surface parameter t (deg)")
    axs[1].set_ylabel("local Sh = d_eq D_e dC/dn / (D_b (C_b - C_s))")
    axs[2].plot(a["z"], a["C_axis"], label="symmetry axis (r = 0)")
    axs[2].plot(a["r"], a["C_equator"], label="equatorial axis (z = 0)")
    axs[2].axvline(p.body.c, color="C0", ls=":")
    axs[2].axvline(p.body.a, color="C1", ls=":")
    axs[2].set_xlabel("distance from centre / R_eq")
    axs[2].set_ylabel("C / C_b")
    axs[2].legend()
    return save(fig, path, dpi=DPI)


def conversion_figure(histories, labels, path, title: str = ""):
    """Mean conversion versus dimensionless time for a family of runs."""
    fig, ax = figure(figsize=(5.5, 4))
    for h, lab in zip(histories, labels, strict=True):
        ax.plot(h.tau, h.X_mean, label=f"{lab} (tau_b={h.burnout_tau:.2f})")
    ax.set_xlabel("tau = t M_C k C_b^m / rho_C0")
    ax.set_ylabel("mean conversion X")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save(fig, path, dpi=DPI)


def conversion_profiles_figure(history, path):
    """Local conversion along the symmetry and equatorial axes at the stored snapshots."""
    body = history.solver.body
    zs = np.linspace(0, body.c * 0.999, 80)
    rs = np.linspace(0, body.a * 0.999, 80)
    fig, axs = figure(1, 2, figsize=(9, 3.6))
    for k, (tau, _, _) in enumerate(history.snapshots):
        Xz = history.local_conversion(k, np.zeros_like(zs), body.z0 + zs)
        Xr = history.local_conversion(k, rs, np.full_like(rs, body.z0))
        axs[0].plot(zs / body.c, Xz, label=f"tau={tau:.2f}")
        axs[1].plot(rs / body.a, Xr)
    axs[0].set_xlabel("z / c (symmetry axis)")
    axs[1].set_xlabel("r / a (equatorial axis)")
    axs[0].set_ylabel("local conversion X")
    axs[0].legend(fontsize=7)
    return save(fig, path, dpi=DPI)


def convergence_figure(table, path):
    """Relative error of each convergence check against the number of quadratic elements
    (log-log, observed orders in the legend, an h^4 guide); ``table`` from
    :func:`granflow.masstransfer.convergence.convergence_table`.
    """
    fig, ax = figure(figsize=(5.5, 4.2))
    n = np.asarray(table["n_elements"], float)
    for k, v in table.items():
        if k in ("n_elements", "orders"):
            continue
        ax.loglog(n, v, "o-", label=f"{k} (order {table['orders'][k]:.2f})")
    ax.loglog(n, 0.5 * (n / n[0]) ** -4 * table["laplace_sphere_P2"][0], "k:", label="h^4")
    ax.set_xlabel("number of quadratic elements")
    ax.set_ylabel("relative error")
    ax.legend(fontsize=7)
    return save(fig, path, dpi=DPI)


def family_figure(x, curves, xlabel, ylabel, path, logx=False, logy=False, title=""):
    """Generic family of curves: ``curves`` = {label: y-array}."""
    fig, ax = figure(figsize=(5.5, 4))
    for lab, y in curves.items():
        ax.plot(x, y, "o-", ms=3, label=lab)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save(fig, path, dpi=DPI)


def order_figure(dense, phis, curves, path):
    """eta of a sphere against the generalised modulus Phi_g for several orders m: ``curves`` =
    {m: {"radial": eta on ``dense``, "bem": eta on ``phis`` (NaN where unusable), "onset":
    (Phi_g, eta) of the dead-core onset or None}}. Lines: the radial solution; open circles: BEM;
    triangles: the onset.
    """
    fig, ax = figure(figsize=(5.5, 4))
    for m, c in curves.items():
        line, = ax.plot(dense, c["radial"], "-", label=f"m={m:g} radial")
        ax.plot(phis, c["bem"], "o", ms=4, color=line.get_color(), mfc="none")
        if c["onset"] is not None:
            ax.plot([c["onset"][0]], [c["onset"][1]], "v", color=line.get_color(), ms=7)
    ax.plot([], [], "ko", mfc="none", ms=4, label="BEM (where C >= 0)")
    ax.plot([], [], "kv", ms=7, label="dead-core onset")
    ax.set_xlabel("generalised modulus Phi_g (Aris–Bischoff, L = V/S)")
    ax.set_ylabel("eta")
    ax.legend(fontsize=8)
    ax.set_title("sphere, no film")
    return save(fig, path, dpi=DPI)


def dead_core_figure(data, path):
    """eta and the dead-core radius x_c against Phi_R, one curve per order (``data`` as
    written by the ``dead_core`` study: "thiele_radius", "m_M" → {"eta", "x_c", "onset"}, and
    "zero_order_closed_form"), the onsets dotted, the zero-order closed form as crosses.
    """
    phis = np.asarray(data["thiele_radius"])
    fig, (ax1, ax2) = figure(1, 2, figsize=(10, 4))
    for key, c in data.items():
        if not key.startswith("m_"):
            continue
        m = float(key[2:])
        line, = ax1.plot(phis, c["eta"], label=f"m={m:g}")
        ax2.plot(phis, c["x_c"], color=line.get_color(), label=f"m={m:g}")
        if np.isfinite(c["onset"]):
            ax1.axvline(c["onset"], color=line.get_color(), lw=0.6, ls=":")
    cf = data["zero_order_closed_form"]
    ax1.plot(cf["thiele_radius"], cf["eta"], "kx", ms=5, label="m=0 closed form")
    ax2.plot(cf["thiele_radius"], cf["x_c"], "kx", ms=5, label="m=0 closed form")
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_xlabel("Thiele modulus Phi_R = R sqrt(k C_s^(m-1)/D_e)")
    ax1.set_ylabel("effectiveness factor eta")
    ax1.set_title("sphere, no film (dotted: dead-core onset)")
    ax1.legend(fontsize=8)
    ax2.set_xscale("log")
    ax2.set_xlabel("Thiele modulus Phi_R")
    ax2.set_ylabel("dead-core radius x_c = r_c/R")
    ax2.set_title("onset Phi_c = sqrt(2(3-m))/(1-m)")
    ax2.legend(fontsize=8)
    return save(fig, path, dpi=DPI)


def twobody_figures(sol, out):
    """Local Sh(theta) of every active body and the concentration field of a coaxial solution."""
    out = Path(out)
    theta = np.linspace(0.0, np.pi, 181)
    fig, ax = figure(figsize=(5.5, 4))
    for i, b in enumerate(sol.problem.bodies):
        if b.active:
            ax.plot(np.degrees(theta), sol.sherwood_local(i, theta),
                    label=f"body {i} ({b.kind} e={b.curve.eccentricity:.2f}): "
                          f"<Sh> = {sol.sherwood_average(i):.4f}")
    ax.set_xlabel("theta (deg, 0 = facing the neighbour)")
    ax.set_ylabel("local Sh")
    ax.legend(fontsize=7)
    f1 = save(fig, out / "local_sherwood.png", dpi=DPI)
    bodies = [b.curve for b in sol.problem.bodies]
    zlo = min(b.z0 - b.c for b in bodies) - 2.0
    zhi = max(b.z0 + b.c for b in bodies) + 2.0
    rmax = max(b.a for b in bodies) + 2.0
    r = np.linspace(0.01, rmax, 50)
    z = np.linspace(zlo, zhi, int(50 * (zhi - zlo) / rmax))
    RR, ZZ = np.meshgrid(r, z)
    C = sol.concentration(RR, ZZ)
    fig, ax = figure(figsize=(4.5, 6))
    full_r, full_C = mirror(r, C)
    cs = ax.contourf(full_r, z, full_C, levels=np.linspace(0, 1, 21), cmap="viridis")
    for b in bodies:
        outline(ax, b, color="w", lw=1.2)
    ax.set_aspect("equal")
    ax.set_xlabel("r / R_eq")
    ax.set_ylabel("z / R_eq")
    fig.colorbar(cs, ax=ax, label="C / C_b")
    f2 = save(fig, out / "concentration.png", dpi=DPI)
    return [f1, f2]


def conversion_variants_figure(curves, limits, path, title: str = ""):
    """(a) Mean conversion against tau for the conversion laws of one particle; (b) the shrinking-core
    march in each controlling limit, tau/tau_limit against X, over the closed form.

    ``curves``: label -> dict(tau, X, burnout); ``limits``: label -> dict(X, tau_ratio, closed_form).
    """
    fig, axs = figure(1, 2, figsize=(10, 4))
    for lab, c in curves.items():
        axs[0].plot(c["tau"], c["X"], label=f"{lab} (tau_b={c['burnout']:.2f})")
    axs[0].set_xlabel("tau = t M_C k C_b / rho_C0")
    axs[0].set_ylabel("mean conversion X")
    axs[0].set_ylim(0, 1)
    axs[0].legend(fontsize=7)
    axs[0].set_title(title, fontsize=9)
    for lab, c in limits.items():
        line, = axs[1].plot(c["X"], c["closed_form"], lw=1)
        axs[1].plot(c["X"][::3], c["tau_ratio"][::3], "o", ms=3, color=line.get_color(), label=lab)
    axs[1].set_xlabel("conversion X")
    axs[1].set_ylabel("tau / tau_limit")
    axs[1].set_title("limits: march (dots), closed form (lines)", fontsize=9)
    axs[1].legend(fontsize=7)
    return save(fig, path, dpi=DPI)
