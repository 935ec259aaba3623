"""``granflow reproduce diffusion-figures``: the self-diffusion figures of the thesis's §4.1
(Figs. 4.4–4.8, 4.10, 4.11) from three runs, with the fitted numbers beside the thesis's.

Runs (one sweep, :func:`granflow.reproduction.sweep_case_files`):

* U1 (φ = 0.185) and U10 (φ = 0.453), Lees–Edwards shear at γ = 2 s⁻¹, with MSD and
  Green–Kubo on the fly (``[diffusion]``) and nonequilibrium labelling (``[labelling]``,
  p = 1, 0.5, 0.2) through a slab in the middle of the box (0.2 H thick in U1, as in the
  thesis; 0.1 H in U10, the thesis's "thinner" layer), its faces on cell faces;
* BL1 (φ̄ = 0.35 between two walls of hemispheres moving at ±γH/2), labelled through a layer
  next to the top wall (the cell faces nearest to 0.8 H and 0.96 H, the thesis's layer
  0.3 ≤ z ≤ 0.46 below a wall at 0.5 in its centred frame).

Then it writes into ``out_dir``:

* ``fig4_4_msd.png``: ⟨Δz²⟩(t) of U1 and U10 with the linear fits, D* = slope/(2σ²γ);
* ``fig4_5_vacf.png``: ⟨C_z(0)C_z(t)⟩ of U1 with its fit a e^(−bt) and the thesis's curve;
* ``fig4_6_labelled_content.png``: n(t) against t* = γt for the three p, U1 and U10;
* ``fig4_7_labelled_profiles.png``: C_L(z) with linear fits and ū_{z,L}(z) with the hyperbolic
  fit a1 + a2/(z − z0*), U1 and U10, with the sample spread as error bars;
* ``fig4_8_labelled_flux.png``: C_L ū_{z,L}(z) with its mean across the slab;
* ``fig4_10_snapshot.png``: y–z projections of all and of the labelled (p = 1) centres in the
  U1 layer at the end of the run;
* ``fig4_11_bounded_layer.png``: BL1's layer next to the wall: φ of all and of the labelled
  particles, and their mean v_z;
* ``fits.csv``: every fitted number with its standard error, the thesis's (or theory's) value,
  the difference, the tolerance and whether they agree; ``README.md`` generated from it.

Conventions: z in the thesis's frame is z − H/2 (the thesis puts the box centre at 0), so the
hyperbola's asymptote z0* is reported as z0* − H/2. In a steady labelled slab C_L ū_{z,L} = J_L
is constant and C_L = g (z − z_c) is linear, so the hyperbola is exactly a1 = 0, a2 = J_L/g = −D,
z0* = z_c: the fitted (a1, a2, z0*) are checked against these too.

``quick`` runs 3 s + 8 s of U1 and 1 s + 2 s of U10 and BL1 (a smoke test; U1's D* and n∞ are
already within a few per cent).

``from_csv``: rebuild ``README.md`` from a stored ``fits.csv`` without running anything. The page
needs only that table (whose ``source = run`` rows carry each run's MSD record, steady labelling
record and wall time) and the case files of :func:`case_file`; the figures need the runs' curves
and are not redrawn: the page lists the ones found beside the csv.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from ..box import CELL_MARGIN
from ..config import load_case
from ..theory import T_star as theory_T_star
from ..theory import collision_frequency
from . import fmt

CASES = ("U1", "U10", "BL1")
#: (equilibrate, production) [s] of each case: full study and quick mode
RUN_TIMES = {False: {"U1": (10.0, 60.0), "U10": (5.0, 40.0), "BL1": (10.0, 40.0)},
             True: {"U1": (3.0, 8.0), "U10": (1.0, 2.0), "BL1": (1.0, 2.0)}}
P = (1.0, 0.5, 0.2)
#: the thesis's numbers (its §4.1 text and figure captions)
THESIS = {
    "U1": {"D_star_msd": 0.765, "D_star_gk": 0.751, "vacf_a": 0.0149, "vacf_b": 9.0,
           "a1": -0.00135, "a2": -0.00152, "z0_centred": -0.125},
    "U10": {"D_star_msd": 0.0958, "a1": -0.00044, "a2": -0.00032, "z0_centred": -0.1},
    "U1/U10": {"msd_slope_ratio": 4.5},
}
#: relative part of the agreement tolerance: |measured − reference| ≤ 2 × (standard error)
#: + REL_TOL × |reference|. The thesis quotes no error bars and not its run lengths; 5 % is
#: the spread between the estimates of one D* by its three methods in our runs and the thesis's.
REL_TOL = 0.05
#: the thesis's labelling layer for BL1, in its centred frame, and the wall above it [m]
BL1_LAYER = (0.3, 0.46)


def _slab(case, thickness_fraction):
    """(z0, ℓ) of a slab of about ``thickness_fraction`` H in whole cells of the widest grid,
    centred (its faces must be cell faces: their crossings are cell-crossing events).
    """
    H = case.L[2]
    nz = int(math.floor(H / (case.sigma * CELL_MARGIN)))
    width = H / nz
    n_slab = max(2, round(thickness_fraction * H / width))
    return ((nz - n_slab) // 2) * width, n_slab * width


def _wall_layer(case):
    """(z0, ℓ) of BL1's layer: the cell faces nearest to the thesis's layer shifted to a box
    from 0 to H.
    """
    H = case.L[2]
    nz = int(math.floor(H / (case.sigma * CELL_MARGIN)))
    width = H / nz
    lo = round((BL1_LAYER[0] + H / 2) / width) * width
    hi = round((BL1_LAYER[1] + H / 2) / width) * width
    return lo, hi - lo


def case_file(name: str, quick: bool) -> str:
    """The TOML of case ``name`` with the study's run lengths and measurements."""
    import tomli_w

    case = load_case(name)
    raw = case.to_dict()
    eq, prod = RUN_TIMES[quick][name]
    raw["run"] = {"equilibrate_time": eq, "time": prod}
    if name == "BL1":
        z0, ell = _wall_layer(case)
        raw["run"].update(sample_interval=0.05, frame_interval=max(prod / 4, 0.5))
        raw["labelling"] = {"z0": z0, "thickness": ell, "p": [1.0], "bins": 16}
        return tomli_w.dumps(raw)
    phi, sigma, gamma = case.particles.phi, case.sigma, case.shear_rate
    T = float(theory_T_star(phi, 0.93, g0="goldshtein")) * (sigma * gamma) ** 2
    t_col = 1.0 / float(collision_frequency(phi, sigma, T, g0="cs"))
    if name == "U1":
        # the VACF needs samples every ≤ t_col/5
        dt = t_col / 5
        raw["diffusion"] = {"enabled": True, "msd_every": max(1, round(0.1 / dt)),
                            "vacf_particles": 2000, "vacf_samples": 3000}
        z0, ell = _slab(case, 0.2)
    else:
        # U10: only the MSD and the labelling (a VACF is not drawn: it would need samples every
        # ≤ t_col/5 ≈ 2.5 ms, twenty times as many)
        dt = 0.05
        raw["diffusion"] = {"enabled": True, "msd_every": 2, "vacf_particles": 1,
                            "vacf_samples": 20}
        z0, ell = _slab(case, 0.1)
    raw["run"].update(sample_interval=dt, frame_interval=max(prod / 4, 0.5))
    raw["labelling"] = {"z0": z0, "thickness": ell, "p": list(P), "bins": 10}
    return tomli_w.dumps(raw)


