"""``granflow reproduce segregation``: shear-induced segregation of bidisperse mixtures between
walls under gravity, over a grid of size and mass ratios, against the collisional criterion of
Jenkins & Yoon (beyond the thesis, which has one diameter).

At each grid point a 50:50 mixture of N spheres of diameters r and 1 (lengths in small diameters,
g = 1, small spheres of density 1, large of density M/r³ so that m_L/m_S = M) fills a shear cell
between walls of irregular hemispheres of the mean diameter (1 + r)/2 (docs/physics.md §3.6):
the bottom wall fixed, the top wall loaded with :data:`LOAD_FACTOR` times the bed's weight per
area and moved along x at U = γH, so the bed is dense and sheared. Rough spheres (μ = 0.3,
β0 = 0.4), e(V_n) with e0 = 0.9 and the TC model (a resting bed would collapse inelastically
otherwise). The start is random insertion of the mixture with a compression (docs/physics.md
§3.6), so the species start mixed. The grid (:data:`POINTS`) is r = 1.5 and 2, each at equal mass
(M = 1) and equal material density (M = r³): the criterion (docs/physics.md §4.8) puts the first
below and the second above its transition M*, so it predicts that the large spheres rise in one
and sink in the other.

Measured per point: the segregation index I = (z̄_L − z̄_S)/(h/2) with h = 2 z̄ the bed height,
and the height ratio R = z̄_L/z̄_S (Hong, Quinn & Luding 2001; docs/physics.md §4.7) in every
frame, against the apparent strain γt; φ_s(z) of each species over the first and over the last
fifth of the frames (:class:`granflow.analysis.SliceProfiles` with species); the bed's mean solid
fraction N v̄/(L² ḡ) over the mean gap ḡ, at which M* is evaluated. The direction is read from
the least-squares slope dI/d(γt) and its standard error (rise or sink beyond 3 standard errors,
none otherwise), with the scatter of one mixed configuration, (1/√3)√(1/N_L + 1/N_S), for scale.

Writes ``segregation.png`` (I against strain, every point), ``profiles.png`` (φ_s(z) early and
late, one panel per point), ``segregation.csv`` (the series, every point), ``points.csv`` (one row
per point), ``profiles.csv`` and ``README.md`` (numbers from the tables) into ``out_dir``.
``quick``: the two r = 1.5 points at N = 200 and strain 4 (the full study: four points at
N = 400 and strain :data:`STRAIN`). With ``from_csv`` (the directory's stored
``segregation.csv``; ``points.csv`` and ``profiles.csv`` beside it) nothing is run: the page
and the figures are rebuilt.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

#: the study's parameters (lengths in small diameters, g = 1, small spheres of density 1)
N, QUICK_N = 400, 200
GAMMA = 0.25  # apparent shear rate U/H [1/s]
STRAIN, QUICK_STRAIN = 20.0, 4.0
LOAD_FACTOR = 2.8  # top-wall pressure / the bed's weight per area
PHI_BOX = 0.45  # solid fraction of the gap at the start (the load compresses the bed)
FRAMES = 40
#: the grid: (σ_L/σ_S, "equal-mass" or "equal-density")
POINTS = ((1.5, "equal-mass"), (1.5, "equal-density"), (2.0, "equal-mass"),
          (2.0, "equal-density"))
QUICK_POINTS = POINTS[:2]


def mass_ratio(ratio: float, kind: str) -> float:
    """m_L/m_S of a grid point: 1 at equal mass, r³ at equal material density."""
    if kind == "equal-mass":
        return 1.0
    if kind == "equal-density":
        return ratio ** 3
    raise ValueError(f"mass kind {kind!r}: expected 'equal-mass' or 'equal-density'")


def point_name(ratio: float, kind: str) -> str:
    """The run's name: ``r1.5-equal-mass`` and so on."""
    return f"r{ratio:g}-{kind}"


def geometry(n: int, ratio: float = 1.5) -> tuple[float, float]:
    """(L, H): the square plate's edge and the gap [m] for n spheres of a 50:50 mixture of
    diameters ``ratio`` and 1, H = 2 L and the gap filled to :data:`PHI_BOX`.
    """
    volume = n * math.pi * (0.5 * ratio ** 3 + 0.5) / 6
    L = (volume / (2 * PHI_BOX)) ** (1 / 3)
    return L, 2 * L


