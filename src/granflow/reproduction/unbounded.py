"""``granflow reproduce unbounded``: the thesis's unbounded-shear study (its §4.1, Table 4.1).

Runs U1–U10 as a sweep (Dask, :mod:`granflow.sweep`), each with the three self-diffusion
measurements switched on: MSD and Green–Kubo on the fly (``[diffusion]``, sampled at t_col/5)
and nonequilibrium labelling through a slab in the middle of the box (``[labelling]``: about
0.2 H thick below φ = 0.3, 0.1 H above, where diffusion is slower, in whole cells). Production
lasts long enough for the labelled population to reach its steady state (six relaxation times
ℓ²/D of kinetic theory, at least 25 s, at most 120 s). Then it writes, with kinetic-theory curves
(docs/physics.md §5, §8):

* ``T_star.png``: T* vs φ (thesis Fig. 4.2), theory with CS and Goldshtein g0;
* ``mean_e.png``: mean e vs φ at γ = 2 and 4 s⁻¹ (Fig. 4.3b), with the collision average of
  the law at the measured T and the self-consistent e_eff;
* ``D_star.png``: D* vs φ by MSD, Green–Kubo and labelling (Fig. 4.9);
* ``U1_profiles.png``: the slice profiles of U1 (Fig. 4.1; its last panel is the mean e per
  slice);
* ``U1_mean_e_slices.png``: the mean e of U1's collisions per slice against z/H (Fig. 4.3a),
  from the run's ``collision_profiles.json`` (:func:`slice_e_figure`);
* ``comparison.csv`` / ``comparison.md``: per case the measured T*, mean e, D* by each method,
  the theory values and the thesis's values where it gives them (docs/physics.md §12.2), with
  relative differences, and conclusions written from those numbers.

Every theory value comes in three variants of the constant e that the theory of
docs/physics.md §8 needs, each with the Carnahan–Starling and the Goldshtein g0: the law's e0
(what the thesis does), the run's measured mean e, and the self-consistent dissipation-equivalent
e_eff of the law (:func:`granflow.theory.effective_restitution`, docs/physics.md §8.6).

``quick`` runs 1 s + 2 s per case (a smoke test: the numbers are not converged).
``from_csv``: rebuild the comparison and the figures from a stored ``comparison.csv`` (its
measured columns) without running anything (:func:`rebuild_comparison`).
"""
from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np

from ..box import CELL_MARGIN
from ..config import load_case
from ..theory import D_star as theory_D_star
from ..theory import Gamma_star as theory_Gamma_star
from ..theory import S_xz_star as theory_S_xz_star
from ..theory import T_star as theory_T_star
from ..theory import collision_averages, collision_frequency, effective_restitution, viscosity_ratio
from ..theory import g0 as g0_value
from . import fmt as _fmt
from . import pct as _pct
from . import read_measured

CASES = [f"U{k}" for k in range(1, 11)]
#: thesis values quoted in docs/physics.md §12.2 (MSD D*, Green–Kubo D*_z, mean e)
THESIS = {"U1": {"D_star_msd": 0.765, "D_star_gk": 0.751, "mean_e": 0.942},
          "U10": {"D_star_msd": 0.0958}}
E_THEORY = 0.93  # e0 of the U cases: plans the run lengths only
#: the g0 models of the theory columns (docs/physics.md §5), with their table labels
G0S = {"cs": "CS", "goldshtein": "GS"}
#: the constant-e variants of every theory column: the law's e0 (the thesis's method), the
#: run's measured mean e, the self-consistent e_eff (docs/physics.md §8.6)
VARIANTS = {"e0": "e0", "mean_e": "⟨e⟩", "e_eff": "e_eff"}
#: ``|theory/measured − 1|`` below which the conclusions say "agrees" [%]: the accuracy to expect of
#: first-order Enskog theory at e ≈ 0.93 (no Sonine corrections; the constant-e φ-grid study,
#: docs/reproduction/phi-grid, finds T* within a few per cent at e = 0.95, φ ≤ 0.4), well
#: above the statistical errors of the measured D* (about 1 %).
AGREE_PERCENT = 5.0
#: the columns a stored comparison.csv holds from the runs (the rest is recomputed)
MEASURED = ("case", "phi", "gamma", "N", "run_dir", "status", "T_star", "mean_e", "pxz_star",
            "Gamma_star", "D_star_msd_z", "D_star_msd_z_error", "D_star_gk_z",
            "D_star_gk_z_error", "D_star_labelling", "D_star_labelling_error", "Tx_over_Tz")