#: the figure files, by the key the page lists them under
FIGURE_FILES = {"fig4_4": "fig4_4_msd.png", "fig4_5": "fig4_5_vacf.png",
                "fig4_6": "fig4_6_labelled_content.png", "fig4_7": "fig4_7_labelled_profiles.png",
                "fig4_8": "fig4_8_labelled_flux.png", "fig4_10": "fig4_10_snapshot.png",
                "fig4_11": "fig4_11_bounded_layer.png"}


def run(out_dir="docs/reproduction/diffusion-figures",
        runs_dir="runs/reproduce-diffusion-figures", quick: bool = False, scheduler=None,
        n_workers=None, progress=True, log=print, from_csv=None):
    """Run U1, U10 and BL1 and write the figures, ``fits.csv`` and ``README.md`` into
    ``out_dir``. Returns a dict keyed by case: ``status``, ``run_dir`` and the measured numbers.
    With ``from_csv`` (a stored ``fits.csv``) nothing is run: ``README.md`` is rebuilt from it
    (``quick`` must say how the stored runs were made), and the dict has no ``run_dir``.
    """
    from . import sweep_case_files

    out_dir = Path(out_dir)
    if from_csv is not None:
        from_csv = Path(from_csv)
        rows = read_rows(from_csv)
        meta = _meta_from_rows(rows, quick)
        figs = {k: f for k, f in FIGURE_FILES.items() if (from_csv.parent / f).exists()}
        out_dir.mkdir(parents=True, exist_ok=True)
        _write_readme(meta, rows, figs, out_dir, quick)
        return {name: {"status": "finished" if _get(rows, name, "wall_seconds") else None,
                       **{q["quantity"]: q["measured"] for q in rows if q["case"] == name}}
                for name in CASES}
    runs_dir = Path(runs_dir) / ("quick" if quick else "full")
    table = sweep_case_files([(name, case_file(name, quick)) for name in CASES], runs_dir,
                             "reproduce-diffusion-figures", scheduler, n_workers, progress, log)
    runs = {}
    for name, (_, row) in zip(CASES, table.iterrows(), strict=True):
        runs[name] = _load(name, Path(row["run_dir"]))
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = _fits(runs) + _run_rows(runs)
    _write_csv(rows, out_dir / "fits.csv")
    figs = _figures(runs, rows, out_dir)
    _write_readme(_meta(runs), rows, figs, out_dir, quick)
    return {name: {"status": r["summary"].get("status"), "run_dir": str(r["dir"]),
                   **{f"{q['quantity']}": q["measured"] for q in rows if q["case"] == name}}
            for name, r in runs.items()}


# --- reading a run ------------------------------------------------------------------------------
def _load(name, run_dir):
    s_path = run_dir / "summary.json"
    r = {"name": name, "dir": run_dir, "case": load_case(run_dir / "case.toml")
         if (run_dir / "case.toml").exists() else load_case(name),
         "summary": json.loads(s_path.read_text()) if s_path.exists() else {}}
    for key, file in (("lab", "labelling_curves.npz"), ("dif", "diffusion_curves.npz")):
        path = run_dir / file
        if path.exists():
            with np.load(path) as f:
                r[key] = {k: f[k] for k in f.files}
    return r


# --- the fitted numbers ----------------------------------------------------------------------
def _hyperbola(z, a1, a2, zs):
    return a1 + a2 / (z - zs)


def hyperbolic_fit(lab):
    """(a1 [m/s], a2 [m²/s], z0* [m]) of ū_{z,L} = a1 + a2/(z − z0*) fitted to the labelled mean
    velocity of all label sets together (it does not depend on p), weighted by its standard
    error across the ten time blocks of the steady record; returns (params, standard errors,
    the profile, its standard error).
    """
    from scipy.optimize import curve_fit

    count = lab["count_blocks"].sum(axis=1)  # (NB, B)
    vsum = lab["vsum_blocks"].sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = vsum.sum(axis=0) / count.sum(axis=0)
        u_blocks = vsum / count
    nb = len(u_blocks)
    err = np.nanstd(u_blocks, axis=0, ddof=1) / math.sqrt(nb)
    z = lab["z"]
    ok = np.isfinite(u) & np.isfinite(err) & (err > 0)
    direction_far = lab["slab"][0]  # labelled particles flow down: the far face is the lower one
    guess = (0.0, float(np.mean(u[ok] * (z[ok] - direction_far))),
             direction_far - 0.1 * (lab["slab"][1] - lab["slab"][0]))
    nan3 = np.full(3, np.nan)
    if ok.sum() < 4:
        return nan3, nan3, u, err
    try:
        popt, pcov = curve_fit(_hyperbola, z[ok], u[ok], p0=guess, sigma=err[ok],
                               absolute_sigma=True, maxfev=20000)
    except (RuntimeError, ValueError):
        return nan3, nan3, u, err
    return popt, np.sqrt(np.diag(pcov)), u, err


def concentration_per_p(lab):
    """C_L/p of all label sets together [1/m³] per bin (C_L ∝ p), its standard error across the
    time blocks, and its linear fit (slope [1/m⁴], zero z_c [m]) with their standard errors.
    """
    vol = lab["area"] * (lab["slab"][1] - lab["slab"][0]) / len(lab["z"])
    p = lab["p"]
    c_blocks = (lab["count_blocks"] / lab["samples_blocks"][:, None, None] / vol
                / p[None, :, None]).mean(axis=1)  # (NB, B)
    c = c_blocks.mean(axis=0)
    err = c_blocks.std(axis=0, ddof=1) / math.sqrt(len(c_blocks))
    z = lab["z"]
    (g, b), cov = np.polyfit(z, c, 1, w=1 / np.where(err > 0, err, np.inf), cov="unscaled")
    zc = -b / g
    # error of the zero from the fit's covariance (first order)
    J = np.array([b / g ** 2, -1 / g])
    zc_err = float(np.sqrt(J @ cov @ J))
    return c, err, (float(g), float(np.sqrt(cov[0, 0]))), (float(zc), zc_err)


