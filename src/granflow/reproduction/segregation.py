"""``granflow reproduce segregation``: shear-induced size segregation of a bidisperse mixture
between walls under gravity (beyond the thesis, which has one diameter).

A 50:50 mixture of N spheres of diameters 1.5 and 1 (equal density 1, lengths in small
diameters, g = 1) fills a shear cell between walls of irregular hemispheres of the mean
diameter 1.25 (docs/physics.md §3.6): the bottom wall fixed, the top wall loaded with a pressure
of about three times the bed's weight per area and moved along x at U = γH, so the bed is
dense and sheared. Rough spheres (μ = 0.3, β0 = 0.4), e(V_n) with e0 = 0.9 and the TC model
(a resting bed would collapse inelastically otherwise). The start is random insertion of the
mixture with a compression (docs/physics.md §3.6), so the species start mixed.

Measured: the segregation index I = (z̄_L − z̄_S)/(h/2) with h = 2 z̄ the bed height, and the
height ratio R = z̄_L/z̄_S (Hong, Quinn & Luding 2001; docs/physics.md §4.7) in every frame, against
the apparent strain γt; and φ_s(z) of each species over the first and over the last fifth of
the frames (:class:`granflow.analysis.SliceProfiles` with species). Large spheres rising (the
Brazil-nut direction) show as I growing with strain: the page gives the least-squares slope
dI/d(γt) with its standard error, and the scatter of one mixed configuration,
(1/√3)√(1/N_L + 1/N_S), for scale.

Writes ``segregation.png`` (I and R against strain), ``profiles.png`` (φ_s(z) early and late),
``segregation.csv``, ``profiles.csv`` and ``README.md`` (numbers from the tables) into
``out_dir``. ``quick``: N = 200, strain 4 (the full run: N = 400, strain 30). With
``from_csv`` (the directory's stored ``segregation.csv``; ``profiles.csv`` beside it) nothing
is run: the page and the figures are rebuilt.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

#: the study's parameters (lengths in small diameters, g = 1, density 1)
RATIO = 1.5
N, QUICK_N = 400, 200
GAMMA = 0.25  # apparent shear rate U/H [1/s]
STRAIN, QUICK_STRAIN = 30.0, 4.0
LOAD = 20.0  # top wall pressure [Pa]: about 3 × the bed's weight per area
PHI_BOX = 0.45  # solid fraction of the gap at the start (the load compresses the bed)
FRAMES = 40


def geometry(n: int) -> tuple[float, float]:
    """(L, H): the square plate's edge and the gap [m] for n spheres, H = 2 L and the gap
    filled to :data:`PHI_BOX`.
    """
    volume = n * math.pi * (0.5 * RATIO ** 3 + 0.5) / 6
    L = (volume / (2 * PHI_BOX)) ** (1 / 3)
    return L, 2 * L


def case_text(quick: bool = False) -> str:
    """The study's case (TOML)."""
    n = QUICK_N if quick else N
    L, H = geometry(n)
    strain = QUICK_STRAIN if quick else STRAIN
    time = strain / GAMMA
    count = int(0.4 * L * L / (math.pi * ((1 + RATIO) / 2) ** 2 / 4))
    about = (f"50:50 mixture of diameters {RATIO:g} and 1 between walls under gravity, loaded "
             f"top wall sheared at apparent gamma {GAMMA:g}: shear-induced segregation")
    return f"""name = "segregation{'-quick' if quick else ''}"
description = "{about}"
[particles]
N = {n}
phi = {PHI_BOX!r}
density = 1.0
species = [{{name = "large", diameter = {RATIO!r}, fraction = 0.5}},
           {{name = "small", diameter = 1.0, fraction = 0.5}}]
[box]
Lx = {L!r}
Ly = {L!r}
H = {H!r}
[boundary]
kind = "walls"
shear_rate = {GAMMA!r}
[walls]
arrangement = "irregular"
count = {count}
moving = "top"
seed = 3
[gravity]
g = 1.0
[load]
pressure = {LOAD!r}
[collision]
restitution = "velocity-dependent"
e0 = 0.9
V0 = 0.5
alpha = 0.2
mu = 0.3
beta0 = 0.4
tc = 1e-3
[initial]
kind = "random"
temperature = 1.0
seed = 2
[run]
equilibrate_time = 0.0
time = {time!r}
frame_interval = {time / FRAMES!r}
"""