def case_file(name: str, quick: bool) -> str:
    """The TOML of case ``name`` with the study's run lengths and measurements."""
    import tomli_w

    case = load_case(name)
    raw = case.to_dict()
    phi = case.particles.phi
    H = case.L[2]
    sigma = case.sigma
    gamma = case.shear_rate
    T = float(theory_T_star(phi, E_THEORY, g0="goldshtein")) * (sigma * gamma) ** 2
    t_col = 1.0 / float(collision_frequency(phi, sigma, T, g0="cs"))
    # the slab's faces must be cell faces (their crossings are cell-crossing events): whole
    # cells of the widest grid, centred
    nz = int(math.floor(H / (sigma * CELL_MARGIN)))
    width = H / nz
    n_slab = max(2, round((0.2 if phi < 0.3 else 0.1) * H / width))
    ell = n_slab * width
    z0 = ((nz - n_slab) // 2) * width
    D = float(theory_D_star(phi, E_THEORY, g0="goldshtein")) * sigma ** 2 * gamma
    production = min(120.0, max(25.0, 6 * ell ** 2 / D))
    raw["run"] = {"equilibrate_time": 1.0 if quick else 10.0,
                  "time": 2.0 if quick else round(production, 1),
                  "sample_interval": t_col / 5, "frame_interval": 2.0}
    raw["diffusion"] = {"enabled": True, "msd_every": max(1, int(round(0.1 / (t_col / 5)))),
                        "vacf_particles": 1000, "vacf_samples": 3000}
    raw["labelling"] = {"z0": z0, "thickness": ell,
                        "p": [1.0, 0.5, 0.2], "bins": 10}
    return tomli_w.dumps(raw)


def run(out_dir="docs/reproduction/unbounded", runs_dir="runs/reproduce-unbounded",
        quick: bool = False, scheduler=None, n_workers=None, progress=True, log=print,
        from_csv=None):
    """Run the study and write the comparison and the figures into ``out_dir``.

    With ``from_csv`` (a stored ``comparison.csv``) nothing is run: the comparison and the
    figures are rebuilt from its measured columns (:func:`rebuild_comparison`).
    """
    from . import sweep_case_files

    out_dir = Path(out_dir)
    if from_csv is not None:
        return rebuild_comparison(from_csv, out_dir, quick=quick)
    runs_dir = Path(runs_dir) / ("quick" if quick else "full")
    table = sweep_case_files([(name, case_file(name, quick)) for name in CASES], runs_dir,
                             "reproduce-unbounded", scheduler, n_workers, progress, log)
    rows = []
    for name, (_, row) in zip(CASES, table.iterrows(), strict=True):
        summ_path = Path(row["run_dir"]) / "summary.json"
        summ = json.loads(summ_path.read_text()) if summ_path.exists() else {}
        rows.append(_row(name, summ, row["run_dir"]))
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_tables(rows, out_dir, quick)
    _figures(rows, out_dir)
    u1 = Path(rows[0]["run_dir"])
    if (u1 / "run.h5").exists():
        from ..report import analyse

        analyse(u1, write_html=False)
        shutil.copy(u1 / "figures" / "profiles.png", out_dir / "U1_profiles.png")
    if (u1 / "collision_profiles.json").exists():
        from ..analysis.collisions import CollisionProfiles

        slice_e_figure(CollisionProfiles.load(u1 / "collision_profiles.json"),
                       out_dir / "U1_mean_e_slices.png", THESIS["U1"]["mean_e"])
    return rows


def slice_e_figure(cp, path, thesis_mean=None, label="U1"):
    """Thesis Fig. 4.3(a): the mean restitution of the collisions in each slice,
    ē_k = Σ e / (number of collisions) over the collisions whose contact point lies in slice k
    (docs/physics.md §4.4), against z/H, with ±1 standard deviation of the per-window values, the
    run's collision-weighted mean over all slices and the thesis's mean ``thesis_mean``.
    ``cp`` is a :class:`~granflow.analysis.collisions.CollisionProfiles`. Returns
    ``(z/H, ē per slice, overall mean)``.
    """
    from ..report import figures

    z = cp.z / cp.L[2]
    e = np.asarray(cp.mean_e, float)
    n = np.asarray(cp.collisions, float)
    overall = float(np.sum(e * n) / np.sum(n))
    fig, ax = figures.figure(figsize=(4.5, 5))
    ax.errorbar(e, z, xerr=cp.mean_e_std, fmt="o-", ms=3, capsize=2, lw=0.8, label=f"{label}, per slice")
    ax.axvline(overall, color="k", ls="--", lw=0.8, label=f"all collisions {overall:.4f}")
    if thesis_mean is not None:
        ax.axvline(thesis_mean, color="C3", ls=":", lw=1.2, label=f"thesis {thesis_mean:g}")
    ax.set_xlabel("mean e of the slice's collisions")
    ax.set_ylabel("z / H")
    ax.set_title(f"{label}: restitution across the height ({cp.n_windows} windows)", fontsize=9)
    ax.legend(fontsize=8)
    figures.save(fig, path)
    return z, e, overall


def rebuild_comparison(csv_path, out_dir, quick: bool = False):
    """Rebuild ``comparison.csv``, ``comparison.md`` and the figures in ``out_dir`` from the
    measured columns (:data:`MEASURED`) of a stored ``comparison.csv``, recomputing every theory
    column; no simulation is run (``U1_profiles.png`` needs the run and is left as it is).
    Returns the rows.
    """
    rows = [_with_theory(r) for r in read_measured(csv_path, MEASURED)]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_tables(rows, out_dir, quick)
    _figures(rows, out_dir)
    return rows


def _row(name, s, run_dir):
    case = load_case(name)
    r = {"case": name, "phi": case.particles.phi, "gamma": case.shear_rate, "N": case.N,
         "run_dir": run_dir, "status": s.get("status")}
    for key in MEASURED[6:]:
        r[key] = s.get(key)
    if s.get("T_x") and s.get("T_z"):
        r["Tx_over_Tz"] = s["T_x"] / s["T_z"]
    return _with_theory(r)


def _anisotropy(r):
    """The measured shape of ⟨CC⟩ for the collision average: (T_x/T_z, 1, 1); only T_x/T_z is
    recorded, so T_y = T_z is assumed (its effect on e_eff is ~1e-5).
    """
    return None if r.get("Tx_over_Tz") is None else (r["Tx_over_Tz"], 1.0, 1.0)


def _with_theory(r):
    """Add the theory columns to the measured row ``r`` (docs/physics.md §8, §8.6)."""
    case = load_case(r["case"])
    law = case.collision
    phi, sigma, gamma = r["phi"], case.sigma, r["gamma"]
    aniso = _anisotropy(r)
    velocity_dependent = law.restitution == "velocity-dependent"
    alpha = law.alpha if velocity_dependent else 0.0
    r["e0"] = law.e0
    if r.get("T_star") is not None:
        # the law averaged over a Maxwellian at the measured T: a check of the measured mean e,
        # and the e_eff the run effectively had
        av = collision_averages(r["T_star"] * (sigma * gamma) ** 2, sigma, gamma, law.e0,
                                law.V0, alpha, aniso)
        r["mean_e_at_measured_T"] = av["mean_e"]
        r["e_eff_at_measured_T"] = av["e_eff"]
        e_m = av["e_eff"]
        for g0 in G0S:
            # dissipation and stress of the theory at the measured T* (not at its own T*):
            # their ratio is T*_theory(e_m)/T*_measured (docs/physics.md §8.1)
            g = float(g0_value(phi, g0))
            r[f"Gamma_star_at_measured_T_{g0}"] = (
                12.0 / math.sqrt(math.pi) * av["one_minus_e_eff2"] * phi**2 * g
                * r["T_star"] ** 1.5)
            r[f"S_xz_star_at_measured_T_{g0}"] = (
                float(viscosity_ratio(phi, e_m, g0=g)) * 4.0 / (3.0 * math.sqrt(math.pi))
                * (1.0 + e_m) * phi**2 * g * math.sqrt(r["T_star"]))
    for g0 in G0S:
        sc = effective_restitution(phi, sigma, gamma, law.e0, law.V0, alpha, g0=g0,
                                   anisotropy=aniso)
        r[f"e_eff_{g0}"] = sc.e_eff
        for variant in VARIANTS:
            e = {"e0": law.e0, "mean_e": r.get("mean_e"), "e_eff": sc.e_eff}[variant]
            keys = (f"T_star_theory_{g0}_{variant}", f"D_star_theory_{g0}_{variant}",
                    f"S_xz_star_theory_{g0}_{variant}", f"Gamma_star_theory_{g0}_{variant}")
            if e is None:
                r.update(dict.fromkeys(keys))
                continue
            r[keys[0]] = float(theory_T_star(phi, e, g0=g0))
            r[keys[1]] = float(theory_D_star(phi, e, g0=g0))
            r[keys[2]] = float(theory_S_xz_star(phi, e, g0=g0))
            r[keys[3]] = float(theory_Gamma_star(phi, e, g0=g0))
    for k, v in THESIS.get(r["case"], {}).items():
        r[f"thesis_{k}"] = v
    return r


def _span(values):
    """'a to b' of a list of per-cent differences (the conclusions' ranges), signed."""
    values = [v for v in values if v is not None]
    if not values:
        return "–"
    lo, hi = f"{min(values):+.1f}", f"{max(values):+.1f}"
    return f"{lo} %" if lo == hi else f"{lo} % to {hi} %"


def _cases(names):
    return ", ".join(names) if names else "none"


def _sheared_excess(phi, e, path):
    """measured/theory (CS) of D*_z in the constant-e sheared runs of the φ-grid study
    (docs/reproduction/phi-grid), interpolated linearly in φ and then in e to (phi, e); None
    when that study's comparison is not there or e is outside its e range.
    """
    if path is None or not Path(path).exists():
        return None
    with open(path, newline="") as f:
        recs = [r for r in csv.DictReader(f) if float(r["e"]) < 1.0 and r.get("D_star_msd")]
    by_e: dict[float, list[tuple[float, float]]] = {}
    for r in recs:
        by_e.setdefault(float(r["e"]), []).append(
            (float(r["phi"]), float(r["D_star_msd"]) / float(r["D_star_theory_cs"])))
    es = sorted(by_e)
    if len(es) < 1 or not es[0] <= e <= es[-1]:
        return None
    at_phi = []
    for x in es:
        pts = sorted(by_e[x])
        at_phi.append(float(np.interp(phi, [p for p, _ in pts], [q for _, q in pts])))
    return float(np.interp(e, es, at_phi))


def _dT(r, g0, v):
    """measured/theory − 1 of T* [%]."""
    return _pct(r["T_star"], r[f"T_star_theory_{g0}_{v}"])


def _dD(r, g0, v):
    """measured (MSD)/theory − 1 of D*_z [%]."""
    return _pct(r.get("D_star_msd_z"), r[f"D_star_theory_{g0}_{v}"])


def _conclusions(rows, phi_grid_csv=None):
    """The 'What it shows' text, every number computed from ``rows`` (and, for D*, from the
    φ-grid study's ``phi_grid_csv`` when it exists).
    """
    tol = AGREE_PERCENT
    ok = [r for r in rows if r.get("T_star") is not None and r.get("mean_e") is not None]
    if not ok:
        return ["No finished run: no conclusions."]
    errs = [100 * r["D_star_msd_z_error"] / r["D_star_msd_z"] for r in ok
            if r.get("D_star_msd_z") and r.get("D_star_msd_z_error") is not None]
    out = ["## What it shows", "",
           f"Generated from the tables above; \"agrees\" means |measured/theory − 1| ≤ {tol:g} %, "
           "the accuracy to expect of first-order Enskog theory"
           + ("" if not errs else f" (the MSD D* standard errors are at most {max(errs):.1f} %)")
           + ".", ""]
    dev = [abs(r["mean_e"] - r["mean_e_at_measured_T"]) for r in ok]
    gap = [r["mean_e"] - r["e_eff_at_measured_T"] for r in ok]
    eff = [r["e_eff_cs"] for r in ok]
    out += [
        "**Restitution.** The law e(V_n) averaged over the collisions of a Maxwellian at the "
        f"measured T (and T_x/T_z) reproduces the measured mean e of every run to within "
        f"{max(dev):.1g}. The dissipation-equivalent e_eff at the measured T is below the mean e "
        f"by {min(gap):.4f}–{max(gap):.4f}: it weights each collision by its energy V_n², and "
        "the fast collisions are the most inelastic. Solved together with the theory's T*, "
        f"e_eff = {min(eff):.4f}–{max(eff):.4f} (CS g0; "
        + ", ".join(f"{r['case']} {r['e_eff_cs']:.4f}" for r in ok if r["case"] in ("U1", "U10"))
        + f"). Against the e0 = {ok[0]['e0']:g} at which the thesis evaluates the theory, e_eff "
        + "is higher for " + _cases([r["case"] for r in ok if r["e_eff_cs"] > r["e0"]])
        + " and lower for " + _cases([r["case"] for r in ok if r["e_eff_cs"] <= r["e0"]])
        + " (by shear rate: "
        + "; ".join(f"γ = {g:g} s⁻¹: {min(r['e_eff_cs'] for r in ok if r['gamma'] == g):.4f}–"
                    f"{max(r['e_eff_cs'] for r in ok if r['gamma'] == g):.4f}"
                    for g in sorted({r["gamma"] for r in ok}))
        + ").", "",
        "**T\\*.** measured/theory − 1, all cases:", ""]
    for g0, label in G0S.items():
        for v, vlabel in VARIANTS.items():
            agree = [r["case"] for r in ok if abs(_dT(r, g0, v)) <= tol]
            out.append(f"- {label} g0 at {vlabel}: {_span([_dT(r, g0, v) for r in ok])}; agrees "
                       f"for {len(agree)} of {len(ok)} ({_cases(agree)}).")
    good = [r for r in ok if abs(_dT(r, "cs", "e_eff")) <= tol]
    bad = [r for r in ok if abs(_dT(r, "cs", "e_eff")) > tol]
    out += ["", "The last column of the stress table splits each T* deviation exactly: at the "
            "measured T*, the theory's T*/measured T* = (1 + ΔΓ*)/(1 + Δp*_xz), the theory's "
            "dissipation over its stress.", ""]
    if good:
        out.append(f"With e_eff and the CS g0 the theory agrees for {_cases([r['case'] for r in good])} "
                   f"({_span([_dT(r, 'cs', 'e_eff') for r in good])}); there the measured stress "
                   "and dissipation are both within "
                   f"{_span([r['d_stress_at_T'] for r in good] + [r['d_diss_at_T'] for r in good])} "
                   "of the theory's at the measured T*.")
    for r in bad:
        if r["d_stress_at_T"] is None or r["d_diss_at_T"] is None:
            out.append(f"It does not agree for {r['case']} (φ = {r['phi']:g}, "
                       f"{_dT(r, 'cs', 'e_eff'):+.1f} %); its stress or dissipation is not recorded.")
            continue
        stress, dissipation = r["d_stress_at_T"], r["d_diss_at_T"]
        # T*_theory/T*_measured = (1 + ΔΓ*)/(1 + Δp*_xz): the larger excess is the explanation
        if abs(stress) >= abs(dissipation):
            which, why = "shear stress", (
                f"the measured p*_xz is {stress:+.1f} % off the theory's, the measured Γ* only "
                f"{dissipation:+.1f} %: the theory's viscosity, more than its dissipation, is off "
                "at this density")
        else:
            which, why = "dissipation", (
                f"the measured Γ* is {dissipation:+.1f} % off the theory's, the measured p*_xz "
                f"only {stress:+.1f} %: the theory's dissipation, more than its viscosity, is "
                "off at this density")
        out.append(
            f"It does not agree for {r['case']} (φ = {r['phi']:g}, {_dT(r, 'cs', 'e_eff'):+.1f} %). "
            f"The measurement that explains it is the {which}: at the measured T* {why}, and "
            "the theory's T* moves by their ratio.")
    gs_e0 = [_dT(r, "goldshtein", "e0") for r in ok]
    gs_eff = [_dT(r, "goldshtein", "e_eff") for r in ok]
    diss = {g0: [_pct(r.get("Gamma_star"), r.get(f"Gamma_star_at_measured_T_{g0}")) for r in ok]
            for g0 in G0S}
    # "two errors cancelling" is said only where the numbers show it: the Goldshtein theory
    # agrees at e0 but not at e_eff, e_eff > e0, its g0 is below CS, and the measured
    # dissipation sides with CS
    cancel = [r for r in ok if abs(_dT(r, "goldshtein", "e0")) <= tol
              and abs(_dT(r, "goldshtein", "e_eff")) > tol and r["e_eff_goldshtein"] > r["e0"]
              and float(g0_value(r["phi"], "goldshtein")) < float(g0_value(r["phi"], "cs"))]
    worst = {g0: max((abs(v) for v in diss[g0] if v is not None), default=math.inf)
             for g0 in G0S}
    sides_cs = bool(math.isfinite(worst["cs"]) and math.isfinite(worst["goldshtein"])
                    and worst["cs"] < worst["goldshtein"])
    decide = ("The measurement that decides is the dissipation at the measured T*: the measured "
              f"Γ* is {_span(diss['cs'])} off the CS theory and {_span(diss['goldshtein'])} off "
              "the Goldshtein theory.")
    if cancel and sides_cs:
        out += ["",
                f"The Goldshtein g0 at e0 agrees for {_cases([r['case'] for r in cancel])} ("
                + ", ".join(f"{_dT(r, 'goldshtein', 'e0'):+.1f} %" for r in cancel)
                + f"; all cases {_span(gs_e0)}), but that is two errors cancelling: at the runs' "
                f"e_eff it gives " + ", ".join(f"{_dT(r, 'goldshtein', 'e_eff'):+.1f} %" for r in cancel)
                + " there. e0 is too low (too much dissipation, T* too low) and the Goldshtein g0 "
                "is below the CS value at these φ (too few collisions, T* too high). " + decide, ""]
    else:
        out += ["", f"The Goldshtein g0: {_span(gs_e0)} at e0, {_span(gs_eff)} at e_eff. "
                + decide, ""]
    groups: dict[tuple, list] = {}
    for r in ok:
        groups.setdefault((r["phi"], r["N"]), []).append(r)
    for group in groups.values():
        if len({r["gamma"] for r in group}) < 2:
            continue
        lo, hi = sorted(group, key=lambda r: r["gamma"])[0], sorted(group, key=lambda r: r["gamma"])[-1]
        out.append(
            f"Shear rate: {lo['case']} and {hi['case']} (φ = {lo['phi']:g}, N = {lo['N']}, γ = "
            f"{lo['gamma']:g} and {hi['gamma']:g} s⁻¹) measure T* = {lo['T_star']:.3g} and "
            f"{hi['T_star']:.3g}. At the fixed e0 the theory has one T* for both "
            f"({_dT(lo, 'goldshtein', 'e0'):+.1f} % and {_dT(hi, 'goldshtein', 'e0'):+.1f} % with "
            f"GS, {_dT(lo, 'cs', 'e0'):+.1f} % and {_dT(hi, 'cs', 'e0'):+.1f} % with CS); e_eff "
            f"({lo['e_eff_cs']:.4f}, {hi['e_eff_cs']:.4f}: faster shear, faster collisions, lower "
            f"e) gives {_dT(lo, 'cs', 'e_eff'):+.1f} % and {_dT(hi, 'cs', 'e_eff'):+.1f} % (CS).")
    with_d = [r for r in ok if r.get("D_star_msd_z") is not None]
    if with_d:
        agree_d = {g0: [r["case"] for r in with_d if abs(_dD(r, g0, "e_eff")) <= tol]
                   for g0 in G0S}
        out += ["",
                "**D\\*.** measured (MSD)/theory − 1 with e_eff: "
                f"{_span([_dD(r, 'cs', 'e_eff') for r in with_d])} "
                f"(CS), {_span([_dD(r, 'goldshtein', 'e_eff') for r in with_d])} (GS); at e0: "
                f"{_span([_dD(r, 'cs', 'e0') for r in with_d])} (CS), "
                f"{_span([_dD(r, 'goldshtein', 'e0') for r in with_d])} (GS). With e_eff it agrees "
                f"for {_cases(agree_d['cs'])} (CS) and {_cases(agree_d['goldshtein'])} (GS)."]
        ref = [(r, _sheared_excess(r["phi"], r["e_eff_cs"], phi_grid_csv)) for r in with_d]
        if all(x is not None for _, x in ref):
            out.append(
                "Where it does not, the measurement is above the theory, increasingly with φ: "
                "measured/CS theory = "
                + ", ".join(f"{1 + _dD(r, 'cs', 'e_eff') / 100:.2f} ({r['case']})" for r, _ in ref)
                + ". The measurement that explains it is the constant-e sheared runs of the "
                "φ-grid study (docs/reproduction/phi-grid), interpolated to the same φ and e_eff: "
                "their measured/CS-theory ratios are "
                + ", ".join(f"{x:.2f}" for _, x in ref)
                + ", so the rest of the difference, "
                + _span([_pct(1 + _dD(r, "cs", "e_eff") / 100, x) for r, x in ref])
                + ", is what the velocity-dependent law and the box leave. The excess is the "
                "theory's (its D* misses the correlated collisions of a dense sheared fluid), not "
                "the restitution law's; the Goldshtein agreement at low φ is its lower g0 "
                "standing in for it.")
        lab = [_pct(r["D_star_labelling"], r["D_star_msd_z"]) for r in with_d
               if r.get("D_star_labelling") is not None]
        gk = [_pct(r["D_star_gk_z"], r["D_star_msd_z"]) for r in with_d if r.get("D_star_gk_z") is not None]
        out += ["", f"Labelling/MSD − 1: {_span(lab)}; Green–Kubo/MSD − 1: {_span(gk)}."]
    return out


def _write_tables(rows, out_dir, quick):
    for r in rows:
        # the measured stress and dissipation against the theory's at the measured T*
        r["d_stress_at_T"] = _pct(r.get("pxz_star"), r.get("S_xz_star_at_measured_T_cs"))
        r["d_diss_at_T"] = _pct(r.get("Gamma_star"), r.get("Gamma_star_at_measured_T_cs"))
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(out_dir / "comparison.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)

    def pm(r, k):
        v, e = r.get(k), r.get(k + "_error")
        return _fmt(v) + (f" ± {_fmt(e, 2)}" if v is not None and e is not None else "")

    def pc(value):
        return "–" if value is None else f"{value:+.1f}"

    lines = ["# Unbounded shear: U1–U10 against kinetic theory and the thesis", "",
             ("Quick smoke run (1 s + 2 s per case): not converged." if quick else
              "Full run (`granflow reproduce unbounded`); the theory columns and the text are "
              "recomputed from the stored measurements by "
              "`granflow.reproduction.unbounded.rebuild_comparison`."),
             "Theory: Lun et al. kinetic theory for smooth inelastic spheres (docs/physics.md §8) "
             "with the Carnahan–Starling (CS) and the Goldshtein (GS) g0, each at three constant "
             "e: the law's e0 (the thesis's method), the run's measured mean ⟨e⟩, and the "
             "self-consistent dissipation-equivalent e_eff of the law e(V_n) (docs/physics.md "
             "§8.6). Thesis values from docs/physics.md §12.2. Δ = measured/theory − 1 in per cent.",
             "", "## Restitution", "",
             "| case | φ | γ | T_x/T_z | mean e | law's ⟨e⟩ at measured T | e_eff at measured T | "
             "e_eff self-consistent CS / GS | thesis |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        thesis = ", ".join(f"{k[7:]} {v:g}" for k, v in r.items() if k.startswith("thesis_"))
        lines.append(
            f"| {r['case']} | {r['phi']:g} | {r['gamma']:g} | {_fmt(r.get('Tx_over_Tz'), 3)} | "
            f"{_fmt(r.get('mean_e'), 4)} | {_fmt(r.get('mean_e_at_measured_T'), 4)} | "
            f"{_fmt(r.get('e_eff_at_measured_T'), 4)} | {_fmt(r['e_eff_cs'], 4)} / "
            f"{_fmt(r['e_eff_goldshtein'], 4)} | {thesis or '–'} |")
    for title, meas, theo, delta in (("T*", "T_star", "T_star_theory", _dT),
                                     ("D*_z (MSD)", "D_star_msd_z", "D_star_theory", _dD)):
        names = [f"{G0S[g]} {VARIANTS[v]}" for g in G0S for v in VARIANTS]
        lines += ["", f"## {title}", "",
                  "| case | φ | γ | measured | " + " | ".join(names) + " | "
                  + " | ".join(f"Δ {n}" for n in names) + " |",
                  "|---|---|---|---|" + "---|" * (2 * len(names))]
        for r in rows:
            lines.append(
                f"| {r['case']} | {r['phi']:g} | {r['gamma']:g} | "
                f"{pm(r, meas) if meas != 'T_star' else _fmt(r.get(meas))} | "
                + " | ".join(_fmt(r[f"{theo}_{g}_{v}"]) for g in G0S for v in VARIANTS) + " | "
                + " | ".join(pc(delta(r, g, v)) if r.get(meas) is not None else "–"
                             for g in G0S for v in VARIANTS) + " |")
    lines += ["", "## Self-diffusion by method", "",
              "| case | D*_z MSD | D*_z Green–Kubo | D* labelling | labelling/MSD − 1 | thesis MSD |",
              "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {pm(r, 'D_star_msd_z')} | {pm(r, 'D_star_gk_z')} | "
                     f"{pm(r, 'D_star_labelling')} | "
                     f"{pc(_pct(r.get('D_star_labelling'), r.get('D_star_msd_z')))} | "
                     f"{_fmt(r.get('thesis_D_star_msd'))} |")
    lines += ["", "## Stress and dissipation at the measured T*", "",
              "The theory (CS g0, e_eff of the law at the measured T) evaluated at the measured T*: "
              "stress S*_xz = (μ_s/ω) ω*, ω* = (4/(3√π))(1 + e)φ²g0√T*, and dissipation "
              "Γ* = (12/√π)(1 − e²)φ²g0 T*^{3/2} (docs/physics.md §8.1); the Goldshtein dissipation "
              "for comparison. Their ratio is the theory's own T* over the measured one.", "",
              "| case | p*_xz | Γ* | S*_xz theory | Δ p*_xz | Γ* theory CS / GS | Δ Γ* CS / GS | "
              "(1 + ΔΓ*)/(1 + Δp*_xz) |",
              "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = (None if r["d_stress_at_T"] is None or r["d_diss_at_T"] is None else
                 (1 + r["d_diss_at_T"] / 100) / (1 + r["d_stress_at_T"] / 100))
        lines.append(
            f"| {r['case']} | {_fmt(r.get('pxz_star'))} | {_fmt(r.get('Gamma_star'))} | "
            f"{_fmt(r.get('S_xz_star_at_measured_T_cs'))} | {pc(r['d_stress_at_T'])} | "
            f"{_fmt(r.get('Gamma_star_at_measured_T_cs'))} / "
            f"{_fmt(r.get('Gamma_star_at_measured_T_goldshtein'))} | {pc(r['d_diss_at_T'])} / "
            f"{pc(_pct(r.get('Gamma_star'), r.get('Gamma_star_at_measured_T_goldshtein')))} | "
            f"{_fmt(ratio, 4)} |")
    lines += [""] + _conclusions(rows, Path(out_dir).parent / "phi-grid" / "comparison.csv")
    (out_dir / "comparison.md").write_text("\n".join(lines) + "\n")


def _figures(rows, out_dir):
    from ..report import figures

    phi_grid = np.linspace(0.1, 0.5, 81)
    phi = np.array([r["phi"] for r in rows])
    gamma = np.array([r["gamma"] for r in rows])
    e0 = rows[0]["e0"]

    def arr(k):
        return np.array([np.nan if r.get(k) is None else r[k] for r in rows], float)

    fig, ax = figures.figure(figsize=(6, 4))
    for (g0, label), colour in zip(G0S.items(), ("C0", "C1"), strict=True):
        ax.plot(phi_grid, theory_T_star(phi_grid, e0, g0=g0), "-" if g0 == "cs" else "--",
                color=colour, lw=1, label=f"theory {label} g0, e = e0 = {e0:g}")
        ax.plot(phi, arr(f"T_star_theory_{g0}_e_eff"), "^" if g0 == "cs" else "v", color=colour,
                mfc="none", ms=10, label=f"theory {label} g0, self-consistent e_eff")
    ax.plot(phi, arr("T_star"), "ko", ms=4, label="granflow U1–U10")
    ax.set_xlabel("φ")
    ax.set_ylabel("T* = T/(σγ)²")
    ax.legend(fontsize=7)
    ax.set_title("steady-shear temperature (thesis Fig. 4.2)")
    figures.save(fig, out_dir / "T_star.png")

    fig, ax = figures.figure(figsize=(6, 4))
    for g, marker in ((2.0, "o"), (4.0, "s")):
        sel = gamma == g
        ax.plot(phi[sel], arr("mean_e")[sel], marker, color="k", label=f"measured mean e, γ = {g:g} 1/s")
        ax.plot(phi[sel], arr("mean_e_at_measured_T")[sel], marker, color="C2", mfc="none", ms=9,
                label=f"law's ⟨e⟩ at measured T, γ = {g:g} 1/s")
        ax.plot(phi[sel], arr("e_eff_cs")[sel], marker, color="C3", mfc="none",
                label=f"e_eff self-consistent (CS), γ = {g:g} 1/s")
    ax.axhline(e0, color="0.5", lw=0.8, ls=":", label="e0")
    ax.set_xlabel("φ")
    ax.set_ylabel("restitution")
    ax.legend(fontsize=6)
    ax.set_title("mean restitution (thesis Fig. 4.3b) and e_eff")
    figures.save(fig, out_dir / "mean_e.png")

    fig, ax = figures.figure(figsize=(6, 4))
    for (g0, label), colour in zip(G0S.items(), ("C0", "C1"), strict=True):
        ax.semilogy(phi_grid, theory_D_star(phi_grid, e0, g0=g0), "-" if g0 == "cs" else "--",
                    color=colour, lw=1, label=f"theory {label} e = e0 = {e0:g}")
        ax.semilogy(phi, arr(f"D_star_theory_{g0}_e_eff"), "^" if g0 == "cs" else "v",
                    color=colour, mfc="none", label=f"theory {label}, e_eff")
    for key, marker, label in (("D_star_msd_z", "o", "MSD"), ("D_star_gk_z", "s", "Green–Kubo"),
                               ("D_star_labelling", "D", "labelling")):
        ax.errorbar(phi, arr(key), yerr=arr(key + "_error"), fmt=marker, ms=4, capsize=2,
                    label=label)
    thesis = [(r["phi"], r[k]) for r in rows for k in ("thesis_D_star_msd",) if k in r]
    if thesis:
        ax.plot(*zip(*thesis, strict=True), "kx", ms=9, label="thesis MSD")
    ax.set_xlabel("φ")
    ax.set_ylabel("D*_z = D/(σ²γ)")
    ax.legend(fontsize=7)
    ax.set_title("self-diffusion (thesis Fig. 4.9)")
    figures.save(fig, out_dir / "D_star.png")