def plateau(lab, n_blocks=10):
    """n∞ per p (mean of n(t) over the steady record) and its standard error over
    ``n_blocks`` consecutive blocks.
    """
    t, n = lab["times"], lab["n"]
    steady = t >= float(lab["t_steady"])
    out = []
    for k in range(len(lab["p"])):
        parts = np.array_split(n[k, steady], n_blocks)
        means = np.array([b.mean() for b in parts if len(b)])
        out.append((float(n[k, steady].mean()),
                    float(means.std(ddof=1) / math.sqrt(len(means))) if len(means) > 1
                    else math.nan))
    return out


def plateau_drift(lab):
    """Per p, (mean of n(t) over the second half of the steady record) / (over its first half)
    − 1: how far the labelled content was from steady [fraction].
    """
    t, n = lab["times"], lab["n"]
    x = n[:, t >= float(lab["t_steady"])]
    h = x.shape[1] // 2
    return [float(x[k, h:].mean() / x[k, :h].mean() - 1.0) if h else math.nan
            for k in range(len(x))]


def _row(case, quantity, unit, measured, error, reference, source, rel_tol=REL_TOL):
    """One row of ``fits.csv``: the measured value with its standard error, the reference and
    its source, the difference [%], the tolerance 2 × error + ``rel_tol`` × |reference|,
    ``agrees`` (within it), and ``resolved``: False when 2 × error ≥ |reference|, a measurement
    too noisy to tell the reference from zero (then neither agreement nor disagreement is
    claimed).
    """
    r = {"case": case, "quantity": quantity, "unit": unit, "measured": measured, "error": error,
         "reference": reference, "source": source, "difference_percent": None,
         "tolerance": None, "agrees": None, "resolved": None}
    if (reference is not None and measured is not None and math.isfinite(measured)
            and (error is None or math.isfinite(error))):
        err = error if error is not None else 0.0
        tol = 2 * err + rel_tol * abs(reference)
        r["tolerance"] = tol
        r["agrees"] = bool(abs(measured - reference) <= tol)
        r["resolved"] = bool(2 * err < abs(reference)) if reference else True
        if reference:
            r["difference_percent"] = 100.0 * (measured / reference - 1.0)
    return r


def _fits(runs):
    """Every fitted number of the study, one row each (see :func:`_row`)."""
    rows = []
    slopes = {}
    for name in ("U1", "U10"):
        r = runs[name]
        case, s, th = r["case"], r["summary"], THESIS[name]
        scale = case.sigma ** 2 * case.shear_rate
        H = case.L[2]
        dif = r.get("dif", {})
        if "msd_D" in dif:
            D, De = float(dif["msd_D"][2]), float(dif["msd_D_err"][2])
            slopes[name] = (2 * D, 2 * De)
            rows.append(_row(name, "D_star_msd_z", "", D / scale, De / scale, th["D_star_msd"],
                             "thesis"))
        if name == "U1" and "vacf_a" in dif:
            rows.append(_row(name, "D_star_gk_z", "", float(dif["vacf_D"][2]) / scale,
                             float(dif["vacf_D_err"][2]) / scale, th["D_star_gk"], "thesis"))
            a, b = float(dif["vacf_a"][2]), float(dif["vacf_b"][2])
            ae = float(dif["vacf_a_err"][2]) if "vacf_a_err" in dif else None
            be = float(dif["vacf_b_err"][2]) if "vacf_b_err" in dif else None
            rows.append(_row(name, "vacf_a_z", "m²/s²", a, ae, th["vacf_a"], "thesis"))
            rows.append(_row(name, "vacf_b_z", "1/s", b, be, th["vacf_b"], "thesis"))
            # the fit's a is ⟨C_z²⟩ at zero lag: T_z of the run, the explaining measurement
            if s.get("T_z"):
                rows.append(_row(name, "T_z_star", "", s["T_z"] / (case.sigma * case.shear_rate)
                                 ** 2, None, th["vacf_a"] / (case.sigma * case.shear_rate) ** 2,
                                 "thesis (its a/(σγ)²)"))
            if s.get("collision_rate"):
                rows.append(_row(name, "collision_rate", "1/s", s["collision_rate"], None,
                                 None, ""))
        lab = r.get("lab")
        if lab is None:
            continue
        for p, (n_inf, n_err), drift in zip(lab["p"], plateau(lab), plateau_drift(lab),
                                            strict=True):
            rows.append(_row(name, f"n_plateau_p{p:g}", "", n_inf, n_err, p / 2,
                             "theory (p/2: linear C_L from p·C at the entry face to 0)"))
            rows.append(_row(name, f"n_drift_p{p:g}", "", drift, None, None, ""))
        D_lab = s.get("D_star_labelling")
        if D_lab is not None:
            rows.append(_row(name, "D_star_labelling", "", D_lab,
                             s.get("D_star_labelling_error"), th["D_star_msd"],
                             "thesis (its MSD D*)"))
        popt, perr, _, _ = hyperbolic_fit(lab)
        _, _, (g, g_err), (zc, zc_err) = concentration_per_p(lab)
        rows.append(_row(name, "a1", "m/s", float(popt[0]), float(perr[0]), th["a1"], "thesis"))
        rows.append(_row(name, "a2", "m²/s", float(popt[1]), float(perr[1]), th["a2"], "thesis"))
        rows.append(_row(name, "z0_centred", "m", float(popt[2]) - H / 2, float(perr[2]),
                         th["z0_centred"], "thesis"))
        # the hyperbola a steady Fickian slab implies: a1 = 0, a2 = −D, z0* = zero of C_L
        D_m = D_lab * scale if D_lab is not None else None
        rows.append(_row(name, "a2_over_minus_D", "", -float(popt[1]) / D_m if D_m else None,
                         float(perr[1]) / D_m if D_m else None, 1.0,
                         "theory (a2 = −D_labelling)"))
        rows.append(_row(name, "z0_minus_zc", "m", float(popt[2]) - zc,
                         math.hypot(float(perr[2]), zc_err), None, ""))
        rows.append(_row(name, "zc_centred", "m", zc - H / 2, zc_err, None, ""))
        rows.append(_row(name, "slab_z0_centred", "m", float(lab["slab"][0]) - H / 2, None,
                         -0.1 if name == "U1" else None, "thesis" if name == "U1" else ""))
        rows.append(_row(name, "slab_thickness", "m", float(lab["slab"][1] - lab["slab"][0]),
                         None, 0.2 if name == "U1" else None, "thesis" if name == "U1" else ""))
        fp = lab["flux_profile"]
        flat = fp / fp.mean(axis=1, keepdims=True)
        rows.append(_row(name, "flux_profile_spread", "", float(np.std(flat)), None, None, ""))
        del g, g_err
    if "U1" in slopes and "U10" in slopes:
        (s1, e1), (s10, e10) = slopes["U1"], slopes["U10"]
        ratio = s1 / s10
        rows.append(_row("U1/U10", "msd_slope_ratio", "", ratio,
                         ratio * math.hypot(e1 / s1, e10 / s10),
                         THESIS["U1/U10"]["msd_slope_ratio"], "thesis"))
    rows += _bl1_rows(runs.get("BL1"))
    return rows