def run(out_dir="docs/reproduction/segregation", runs_dir="runs/reproduce-segregation",
        quick: bool = False, scheduler=None, n_workers=None, progress=True, log=print,
        from_csv=None):
    """Run the study (one run, a sweep of one into ``runs_dir``, skipped when finished) and
    write its figures, tables and page into ``out_dir``; returns ``{"segregation": row}`` with
    the run's ``status``, ``run_dir`` and headline numbers (see the package docstring).
    """
    from . import sweep_case_files

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if from_csv is not None:
        series = _read_csv(Path(from_csv))
        profiles = _read_csv(Path(from_csv).with_name("profiles.csv"))
        meta = _read_meta(Path(from_csv))
    else:
        runs = Path(runs_dir) / ("quick" if quick else "full")
        table = sweep_case_files([("segregation", case_text(quick))], runs,
                                 "reproduce-segregation", scheduler, n_workers, progress, log)
        trow = next(table.iterrows())[1]
        row = {"status": trow["status"], "run_dir": trow["run_dir"]}
        if trow["status"] not in ("finished", "skipped"):
            return {"segregation": row}
        series, profiles, meta = analyse(Path(trow["run_dir"]))
        _write_csv(out_dir / "segregation.csv", series, meta)
        _write_csv(out_dir / "profiles.csv", profiles)
    numbers = headline(series, meta)
    _figures(series, profiles, out_dir)
    (out_dir / "README.md").write_text(page(numbers, meta))
    return {"segregation": {"status": "finished", **numbers}}


