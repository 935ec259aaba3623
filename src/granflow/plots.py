"""Figures of a run folder (matplotlib, Agg backend, PNG)."""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def run_figures(run_dir) -> list[Path]:
    """Write figures/temperature.png, figures/profiles.png and figures/snapshot.png."""
    from .analysis import SliceProfiles
    from .config import Case

    plt = _plt()
    run_dir = Path(run_dir)
    case = Case.load(run_dir / "case.toml")
    figdir = run_dir / "figures"
    figdir.mkdir(exist_ok=True)
    out = []
    with h5py.File(run_dir / "run.h5", "r") as f:
        obs = f["observables"]
        t = obs["temperature/time"][:]
        T = obs["temperature/value"][:]
        pos = f["particles/all/position/value"]
        vel = f["particles/all/velocity/value"]
        ftime = f["particles/all/position/time"][:]
        n_frames = pos.shape[0]
        eq_end = case["run"].get("equilibrate_time") or 0.0
        use = [k for k in range(n_frames) if ftime[k] >= eq_end] or list(range(n_frames))
        last_r = pos[n_frames - 1]
        prof = SliceProfiles(20, case.L, case.sigma, periodic_z=True, shear_rate=case.shear_rate,
                             density=case["particles"]["density"])
        for k in use:
            prof.compute(pos[k], vel[k])

    fig, ax = plt.subplots(figsize=(6, 4))
    gamma = case.shear_rate
    if gamma:
        ax.plot(t * gamma, T / (case.sigma * gamma) ** 2)
        ax.set_xlabel(r"$t^* = \gamma t$")
        ax.set_ylabel(r"$T^* = T/(\sigma\gamma)^2$")
    else:
        ax.plot(t, T)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(r"T [m$^2$/s$^2$]")
    ax.set_title(f"{case.name}: granular temperature")
    fig.tight_layout()
    out.append(figdir / "temperature.png")
    fig.savefig(out[-1], dpi=120)
    plt.close(fig)

    z = prof.z / case.L[2]
    fig, axes = plt.subplots(1, 3, figsize=(11, 4), sharey=True)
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
    fig.tight_layout()
    out.append(figdir / "profiles.png")
    fig.savefig(out[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 5))
    ax.scatter(last_r[:, 1], last_r[:, 2], s=(72 * 4.5 * case.sigma / case.L[1]) ** 2 / 4,
               alpha=0.3, lw=0)
    ax.set_xlim(0, case.L[1])
    ax.set_ylim(0, case.L[2])
    ax.set_aspect("equal")
    ax.set_xlabel("y [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{case.name}: centres projected on the y-z plane")
    fig.tight_layout()
    out.append(figdir / "snapshot.png")
    fig.savefig(out[-1], dpi=120)
    plt.close(fig)
    return out