def bl1_profile(lab):
    """BL1's layer: bin centres z [m], φ of all particles, φ_L of the labelled (p = 1) with its
    standard error, the linear fit of φ_L over the lower half of the layer (away from the wall)
    and the deviation of each bin from it in standard errors.
    """
    sigma = float(lab["sigma"])
    v_p = math.pi * sigma ** 3 / 6
    vol = lab["area"] * (lab["slab"][1] - lab["slab"][0]) / len(lab["z"])
    c_blocks = lab["count_blocks"][:, 0] / lab["samples_blocks"][:, None] / vol
    phi_l = c_blocks.mean(axis=0) * v_p
    err = c_blocks.std(axis=0, ddof=1) / math.sqrt(len(c_blocks)) * v_p
    z = lab["z"]
    lower = np.arange(len(z)) < len(z) // 2
    fit = np.polyfit(z[lower], phi_l[lower], 1)
    dev = (phi_l - np.polyval(fit, z)) / np.where(err > 0, err, np.inf)
    return z, lab["all_density"] * v_p, phi_l, err, fit, dev


def _bl1_rows(r):
    if r is None or "lab" not in r:
        return []
    lab = r["lab"]
    H = r["case"].L[2]
    z, phi_all, phi_l, err, fit, dev = bl1_profile(lab)
    upper = np.arange(len(z)) >= len(z) // 2
    lower = ~upper
    rows = [_row("BL1", "layer_z0_centred", "m", float(lab["slab"][0]) - H / 2, None,
                 BL1_LAYER[0], "thesis", rel_tol=0.1),
            _row("BL1", "layer_top_centred", "m", float(lab["slab"][1]) - H / 2, None,
                 BL1_LAYER[1], "thesis", rel_tol=0.1),
            _row("BL1", "phi_all_min", "", float(np.min(phi_all)), None, None, ""),
            _row("BL1", "phi_all_max", "", float(np.max(phi_all)), None, None, ""),
            _row("BL1", "phi_all_mean_box", "", r["case"].particles.phi, None, None, ""),
            _row("BL1", "phi_L_linear_rms_dev_lower_half", "std. errors",
                 float(np.sqrt(np.mean(dev[lower] ** 2))), None, None, ""),
            _row("BL1", "phi_L_max_dev_upper_half", "std. errors",
                 float(dev[upper][np.argmax(np.abs(dev[upper]))]), None, None, ""),
            _row("BL1", "phi_L_upper_over_linear", "", float(np.mean(
                phi_l[upper] / np.polyval(fit, z[upper]))), None, None, "")]
    return rows


def _write_csv(rows, path):
    keys = list(rows[0])
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float)
                                                     else r[k])) for k in keys})


def read_rows(path) -> list[dict]:
    """The rows of a stored ``fits.csv`` with the types :func:`_row` gives them: numbers as floats,
    ``agrees`` and ``resolved`` as booleans, empty cells as None (text cells as "").
    """
    numbers = ("measured", "error", "reference", "difference_percent", "tolerance")
    rows = []
    with open(path, newline="") as f:
        for rec in csv.DictReader(f):
            r: dict = {}
            for k, v in rec.items():
                if k in numbers:
                    r[k] = None if v == "" else float(v)
                elif k in ("agrees", "resolved"):
                    r[k] = None if v == "" else v == "True"
                else:
                    r[k] = v
            rows.append(r)
    return rows


def _run_rows(runs):
    """``source = run`` rows of ``fits.csv``: what the page says about each run besides its fits —
    the MSD record (twice the longest lag), the steady labelling record and the wall time [s].
    """
    rows = []
    for name in CASES:
        m = _meta(runs)[name]
        for q in ("msd_record", "steady_labelling_record", "wall_seconds"):
            v = m[q]
            rows.append(_row(name, q, "s", None if v is None else float(v), None, None, "run"))
    return rows


def _meta(runs):
    """Per case, what the page needs of a run: its ``case``, ``msd_record``, ``slab`` (centred
    lower and upper face [m] or None), ``steady_labelling_record`` and ``wall_seconds``.
    """
    out = {}
    for name in CASES:
        r = runs[name]
        c, lab, dif = r["case"], r.get("lab"), r.get("dif", {})
        out[name] = {
            "case": c,
            # the MSD's lags reach half its record
            "msd_record": 2 * float(dif["msd_lag"][-1]) if "msd_lag" in dif else None,
            "slab": None if lab is None else (float(lab["slab"][0]) - c.L[2] / 2,
                                              float(lab["slab"][1]) - c.L[2] / 2),
            "steady_labelling_record": _steady_length(r),
            "wall_seconds": r["summary"].get("wall_seconds")}
    return out


def _meta_from_rows(rows, quick):
    """:func:`_meta` rebuilt from the rows of a stored ``fits.csv`` and the study's case files."""
    from ..config import Case

    def val(case, q):
        r = _get(rows, case, q)
        return None if r is None else r["measured"]

    out = {}
    for name in CASES:
        if name == "BL1":
            lo, hi = val(name, "layer_z0_centred"), val(name, "layer_top_centred")
        else:
            lo, ell = val(name, "slab_z0_centred"), val(name, "slab_thickness")
            hi = None if lo is None or ell is None else lo + ell
        out[name] = {"case": Case.from_toml(case_file(name, quick), f"{name} (diffusion-figures)"),
                     "msd_record": val(name, "msd_record"),
                     "slab": None if lo is None or hi is None else (lo, hi),
                     "steady_labelling_record": val(name, "steady_labelling_record"),
                     "wall_seconds": val(name, "wall_seconds")}
    return out