def case_text(ratio: float = 1.5, kind: str = "equal-density", quick: bool = False) -> str:
    """The case (TOML) of one grid point."""
    n = QUICK_N if quick else N
    L, H = geometry(n, ratio)
    M = mass_ratio(ratio, kind)
    rho_large = M / ratio ** 3
    weight = n / 2 * math.pi / 6 * (rho_large * ratio ** 3 + 1.0)  # g = 1
    load = LOAD_FACTOR * weight / (L * L)
    strain = QUICK_STRAIN if quick else STRAIN
    time = strain / GAMMA
    count = int(0.4 * L * L / (math.pi * ((1 + ratio) / 2) ** 2 / 4))
    about = (f"50:50 mixture of diameters {ratio:g} and 1, mass ratio {M:g}, between walls "
             f"under gravity, loaded top wall sheared at apparent gamma {GAMMA:g}: segregation")
    return f"""name = "segregation-{point_name(ratio, kind)}{'-quick' if quick else ''}"
description = "{about}"
[particles]
N = {n}
phi = {PHI_BOX!r}
density = 1.0
species = [{{name = "large", diameter = {ratio!r}, density = {rho_large!r}, fraction = 0.5}},
           {{name = "small", diameter = 1.0, density = 1.0, fraction = 0.5}}]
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
pressure = {load!r}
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
    """Run the study (one sweep of the grid's runs into ``runs_dir``, finished runs skipped)
    and write its figures, tables and page into ``out_dir``; returns ``{name: row}`` per grid
    point with the run's ``status``, ``run_dir`` and headline numbers (see the module
    docstring).
    """
    from . import sweep_case_files

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    points = QUICK_POINTS if quick else POINTS
    if from_csv is not None:
        series = _read_csv(Path(from_csv))
        table = _read_csv(Path(from_csv).with_name("points.csv"))
        profiles = _read_csv(Path(from_csv).with_name("profiles.csv"))
        meta = _read_meta(Path(from_csv))
    else:
        runs = Path(runs_dir) / ("quick" if quick else "full")
        names = [point_name(r, k) for r, k in points]
        sweep = sweep_case_files([(name, case_text(r, k, quick))
                                  for name, (r, k) in zip(names, points, strict=True)], runs,
                                 "reproduce-segregation", scheduler, n_workers, progress, log)
        rows = [r for _, r in sweep.iterrows()]
        bad = {names[i]: {"status": r["status"], "run_dir": r["run_dir"]}
               for i, r in enumerate(rows) if r["status"] not in ("finished", "skipped")}
        if bad:
            return bad
        parts = [analyse(Path(r["run_dir"])) for r in rows]
        series = _stack([p[0] for p in parts], "point")
        profiles = _stack([p[1] for p in parts], "point")
        table = {k: np.array([p[2][k] for p in parts], dtype=float) for k in parts[0][2]}
        table["point"] = np.arange(len(parts), dtype=float)
        meta = {"gamma": GAMMA, "load_factor": LOAD_FACTOR, "strain": float(series["strain"].max())}
        _write_csv(out_dir / "segregation.csv", series, meta)
        _write_csv(out_dir / "points.csv", table)
        _write_csv(out_dir / "profiles.csv", profiles)
    results = headlines(series, table)
    _figures(series, profiles, table, out_dir)
    (out_dir / "README.md").write_text(page(results, table, meta))
    return {point_name(x["ratio"], x["kind"]): {"status": "finished", **x} for x in results}


def _stack(parts: list[dict], key: str) -> dict:
    """Columns of several tables one after another, with a column ``key`` = the table's index."""
    out = {key: np.concatenate([np.full(len(next(iter(p.values()))), float(i))
                                for i, p in enumerate(parts)])}
    for name in parts[0]:
        out[name] = np.concatenate([np.asarray(p[name], dtype=float) for p in parts])
    return out