def analyse(run_dir: Path) -> tuple[dict, dict, dict]:
    """The index series, the early and late φ_s(z) and facts about the run of ``run_dir``."""
    import json

    from ..analysis import SegregationIndex, SliceProfiles
    from ..io.run_folder import RunFolder

    with RunFolder(run_dir) as run:
        case = run.case
        s = SegregationIndex.from_run(run, frames="all", height="bed")
        n = len(s["time"])
        fifth = max(1, n // 5)
        H = case.L[2]
        n_slices = 24
        prof = {}
        for label, idx in (("early", range(fifth)), ("late", range(n - fifth, n))):
            p = SliceProfiles(n_slices, case.sigma, z_range=(0.0, H),
                              species=case.particles.species)
            for k in idx:
                p.compute(run.frame(k))
            prof[label] = p
        summary = json.loads((Path(run_dir) / "summary.json").read_text())
        counts = case.species_counts()
    series = {"time": s["time"], "strain": s["strain"], "index": s["index"],
              "height_ratio": s["height_ratio"], "z_large": s["mean_heights"][:, 0],
              "z_small": s["mean_heights"][:, 1]}
    profiles = {"z": prof["early"].z}
    for label, p in prof.items():
        profiles[f"phi_large_{label}"] = p.species_phi[0]
        profiles[f"phi_small_{label}"] = p.species_phi[1]
    meta = {"N": int(case.N), "N_large": int(counts[0]), "N_small": int(counts[1]),
            "ratio": RATIO, "gamma": float(case.apparent_shear_rate),
            "load": float(case.load_pressure), "Lx": float(case.L[0]), "H": float(H),
            "collisions": int(summary.get("collisions") or summary.get("production_collisions")
                              or 0),
            "cpu_seconds": float(summary.get("wall_seconds") or 0.0),
            "mean_gap": float(summary.get("mean_gap") or math.nan),
            "frames_averaged": int(fifth)}
    return series, profiles, meta


def headline(series: dict, meta: dict) -> dict:
    """The page's numbers: I and R at the start (first frame) and over the last fifth of the
    frames (mean ± standard deviation), and the scatter of a mixed bed.
    """
    I, R = np.asarray(series["index"]), np.asarray(series["height_ratio"])
    n = len(I)
    late = slice(n - max(1, n // 5), n)
    strain = np.asarray(series["strain"])
    # least-squares line I = a + b γt and the standard error of b from its residuals
    A = np.c_[np.ones(n), strain]
    coef, *_ = np.linalg.lstsq(A, I, rcond=None)
    resid = I - A @ coef
    cov = np.linalg.inv(A.T @ A) * float(resid @ resid) / max(n - 2, 1)
    return {"slope": float(coef[1]), "slope_se": float(math.sqrt(cov[1, 1])),
            "index_start": float(I[0]), "index_end": float(I[late].mean()),
            "index_end_std": float(I[late].std()), "ratio_start": float(R[0]),
            "ratio_end": float(R[late].mean()), "strain_end": float(series["strain"][-1]),
            "mixed_scatter": math.sqrt(1 / meta["N_large"] + 1 / meta["N_small"]) / math.sqrt(3)}


def page(x: dict, meta: dict) -> str:
    """README.md of the study, every number from the tables."""
    from . import fmt

    rose = x["index_end"] - x["index_start"]
    t = x["slope"] / x["slope_se"] if x["slope_se"] > 0 else math.inf
    verdict = ("the large spheres rose" if t > 3 else "the large spheres sank" if t < -3
               else "no trend beyond the frames' scatter about a line")
    return f"""# Shear-induced segregation of a bidisperse mixture under gravity

Written by `granflow reproduce segregation` (module `granflow.reproduction.segregation`, whose
docstring describes the set-up); every number below is read from
[segregation.csv](segregation.csv) and [profiles.csv](profiles.csv). Beyond the thesis (one
diameter there).

**Set-up.** {meta['N']} spheres, 50:50, diameters {fmt(meta['ratio'])} and 1, equal density,
between walls of irregular hemispheres ({fmt(meta['Lx'])} × {fmt(meta['Lx'])} plate, gap
{fmt(meta['H'])} at the start, {fmt(meta['mean_gap'])} on average under the load), g = 1, the top
wall loaded with {fmt(meta['load'])} Pa and moved at an apparent shear rate
γ = {fmt(meta['gamma'])} 1/s; rough spheres (μ = 0.3), e(V_n) with e0 = 0.9, TC model.
{meta['collisions']} collisions in {fmt(meta['cpu_seconds'])} s of wall time.

**Index.** I = (z̄_L − z̄_S)/(h/2), h = 2 z̄ the bed height, and R = z̄_L/z̄_S
(docs/physics.md §4.7): 0 and 1 for a mixed bed, 1 and 3 for the large spheres filling the upper
half. A mixed bed of these counts scatters by {fmt(x['mixed_scatter'])} in I.

| | start | last fifth of the run (mean ± std over {meta['frames_averaged']} frames) |
|---|---|---|
| I | {fmt(x['index_start'])} | {fmt(x['index_end'])} ± {fmt(x['index_end_std'])} |
| R | {fmt(x['ratio_start'])} | {fmt(x['ratio_end'])} |

Over an apparent strain of {fmt(x['strain_end'])}, I changed by {fmt(rose)}
({fmt(rose / x['mixed_scatter'])} times the scatter of one mixed configuration); a line through
all frames rises by dI/d(γt) = {fmt(x['slope'])} ± {fmt(x['slope_se'])} (standard error from the
residuals, frames taken as independent), {fmt(t)} standard errors from zero: {verdict}. The
frames are correlated in time, so the error is a lower bound; the direction is the Brazil-nut
one of dense sheared beds (large spheres up).

![I and R against strain](segregation.png)

![phi_s(z) early and late](profiles.png)
"""


def _figures(series: dict, profiles: dict, out_dir: Path) -> None:
    from ..report.figures import figure, save

    fig, ax = figure(figsize=(6, 3.6))
    ax.plot(series["strain"], series["index"], "o-", ms=3, label="I = (z̄_L − z̄_S)/(h/2)")
    ax.plot(series["strain"], np.asarray(series["height_ratio"]) - 1, "s--", ms=3,
            label="R − 1 = z̄_L/z̄_S − 1")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("apparent strain γt")
    ax.set_ylabel("segregation")
    ax.legend(fontsize=8)
    ax.set_title("large spheres above small: I > 0")
    save(fig, out_dir / "segregation.png")
    fig, ax = figure(figsize=(4.2, 4.8))
    z = profiles["z"]
    for label, style in (("early", ":"), ("late", "-")):
        ax.plot(profiles[f"phi_large_{label}"], z, "C3" + style, label=f"large, {label}")
        ax.plot(profiles[f"phi_small_{label}"], z, "C0" + style, label=f"small, {label}")
    ax.set_xlabel("φ_s")
    ax.set_ylabel("z [small diameters]")
    ax.legend(fontsize=8)
    ax.set_title("species solid fraction")
    save(fig, out_dir / "profiles.png")


def _write_csv(path: Path, columns: dict, meta: dict | None = None) -> None:
    keys = list(columns)
    with open(path, "w", newline="") as f:
        if meta is not None:
            f.write("# " + " ".join(f"{k}={v!r}" for k, v in meta.items()) + "\n")
        w = csv.writer(f)
        w.writerow(keys)
        for k in range(len(columns[keys[0]])):
            w.writerow([repr(float(columns[c][k])) for c in keys])


def _read_csv(path: Path) -> dict:
    with open(path, newline="") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    rows = list(csv.reader(lines))
    return {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(rows[0])}


def _read_meta(path: Path) -> dict:
    import ast

    first = path.read_text().splitlines()[0]
    out = {}
    for item in first.lstrip("# ").split(" "):
        k, v = item.split("=", 1)
        out[k] = ast.literal_eval(v)
    return out