def _get(rows, case, quantity):
    return next((r for r in rows if r["case"] == case and r["quantity"] == quantity), None)


# --- figures -----------------------------------------------------------------------------------
def _figures(runs, rows, out_dir):
    from ..report import figures
    from . import finish

    made = {}
    # Fig 4.4: MSD z of U1 and U10
    fig, ax = figures.figure(figsize=(6, 4))
    for name, color in (("U1", "C0"), ("U10", "C3")):
        d = runs[name].get("dif", {})
        if "msd" not in d:
            continue
        case = runs[name]["case"]
        scale = case.sigma ** 2 * case.shear_rate
        lag, msd = d["msd_lag"], d["msd"][:, 2]
        keep = lag <= d["msd_fit_window"][1]
        step = max(1, int(keep.sum()) // 40)
        ax.plot(lag[keep][::step], msd[keep][::step], "o", mfc="none", color=color,
                label=f"{name} (φ = {case.particles.phi:g})")
        tt = np.linspace(0, lag[keep][-1], 50)
        ax.plot(tt, d["msd_slope"][2] * tt + d["msd_intercept"][2], "-", color=color,
                label=f"fit: D* = {d['msd_D'][2] / scale:.3f} (thesis "
                      f"{THESIS[name]['D_star_msd']:g})")
        ax.axvline(d["msd_fit_window"][0], color=color, lw=0.5, ls=":")
    made["fig4_4"] = finish(fig, ax, out_dir / "fig4_4_msd.png", "t [s]", "⟨Δz²⟩ [m²]",
                            "Fig. 4.4: ⟨Δz²⟩, linear fits right of the dotted lines", legend_size=7)
    # Fig 4.5: VACF z of U1
    d = runs["U1"].get("dif", {})
    if "vacf" in d:
        fig, ax = figures.figure(figsize=(6, 4))
        lag, c = d["vacf_lag"], d["vacf"][:, 2]
        a, b = float(d["vacf_a"][2]), float(d["vacf_b"][2])
        keep = lag <= 6 / b
        ax.plot(lag[keep], c[keep], "o", mfc="none", ms=4, label="U1, simulation")
        tt = np.linspace(0, lag[keep][-1], 200)
        ax.plot(tt, a * np.exp(-b * tt), "-", label=f"fit a e^(−bt): a = {a:.4f} m²/s², "
                                                      f"b = {b:.2f} 1/s")
        ta, tb = THESIS["U1"]["vacf_a"], THESIS["U1"]["vacf_b"]
        ax.plot(tt, ta * np.exp(-tb * tt), "k--", lw=1,
                label=f"thesis: a = {ta:g} m²/s², b = {tb:g} 1/s")
        ax.axhline(0, color="0.5", lw=0.5)
        made["fig4_5"] = finish(fig, ax, out_dir / "fig4_5_vacf.png", "t [s]",
                                "⟨C_z(0) C_z(t)⟩ [m²/s²]",
                                "Fig. 4.5: vertical velocity autocorrelation, U1")
    # Fig 4.6: n(t)
    fig, axes = figures.figure(1, 2, figsize=(11, 4))
    for ax, name in zip(axes, ("U1", "U10"), strict=True):
        lab = runs[name].get("lab")
        if lab is None:
            continue
        gamma = runs[name]["case"].shear_rate
        t = (lab["times"] - lab["times"][0]) * gamma
        for k, p in enumerate(lab["p"]):
            line, = ax.plot(t, lab["n"][k], lw=0.6, label=f"p = {p:g}")
            ax.axhline(p / 2, color=line.get_color(), ls="--", lw=0.8)
        ax.axvline((float(lab["t_steady"]) - lab["times"][0]) * gamma, color="0.5", lw=0.5,
                   ls=":")
        ax.set_xlabel("t* = γ t (from the start of labelling)")
        ax.set_ylabel("n(t) = N_L/(N ℓ/H)")
        ax.set_title(f"({'ab'[name == 'U10']}) {name}: dashed p/2, dotted start of steady state",
                     fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 4.6: labelled content of the slab")
    made["fig4_6"] = figures.save(fig, out_dir / "fig4_6_labelled_content.png")
    # Figs 4.7 and 4.8: profiles and flux
    fig, axes = figures.figure(2, 2, figsize=(11, 8))
    fig2, axes2 = figures.figure(1, 2, figsize=(11, 4))
    for j, name in enumerate(("U1", "U10")):
        lab = runs[name].get("lab")
        if lab is None:
            continue
        H = runs[name]["case"].L[2]
        z = lab["z"] - H / 2
        ax, axv, axf = axes[0, j], axes[1, j], axes2[j]
        for k, p in enumerate(lab["p"]):
            c = lab["concentration"][k]
            line = ax.errorbar(c, z, xerr=lab["concentration_std"][k], fmt="o", ms=4,
                               capsize=2, label=f"p = {p:g}")
            fit = np.polyfit(z, c, 1)
            color = line[0].get_color()
            ax.plot(np.polyval(fit, z), z, "-", color=color, lw=1)
            axv.plot(lab["velocity"][k], z, "o", ms=4, color=color, label=f"p = {p:g}")
            fp = lab["flux_profile"][k]
            axf.errorbar(fp, z, xerr=lab["flux_profile_std"][k], fmt="o", ms=4, capsize=2,
                         color=color, label=f"p = {p:g}: mean {fp.mean():.3g}")
            axf.axvline(fp.mean(), color=color, lw=1)
        popt, _, _, _ = hyperbolic_fit(lab)
        if np.all(np.isfinite(popt)):
            zz = np.linspace(lab["z"][0], lab["z"][-1], 100)
            axv.plot(_hyperbola(zz, *popt), zz - H / 2, "k-", lw=1,
                     label=f"fit: a1 = {popt[0]:.2g}, a2 = {popt[1]:.2g}, "
                           f"z0* = {popt[2] - H / 2:.3f}")
        th = THESIS[name]
        zz = np.linspace(z[0], z[-1], 100)
        axv.plot(_hyperbola(zz, th["a1"], th["a2"], th["z0_centred"]), zz, "k--", lw=1,
                 label="thesis fit")
        ax.set_xlabel("C_L [1/m³]")
        ax.set_ylabel("z − H/2 [m]")
        ax.set_title(f"({'ab'[j]}) {name}: concentration, linear fits", fontsize=9)
        ax.legend(fontsize=7)
        axv.set_xlabel("ū_{z,L} [m/s]")
        axv.set_ylabel("z − H/2 [m]")
        axv.set_title(f"({'cd'[j]}) {name}: velocity, a1 + a2/(z − z0*)", fontsize=9)
        axv.legend(fontsize=7)
        axf.set_xlabel("C_L ū_{z,L} [1/(m² s)]")
        axf.set_ylabel("z − H/2 [m]")
        axf.set_title(f"({'ab'[j]}) {name}: labelled flux, mean through the bins", fontsize=9)
        axf.legend(fontsize=7)
    fig.suptitle("Fig. 4.7: steady profiles of the labelled particles (error bars: spread of "
                 "single samples)")
    fig2.suptitle("Fig. 4.8: steady flux of the labelled particles")
    made["fig4_7"] = figures.save(fig, out_dir / "fig4_7_labelled_profiles.png")
    made["fig4_8"] = figures.save(fig2, out_dir / "fig4_8_labelled_flux.png")
    # Fig 4.10: snapshot of the U1 layer
    lab = runs["U1"].get("lab")
    if lab is not None and "snapshot_positions" in lab:
        case = runs["U1"]["case"]
        H, Ly = case.L[2], case.L[1]
        r = lab["snapshot_positions"]
        inside = (r[:, 2] >= lab["slab"][0]) & (r[:, 2] < lab["slab"][1])
        labelled = lab["snapshot_labels"][0] & inside
        fig, axes = figures.figure(2, 1, figsize=(8, 4.2))
        ms = 1.5
        for ax, sel, what in ((axes[0], inside, "all"), (axes[1], labelled, "labelled (p = 1)")):
            ax.scatter(r[sel, 1], r[sel, 2] - H / 2, s=ms * 4, c="C0" if what == "all" else "C3",
                       lw=0)
            ax.set_xlim(0, Ly)
            ax.set_ylim(lab["slab"][0] - H / 2, lab["slab"][1] - H / 2)
            ax.set_aspect("equal")
            ax.set_ylabel("z − H/2 [m]")
            ax.set_title(f"({'ab'[what != 'all']}) {what}: {int(sel.sum())} centres", fontsize=9)
        axes[1].set_xlabel("y [m]")
        fig.suptitle(f"Fig. 4.10: U1 labelling layer, y–z projection at t = "
                     f"{float(lab['snapshot_time']):.1f} s")
        made["fig4_10"] = figures.save(fig, out_dir / "fig4_10_snapshot.png")
    # Fig 4.11: BL1 near the wall
    b = runs.get("BL1")
    if b is not None and "lab" in b:
        lab = b["lab"]
        H = b["case"].L[2]
        z, phi_all, phi_l, err, fit, _ = bl1_profile(lab)
        zc = z - H / 2
        fig, axes = figures.figure(1, 2, figsize=(11, 4.2))
        axes[0].plot(phi_all, zc, "o", mfc="white", mec="k", label="all particles")
        axes[0].errorbar(phi_l, zc, xerr=err, fmt="o", color="k", ms=4, capsize=2,
                         label="labelled (p = 1)")
        axes[0].plot(np.polyval(fit, z), zc, "k-", lw=0.8,
                     label="linear fit of the lower half, extended")
        axes[1].plot(lab["all_velocity"], zc, "o", mfc="white", mec="k", label="all particles")
        axes[1].plot(lab["velocity"][0], zc, "o", color="k", ms=4, label="labelled (p = 1)")
        axes[1].axvline(0, color="0.5", lw=0.5)
        for ax in axes:
            ax.axhline(H / 2, color="0.3", lw=2)
            ax.set_ylabel("z − H/2 [m] (wall at the top)")
            ax.set_ylim(zc[0] - 0.02, H / 2 + 0.005)
            ax.legend(fontsize=7, loc="lower center")
        axes[0].set_xlabel("φ")
        axes[0].set_title("(a) solid volume fraction in the layer", fontsize=9)
        axes[1].set_xlabel("mean v_z [m/s]")
        axes[1].set_title("(b) vertical velocity in the layer", fontsize=9)
        fig.suptitle("Fig. 4.11: BL1, labelling layer next to the top wall")
        made["fig4_11"] = figures.save(fig, out_dir / "fig4_11_bounded_layer.png")
    return {k: Path(v).name for k, v in made.items()}


# --- the page ----------------------------------------------------------------------------------
def _cell(r, digits=3):
    if r is None:
        return "–"
    m = fmt(r["measured"], digits)
    return m if r["error"] is None else f"{m} ± {fmt(r['error'], 2)}"


def _verdict(r):
    if r is None or r["agrees"] is None:
        return "–"
    if not r["resolved"]:
        return "not resolved (2 × error ≥ |reference|)"
    d = "" if r["difference_percent"] is None else f" ({r['difference_percent']:+.1f} %)"
    return ("agrees" if r["agrees"] else "differs") + d


def _write_readme(meta, rows, figs, out_dir, quick):
    L = ["# Self-diffusion figures of the thesis's §4.1 (Figs. 4.4–4.8, 4.10, 4.11)", "",
         "Generated by `granflow reproduce diffusion-figures`"
         + (" in quick mode (a smoke test: short runs, the numbers are not converged)."
            if quick else "."), ""]
    L += ["## Runs", "",
          "| case | φ | boundary | equilibrate + production [s] | sample interval [s] | "
          "MSD record [s] | labelling slab (z − H/2) [m] | steady labelling record [s] | "
          "run wall time [s] |", "|---|---|---|---|---|---|---|---|---|"]
    resumed: list[str] = []
    for name in CASES:
        m = meta[name]
        c = m["case"]
        slab = "–" if m["slab"] is None else f"{m['slab'][0]:.4f} to {m['slab'][1]:.4f}"
        msd_span = m["msd_record"]
        if msd_span is not None and msd_span < 0.9 * c.run.time:
            resumed.append(name)
        L.append(f"| {name} | {c.particles.phi:g} | {'walls' if c.walled else 'Lees–Edwards'} | "
                 f"{fmt(c.run.equilibrate_time)} + {fmt(c.run.time)} | "
                 f"{fmt(c.run.sample_interval, 3)} | {fmt(msd_span, 3)} | {slab} | "
                 f"{fmt(m['steady_labelling_record'], 3)} | {fmt(m['wall_seconds'], 3)} |")
    total = sum(meta[n]["wall_seconds"] or 0 for n in CASES)
    L += ["", f"The three runs took {total:.0f} s of wall time in all, niced, on a two-core "
          "machine shared with other work, so their CPU time is less. The thesis does not state "
          "its run lengths. These runs are short: the study had to fit beside other work, so "
          "U10 and BL1 have less production than U1. "
          + (f"The MSD record of {', '.join(resumed)} is shorter than its production: the run "
             "was resumed from a checkpoint, and the MSD and VACF records restart at a resume "
             "(the labelling record is checkpointed and covers the whole production). "
             if resumed else "")
          + "The standard errors below come from "
          "consecutive time blocks of each record (ten for the labelling; the observers' block "
          "averages for MSD and VACF) and measure what these lengths leave.", ""]
    L += ["## Numbers against the thesis", "",
          f"Tolerance: |measured − reference| ≤ 2 × standard error + {REL_TOL:.0%} of the "
          "reference (the thesis gives no error bars). All rows are in `fits.csv`.", "",
          "| figure | case | quantity | measured | reference | source | verdict |",
          "|---|---|---|---|---|---|---|"]
    show = [("4.4", "U1", "D_star_msd_z", "D*_z by MSD"),
            ("4.4", "U10", "D_star_msd_z", "D*_z by MSD"),
            ("4.4", "U1/U10", "msd_slope_ratio", "ratio of the MSD slopes"),
            ("4.5", "U1", "vacf_a_z", "VACF fit a [m²/s²]"),
            ("4.5", "U1", "vacf_b_z", "VACF fit b [1/s]"),
            ("4.5", "U1", "D_star_gk_z", "D*_z by Green–Kubo"),
            ("4.5", "U1", "T_z_star", "T_z* = ⟨C_z²⟩/(σγ)² (the fit's a)"),
            ("4.6", "U1", "n_plateau_p1", "n∞, p = 1"),
            ("4.6", "U1", "n_plateau_p0.5", "n∞, p = 0.5"),
            ("4.6", "U1", "n_plateau_p0.2", "n∞, p = 0.2"),
            ("4.6", "U10", "n_plateau_p1", "n∞, p = 1"),
            ("4.6", "U10", "n_plateau_p0.5", "n∞, p = 0.5"),
            ("4.6", "U10", "n_plateau_p0.2", "n∞, p = 0.2"),
            ("4.7", "U1", "a1", "a1 [m/s]"), ("4.7", "U1", "a2", "a2 [m²/s]"),
            ("4.7", "U1", "z0_centred", "z0* − H/2 [m]"),
            ("4.7", "U1", "a2_over_minus_D", "a2/(−D_labelling)"),
            ("4.7", "U10", "a1", "a1 [m/s]"), ("4.7", "U10", "a2", "a2 [m²/s]"),
            ("4.7", "U10", "z0_centred", "z0* − H/2 [m]"),
            ("4.7", "U10", "a2_over_minus_D", "a2/(−D_labelling)"),
            ("4.9", "U1", "D_star_labelling", "D* by labelling"),
            ("4.9", "U10", "D_star_labelling", "D* by labelling")]
    for fig_no, case, q, label in show:
        r = _get(rows, case, q)
        if r is None:
            continue
        L.append(f"| {fig_no} | {case} | {label} | {_cell(r)} | {fmt(r['reference'])} | "
                 f"{r['source'] or '–'} | {_verdict(r)} |")
    L += ["", "## What the numbers say", ""] + _findings(meta, rows)
    L += ["", "## Figures", ""]
    names = {"fig4_4": "Fig. 4.4, mean-square vertical displacement of U1 and U10",
             "fig4_5": "Fig. 4.5, vertical VACF of U1 with its exponential fit",
             "fig4_6": "Fig. 4.6, labelled content n(t) at p = 1, 0.5, 0.2",
             "fig4_7": "Fig. 4.7, labelled concentration and velocity profiles",
             "fig4_8": "Fig. 4.8, labelled flux profiles",
             "fig4_10": "Fig. 4.10, snapshot of the U1 labelling layer",
             "fig4_11": "Fig. 4.11, BL1 layer next to the wall"}
    for key, text in names.items():
        if key in figs:
            L.append(f"* {text}: [{figs[key]}]({figs[key]})")
    (out_dir / "README.md").write_text("\n".join(L) + "\n")


def _findings(meta, rows):
    """The conclusions, each written from the numbers in ``rows`` (and the runs' ``meta``)."""
    out = []
    g = lambda c, q: _get(rows, c, q)  # noqa: E731
    for name in ("U1", "U10"):
        r = g(name, "D_star_msd_z")
        if r is None:
            continue
        if r["agrees"]:
            out.append(f"* {name}: the MSD D*_z = {_cell(r)} agrees with the thesis's "
                       f"{fmt(r['reference'])} ({r['difference_percent']:+.1f} %).")
        else:
            lab = g(name, "D_star_labelling")
            text = (f"* {name}: the MSD D*_z = {_cell(r)} differs from the thesis's "
                    f"{fmt(r['reference'])} by {r['difference_percent']:+.1f} %; the same run's "
                    f"labelling gives {_cell(lab)}")
            t = g(name, "T_z_star")
            if t is not None:
                text += (f", and its T_z* = {fmt(t['measured'])} is "
                         f"{t['difference_percent']:+.1f} % from the thesis's implied "
                         f"{fmt(t['reference'])} (D ∝ √T at fixed φ)")
            out.append(text + ".")
    a, b, t = g("U1", "vacf_a_z"), g("U1", "vacf_b_z"), g("U1", "T_z_star")
    if a is not None and b is not None:
        parts = []
        for r, what in ((a, "a"), (b, "b")):
            parts.append(f"{what} = {_cell(r, 3)} ({'agrees' if r['agrees'] else 'differs'}, "
                         f"{r['difference_percent']:+.1f} %)")
        text = "* U1 VACF: " + ", ".join(parts) + "."
        if not a["agrees"] and t is not None:
            text += (f" The fit's a is ⟨C_z²⟩ = T_z: the run's T_z* = {fmt(t['measured'])} "
                     f"against the thesis's implied {fmt(t['reference'])} "
                     f"({t['difference_percent']:+.1f} %) explains a.")
        if not b["agrees"]:
            cr = g("U1", "collision_rate")
            text += (f" b is a collision-damping rate; the run's collision rate is "
                     f"{fmt(cr['measured'] if cr else None)} 1/s per particle (the thesis does "
                     "not give its own).")
        out.append(text)
    for name in ("U1", "U10"):
        ns = [g(name, f"n_plateau_p{p:g}") for p in P]
        if any(r is None for r in ns):
            continue
        ok = all(r["agrees"] for r in ns)
        vals = ", ".join(f"{_cell(r)}" for r in ns)
        out.append(f"* {name} labelled content: n∞ = {vals} for p = 1, 0.5, 0.2; "
                   + ("each agrees with p/2." if ok else
                      "not every one agrees with p/2: " + ", ".join(
                          f"p = {p:g} {r['difference_percent']:+.1f} %"
                          for p, r in zip(P, ns, strict=True) if not r["agrees"])
                      + f"; over its steady record of {fmt(meta[name]['steady_labelling_record'])} s "
                      "n(t) still changed by " + ", ".join(
                          f"{100 * g(name, f'n_drift_p{p:g}')['measured']:+.1f} %"
                          for p in P) + " from the first half to the second."))
    for name in ("U1", "U10"):
        lab, msd = g(name, "D_star_labelling"), g(name, "D_star_msd_z")
        if lab is None or msd is None or lab["measured"] is None:
            continue
        diff = 100 * (lab["measured"] / msd["measured"] - 1)
        drift = g(name, "n_drift_p1")
        text = (f"* {name} labelling: D* = {_cell(lab)}, {diff:+.1f} % from the same run's MSD "
                f"{_cell(msd)}")
        ell = g(name, "slab_thickness")["measured"] / meta[name]["case"].sigma
        if abs(diff) > 100 * REL_TOL and drift["measured"] > 0.02:
            text += (f"; the labelled content n(t) (p = 1) still grew by "
                     f"{100 * drift['measured']:+.1f} % between the halves of its "
                     f"{fmt(meta[name]['steady_labelling_record'])} s steady record: a slab still filling "
                     "has a flux out of its far face below the steady one, which lowers D.")
        elif abs(diff) > 100 * REL_TOL:
            text += (f"; n(t) (p = 1) was steady (it changed by {100 * drift['measured']:+.1f} % "
                     f"between the halves of its {fmt(meta[name]['steady_labelling_record'])} s steady "
                     f"record), but the slab is only ℓ/σ = {ell:.1f} diameters thick (U1: "
                     f"{g('U1', 'slab_thickness')['measured'] / meta['U1']['case'].sigma:.1f}): "
                     "a labelled particle crosses it in a few collisions, a shorter scale than "
                     "the MSD's long-time slope measures, and the most likely cause of the "
                     "difference.")
        else:
            text += f", within {REL_TOL:.0%}."
        out.append(text)
    for name in ("U1", "U10"):
        a1, a2, z0 = g(name, "a1"), g(name, "a2"), g(name, "z0_centred")
        if a1 is None:
            continue
        ratio, zc = g(name, "a2_over_minus_D"), g(name, "zc_centred")
        if a1["agrees"] is None:
            out.append(f"* {name} hyperbolic fit: did not converge (too few labelled samples "
                       "in the bins).")
            continue
        agree = [r for r in (a1, a2, z0) if r["agrees"] and r["resolved"]]
        text = (f"* {name} hyperbolic fit: a1 = {_cell(a1, 2)}, a2 = {_cell(a2, 2)}, "
                f"z0* − H/2 = {_cell(z0, 3)} against the thesis's {fmt(a1['reference'])}, "
                f"{fmt(a2['reference'])}, {fmt(z0['reference'])}; "
                f"{len(agree)} of 3 agree ("
                + ", ".join(f"{n} {_verdict(r)}" for n, r in (("a1", a1), ("a2", a2),
                                                               ("z0*", z0))) + ").")
        D_th = THESIS[name]["D_star_msd"] * meta[name]["case"].sigma ** 2 \
            * meta[name]["case"].shear_rate
        text += (f" A steady Fickian slab has a1 = 0, a2 = −D and z0* at the zero of C_L: here "
                 f"a2/(−D_labelling) = {_cell(ratio, 3)} and the linear C_L vanishes at "
                 f"z − H/2 = {_cell(zc, 3)}, {abs(z0['measured'] - zc['measured']):.3f} m from "
                 f"the fitted z0*, {zc['measured'] - g(name, 'slab_z0_centred')['measured']:+.3f}"
                 " m from the slab's lower face; the thesis's a2 is "
                 f"{a2['reference'] / -D_th:.2f} × its own −D (MSD) = {-D_th:.3g} m²/s, with "
                 f"a1 = {fmt(a1['reference'])}: its fit is not the pure hyperbola either, and "
                 "a1, a2 and z0* trade off against each other in a fit over one slab.")
        if name == "U1":
            text += (f" The thesis's z0* lies {THESIS['U1']['z0_centred'] + 0.1:+.3f} m from "
                     "its slab's lower face (−0.1).")
        if name == "U10":
            text += (" The thesis does not give U10's layer; ours is "
                     f"{fmt(g(name, 'slab_thickness')['measured'], 3)} m thick, centred.")
        out.append(text)
    bl = [g("BL1", q) for q in ("phi_all_min", "phi_all_max", "phi_L_linear_rms_dev_lower_half",
                                 "phi_L_max_dev_upper_half", "phi_L_upper_over_linear")]
    if all(r is not None for r in bl):
        lo, hi, rms, dmax, ratio = (r["measured"] for r in bl)
        broken = abs(dmax) > 3
        out.append(
            f"* BL1 (Fig. 4.11): φ of all particles in the layer ranges from {lo:.3f} to "
            f"{hi:.3f} (box mean {fmt(g('BL1', 'phi_all_mean_box')['measured'])}). The labelled "
            + (f"φ_L is linear over the lower half of the layer (rms deviation {rms:.1f} "
               "standard errors); " if rms <= 2 else
               f"φ_L deviates from its linear fit already over the lower half of the layer (rms "
               f"{rms:.1f} standard errors); ")
            + "in the half next to the wall it "
            + (f"departs from that line by up to {dmax:+.1f} standard errors (mean ratio to "
               f"the line {ratio:.2f}): the linear profile breaks down near the wall, as the "
               "thesis finds." if broken else
               f"stays within {abs(dmax):.1f} standard errors of that line (mean ratio "
               f"{ratio:.2f}): this run does not resolve the breakdown the thesis reports near "
               "the wall."))
    return out


def _steady_length(r):
    lab = r.get("lab")
    return None if lab is None else float(lab["times"][-1] - lab["t_steady"])