def analyse(run_dir: Path) -> tuple[dict, dict, dict]:
    """The index series, the early and late φ_s(z) and the facts of the run of ``run_dir``."""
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
        large, small = case.particles.species
        volume = float(np.sum(math.pi * case.diameters() ** 3 / 6))
    series = {"time": s["time"], "strain": s["strain"], "index": s["index"],
              "height_ratio": s["height_ratio"], "z_large": s["mean_heights"][:, 0],
              "z_small": s["mean_heights"][:, 1]}
    profiles = {"z": prof["early"].z}
    for label, p in prof.items():
        profiles[f"phi_large_{label}"] = p.species_phi[0]
        profiles[f"phi_small_{label}"] = p.species_phi[1]
    mean_gap = float(summary.get("mean_gap") or math.nan)
    ratio = large["diameter"] / small["diameter"]
    # kT_L/kT_S over the late frames, each species' slices weighted by its number (n ∝ φ_s/σ_s³),
    # over the slices that hold both species; and the spread of the mixture's T(z) there
    late = prof["late"]
    T_s = np.asarray(late.species_temperature)
    n_s = np.asarray(late.species_phi) / np.array([large["diameter"], small["diameter"]])[:, None] ** 3
    both = np.all(n_s > 0.01 * n_s.max(), axis=0) & np.all(np.isfinite(T_s), axis=0)
    T_mean = [float(np.sum(T_s[k][both] * n_s[k][both]) / np.sum(n_s[k][both])) for k in (0, 1)]
    T_mix = np.asarray(late.temperature)[both]
    facts = {"ratio": ratio,
             "mass_ratio": large["density"] * ratio ** 3 / small["density"],
             "N": int(case.N), "N_large": int(counts[0]), "N_small": int(counts[1]),
             "Lx": float(case.L[0]), "H": float(H), "load": float(case.load_pressure),
             "mean_gap": mean_gap, "phi_bed": volume / (case.L[0] * case.L[1] * mean_gap),
             "temperature_ratio": T_mean[0] / T_mean[1],
             "T_bed_min": float(T_mix.min()), "T_bed_max": float(T_mix.max()),
             "collisions": int(summary.get("collisions") or summary.get("production_collisions")
                               or 0),
             "cpu_seconds": float(summary.get("wall_seconds") or 0.0),
             "frames_averaged": int(fifth)}
    return series, profiles, facts


def headlines(series: dict, table: dict) -> list[dict]:
    """Per grid point: I and R at the start (first frame) and over the last fifth of the frames
    (mean ± standard deviation), the least-squares slope dI/d(γt) with its standard error, the
    measured and the predicted direction (docs/physics.md (4.8.2) at the bed's φ, e = 1), at one
    temperature and at the measured T_L/T_S ((4.8.3)).
    """
    from ..theory.segregation import jenkins_yoon_mass_ratio

    out = []
    for i in range(len(table["point"])):
        sel = np.asarray(series["point"]) == table["point"][i]
        I = np.asarray(series["index"])[sel]
        R = np.asarray(series["height_ratio"])[sel]
        strain = np.asarray(series["strain"])[sel]
        n = len(I)
        late = slice(n - max(1, n // 5), n)
        # least-squares line I = a + b γt and the standard error of b from its residuals
        A = np.c_[np.ones(n), strain]
        coef, *_ = np.linalg.lstsq(A, I, rcond=None)
        resid = I - A @ coef
        cov = np.linalg.inv(A.T @ A) * float(resid @ resid) / max(n - 2, 1)
        se = float(math.sqrt(cov[1, 1]))
        t = float(coef[1]) / se if se > 0 else math.inf * np.sign(coef[1])
        measured = "rise" if t > 3 else "sink" if t < -3 else "none"
        ratio, M = float(table["ratio"][i]), float(table["mass_ratio"][i])
        phi_bed, tr = float(table["phi_bed"][i]), float(table["temperature_ratio"][i])
        m_star = jenkins_yoon_mass_ratio(phi_bed, [ratio, 1.0], [0.5, 0.5])
        m_star_T = jenkins_yoon_mass_ratio(phi_bed, [ratio, 1.0], [0.5, 0.5],
                                           temperature_ratio=tr)
        predicted = "rise" if M < m_star else "sink"
        predicted_T = "rise" if M < m_star_T else "sink"
        kind = "equal-mass" if abs(M - 1) < 1e-9 else "equal-density" \
            if abs(M - ratio ** 3) < 1e-9 * M else f"M={M:g}"
        n_l, n_s = float(table["N_large"][i]), float(table["N_small"][i])
        out.append({"ratio": ratio, "kind": kind, "mass_ratio": M, "m_star": m_star,
                    "phi_bed": phi_bed, "predicted": predicted, "temperature_ratio": tr,
                    "m_star_T": m_star_T, "predicted_T": predicted_T,
                    "measured": measured, "agrees": measured == predicted,
                    "slope": float(coef[1]), "slope_se": se, "t": t,
                    "index_start": float(I[0]), "index_end": float(I[late].mean()),
                    "index_end_std": float(I[late].std()), "ratio_start": float(R[0]),
                    "ratio_end": float(R[late].mean()), "strain_end": float(strain[-1]),
                    "mixed_scatter": math.sqrt(1 / n_l + 1 / n_s) / math.sqrt(3)})
    return out


#: the page's table head
HEADER = ("| σ_L/σ_S | m_L/m_S | φ of the gap | M* | predicted | I start | I, last fifth "
          "| dI/d(γt) ± se (t) | measured | verdict |\n|---|---|---|---|---|---|---|---|---|---|")


def page(results: list[dict], table: dict, meta: dict) -> str:
    """README.md of the study, every number from the tables."""
    from . import fmt

    rows, trows = [], []
    for i, x in enumerate(results):
        rows.append(f"| {fmt(x['ratio'])} | {fmt(x['mass_ratio'])} ({x['kind']}) | "
                    f"{fmt(x['phi_bed'])} | {fmt(x['m_star'])} | {x['predicted']} | "
                    f"{fmt(x['index_start'])} | {fmt(x['index_end'])} ± {fmt(x['index_end_std'])} | "
                    f"{fmt(x['slope'])} ± {fmt(x['slope_se'])} ({fmt(x['t'])}) | "
                    f"{x['measured']} | {'agrees' if x['agrees'] else 'disagrees'} |")
        trows.append(f"| {fmt(x['ratio'])} | {fmt(x['mass_ratio'])} | "
                     f"{fmt(x['temperature_ratio'])} | "
                     f"{fmt(float(table['T_bed_min'][i]))}–{fmt(float(table['T_bed_max'][i]))} | "
                     f"{fmt(x['m_star_T'])} | {x['predicted_T']} | {x['measured']} |")
    n_agree = sum(x["agrees"] for x in results)
    light = [x for x in results if x["kind"] == "equal-mass"]
    dense = [x for x in results if x["kind"] == "equal-density"]
    facts = []
    for i, x in enumerate(results):
        facts.append(f"{int(table['N'][i])} spheres at r = {fmt(x['ratio'])}, M = {fmt(x['mass_ratio'])}: "
                     f"{fmt(float(table['Lx'][i]))} × {fmt(float(table['Lx'][i]))} plate, gap "
                     f"{fmt(float(table['H'][i]))} at the start and {fmt(float(table['mean_gap'][i]))} "
                     f"on average under {fmt(float(table['load'][i]))} Pa; "
                     f"{int(table['collisions'][i])} collisions in "
                     f"{fmt(float(table['cpu_seconds'][i]))} s")
    summary = (f"The criterion predicts the measured direction at {n_agree} of the "
               f"{len(results)} points.")
    if light and all(x["measured"] == "rise" for x in light):
        summary += (" Large spheres of the small spheres' mass rose at every size ratio, as it "
                    "predicts.")
    rose = [x for x in dense if not x["agrees"] and x["measured"] == "rise"]
    if rose:
        summary += (" Where the spheres share a material density it predicts sinking (M = r³ "
                    "above M*), and the large spheres rose instead at r = "
                    f"{', '.join(fmt(x['ratio']) for x in rose)}.")
    n_agree_T = sum(x["predicted_T"] == x["measured"] for x in results)
    hot = ", ".join(f"{fmt(x['temperature_ratio'])} (r = {fmt(x['ratio'])}, M = "
                    f"{fmt(x['mass_ratio'])})" for x in results)
    moved = ", ".join(f"{fmt(x['m_star'])} → {fmt(x['m_star_T'])} at r = {fmt(x['ratio'])} "
                      f"({'past' if x['m_star_T'] > x['mass_ratio'] else 'still below'} "
                      f"r³ = {fmt(x['mass_ratio'])})" for x in rose)
    closer = (" The criterion assumes one temperature, and these beds break equipartition: the "
              f"large spheres are hotter, T_L/T_S = {hot}. With the measured ratio in the "
              f"partial pressures ((4.8.3)) it predicts the measured direction at {n_agree_T} of "
              f"the {len(results)} points")
    if rose:
        closer += f"; at equal density M* moves {moved}"
    summary += closer + (". What remains is outside a collisional, isothermal theory: the "
                         "beds are dense (solid fraction of the gap "
                         f"{fmt(min(x['phi_bed'] for x in results))}–"
                         f"{fmt(max(x['phi_bed'] for x in results))}), frictional, with enduring "
                         "contacts and a temperature that varies across the bed (second table), "
                         "and the percolation of small spheres through the gaps between the large "
                         "(kinetic sieving, Savage & Lun 1988) lifts large spheres whatever "
                         "their mass." if any(x["predicted_T"] != x["measured"] for x in results)
                         else ".")
    flat = [x for x in results if x["measured"] == "none"]
    if flat:
        summary += (" No direction beyond 3 standard errors at "
                    + ", ".join(f"r = {fmt(x['ratio'])}, M = {fmt(x['mass_ratio'])}" for x in flat)
                    + f" over a strain of {fmt(flat[0]['strain_end'])}.")
    return f"""# Shear-induced segregation of bidisperse mixtures under gravity

Written by `granflow reproduce segregation` (module `granflow.reproduction.segregation`, whose
docstring describes the set-up); every number below is read from
[segregation.csv](segregation.csv), [points.csv](points.csv) and [profiles.csv](profiles.csv).
Beyond the thesis (one diameter there).

**Set-up.** 50:50 mixtures of diameters r and 1 (small spheres of density 1, large of density
M/r³, so m_L/m_S = M) between walls of irregular hemispheres, g = 1, the top wall loaded with
{fmt(float(meta['load_factor']))} times the bed's weight per area and moved at an apparent shear
rate γ = {fmt(float(meta['gamma']))} 1/s; rough spheres (μ = 0.3), e(V_n) with e0 = 0.9, TC model.
{"; ".join(facts)}.

**Index.** I = (z̄_L − z̄_S)/(h/2), h = 2 z̄ the bed height, and R = z̄_L/z̄_S
(docs/physics.md §4.7): 0 and 1 for a mixed bed, 1 and 3 for the large spheres filling the upper
half. The direction is the sign of the least-squares slope dI/d(γt) where it is more than 3
standard errors from zero (the errors take the frames as independent; they are correlated in
time, so the errors are lower bounds). **Prediction:** the collisional criterion of Jenkins &
Yoon (docs/physics.md §4.8): the large spheres rise when M < M*, M* evaluated at the bed's mean
solid fraction over the mean gap, nearly elastic.

{HEADER}
{chr(10).join(rows)}

{summary}

Temperatures over the last fifth of the frames (kT_s per species, each species' slices weighted
by its number, over the slices that hold both; the mixture's T(z) over the same slices, per unit
mass of the mean mass), and the criterion with the measured T_L/T_S:

| σ_L/σ_S | m_L/m_S | T_L/T_S | T(z) in the bed | M* at T_L/T_S | predicted | measured |
|---|---|---|---|---|---|---|
{chr(10).join(trows)}

![I against strain](segregation.png)

![phi_s(z) early and late](profiles.png)
"""


def _figures(series: dict, profiles: dict, table: dict, out_dir: Path) -> None:
    from ..report.figures import figure, save

    fig, ax = figure(figsize=(6.4, 3.8))
    for i, p in enumerate(table["point"]):
        sel = np.asarray(series["point"]) == p
        r, M = float(table["ratio"][i]), float(table["mass_ratio"][i])
        ax.plot(np.asarray(series["strain"])[sel], np.asarray(series["index"])[sel],
                "o-" if abs(M - 1) < 1e-9 else "s--", ms=3, color=f"C{i}",
                label=f"r = {r:g}, m_L/m_S = {M:.3g}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("apparent strain γt")
    ax.set_ylabel("I = (z̄_L − z̄_S)/(h/2)")
    ax.legend(fontsize=7)
    ax.set_title("large spheres above small: I > 0")
    save(fig, out_dir / "segregation.png")
    n = len(table["point"])
    fig, axes = figure(ncols=n, figsize=(2.6 * n, 4.4), sharey=False)
    axes = np.atleast_1d(axes)
    for i, p in enumerate(table["point"]):
        ax = axes[i]
        sel = np.asarray(profiles["point"]) == p
        z = np.asarray(profiles["z"])[sel]
        for label, style in (("early", ":"), ("late", "-")):
            ax.plot(np.asarray(profiles[f"phi_large_{label}"])[sel], z, "C3" + style,
                    label=f"large, {label}")
            ax.plot(np.asarray(profiles[f"phi_small_{label}"])[sel], z, "C0" + style,
                    label=f"small, {label}")
        ax.set_xlabel("φ_s")
        ax.set_title(f"r = {float(table['ratio'][i]):g}, M = {float(table['mass_ratio'][i]):.3g}",
                     fontsize=8)
    axes[0].set_ylabel("z [small diameters]")
    axes[0].legend(fontsize=6)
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
