"""``granflow reproduce dense``: the thesis's dense bounded study (its §4.2; DB1–DB14, DG1, DG2,
NL1), second pass: the inputs the thesis leaves unstated are recovered from as few of its
numbers as possible, and everything else is predicted.

1. **Calibration.** The mean solid fraction comes from one thesis number, DB7's mean wall
   stress S*_z = 11.5: NL1 (DB7 with the top wall loaded at that stress) opens the cell, and the
   mean φ it settles at (:func:`calibrated_phi`) is the φ of every other run. A second
   calibration takes another thesis number, the fluid's φ ≈ 0.50 beside the crystal (its
   Fig. 4.12c): the mean φ at which the start's fluid has it (:func:`fluid_density_phi`, from
   the start's geometry), where every case runs again; DB7's stress at the two gives the
   secant φ of S*_z = 11.5 (:func:`secant_phi`).
2. **Runs** (:func:`variants`): every DB and DG case at that φ from the fcc (100) slab of the
   case files; every DB case from a (111) slab; DB7 from a packing grown by shear
   (``[initial] kind = "sheared-packing"``); DB runs shear a strain of 12 after their
   equilibration; the gravity runs from t = 0 with the TC duration 1e-5 s, and their first
   0.5 s again at 100 Hz; and the sensitivity runs (V0 = 0.33 m/s, a quarter of the cell) of
   the cases near the boundary.
3. **Measurements** (:mod:`~granflow.reproduction.dense_analysis`): sensor-area wall stress,
   both Q6 definitions, profiles; **pages** (:mod:`~granflow.reproduction.dense_report`):
   ``README.md`` with every thesis number beside ours before and now and the verdict by a stated
   rule, ``comparison.md`` with one row per run, ``dense.json``; **figures**
   (:mod:`~granflow.reproduction.dense_figures`).

Re-running with the runs in place analyses them again without re-simulating. ``quick`` runs
0.2 s per case from the case files' start (a smoke test).
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

from .dense_analysis import BOTTOM_REGION, SAMPLE_RATE, _jsonable, analyse_run, band_peak
from .dense_report import FLUID_SUFFIX, STRESS_SUFFIX

__all__ = ["BOTTOM_REGION", "CASES", "SAMPLE_RATE", "analyse_run", "band_peak", "run", "variants"]

CASES = [f"DB{k}" for k in range(1, 15)] + ["DG1", "DG2"]
#: the one thesis number that calibrates the mean solid fraction: DB7's mean S*_z (both walls);
#: NL1 is DB7 with the top wall loaded at that stress, and the density it opens to is the
#: calibrated φ every other case runs at
CALIBRATION_CASE, CALIBRATION_STRESS = "NL1", 11.5
#: every DB run shears this strain γt after its equilibration, so a melting verdict is not a
#: short run's (the case files' 10 s are a strain of 40–60 at γ ≥ 4 s⁻¹, where every crystal has
#: kept or melted long before; with them in full the study took 243 min on 2 workers)
MIN_STRAIN = 12.0
#: the smooth cases whose verdict the earlier pass got wrong, and the near-boundary DB3: each
#: also runs with the thesis's other V0 (0.33 m/s) and in a cell of a quarter of the area
SENSITIVITY_CASES = ("DB3", "DB6", "DB8", "DB11")
#: gravity runs: the TC duration (the bed rests on the wall), and the early window sampled at
#: 100 Hz where the thesis's crystal settles (t* ≈ 3, i.e. 0.23 s at γ = 13 s⁻¹)
GRAVITY_TC, EARLY_TIME, EARLY_FRAME_INTERVAL = 1e-5, 0.5, 0.01
#: the gravity runs at the two calibrated φ run this long [s]: t* = 19.5 at γ = 13 s⁻¹, six
#: times the thesis's settling time (t* ≈ 3) and 65 periods of its t* ≈ 0.3
GRAVITY_TIME = 1.5


def db_run_length(case) -> list[str]:
    """The overrides of a DB run's length: :data:`MIN_STRAIN` of shear after the case's
    equilibration, in about 120 frames whatever the length (the Q6(t) curves need no more).
    """
    time = MIN_STRAIN / case.apparent_shear_rate
    return [f"run.time={time!r}", f"run.frame_interval={max(0.1, time / 120)!r}"]


def calibrated_phi(summary: dict, case) -> float:
    """Mean φ of a loaded-wall run: N (π/6) σ³ over L_x L_y ⟨gap⟩ (the case's φ scaled by
    H/⟨gap⟩, since the case fixes σ from φ at the gap H).
    """
    return float(case.particles.phi * case.L[2] / summary["mean_gap"])


def variants(phi: float, quick: bool = False) -> list[tuple[str, str, list[str]]]:
    """The runs of the study: (run name, built-in case, overrides).

    At the stress-calibrated ``phi`` (run names as the cases, e.g. ``DB7``, ``DB7-111``):

    * every DB and DG case from the fcc (100) slab (the case files' start);
    * every DB case from a (111) slab;
    * DB7 from a packing sheared until its crystal region orders (``sheared-packing``);
    * the gravity runs from t = 0 (no equilibration, so the settling is seen), with the TC
      duration ``GRAVITY_TC``, over their first ``EARLY_TIME`` at 100 Hz;
    * the sensitivity runs of :data:`SENSITIVITY_CASES` (V0 = 0.33 m/s; a 0.5 × 0.5 m cell).
    """
    from ..config import load_case

    out: list[tuple[str, str, list[str]]] = []
    for name in CASES:
        case = load_case(name)
        base = [f"particles.phi={phi!r}", "run.frame_interval=0.1"]
        if quick:
            base += ["run.equilibrate_time=0.0", "run.time=0.2", "run.frame_interval=0.02"]
        elif name.startswith("DB"):
            base += db_run_length(case)
        if name.startswith("DG"):
            base += [f"collision.tc={GRAVITY_TC!r}", "run.equilibrate_time=0.0"]
            if quick:
                out.append((name, name, base))
            else:  # at NL1's φ only the early window; the full runs are at the calibrated φ
                out.append((f"{name}-early", name, base + [
                    f"run.time={EARLY_TIME!r}", f"run.frame_interval={EARLY_FRAME_INTERVAL!r}"]))
            continue
        out.append((name, name, base))
        if quick:
            continue
        out.append((f"{name}-111", name, base + ["initial.crystal_orientation='111'"]))
        if name == "DB7":
            out.append((f"{name}-sheared", name, base + ["initial.kind='sheared-packing'"]))
        if name in SENSITIVITY_CASES:
            out.append((f"{name}-V0.33", name, base + ["collision.V0=0.33"]))
            n_quarter = round(case.N / 4)
            out.append((f"{name}-quarter", name, base + [
                "box.Lx=0.5", "box.Ly=0.5", f"particles.N={n_quarter}",
                f"walls.count={case.walls.count // 4 if case.walls else 0}"]))
    if not quick:
        out += calibration_variants(fluid_density_phi(), FLUID_SUFFIX, cases=FLUID_CASES)
    return out


#: the second calibration's thesis number: the fluid beside the crystal is at φ ≈ 0.50 (its §4.2
#: and Fig. 4.12c); :func:`fluid_density_phi` turns it into a mean φ, run names end in
#: ``-fluid``
FLUID_CALIBRATION_TARGET = 0.50


def fluid_density_phi(name: str = "DB7", target: float = FLUID_CALIBRATION_TARGET) -> float:
    """The mean φ at which case ``name``'s crystal-plus-fluid start puts its fluid at ``target``
    (rounded to 4 decimals), found from the start's geometry alone: σ follows the mean φ at the
    case's N and cell, the fcc slab of the case's ``crystal_z``, ``crystal_phi`` and orientation
    holds a fixed number of sites, and the fluid is the rest
    (:func:`~granflow.builders.shear_cell.start_fluid_phi`). No run is needed.

    Searched between mean φ 0.50 and 0.56, where the in-plane lattice of the (100) slab of the
    DB cells keeps 18 × 18 cells, so the fluid's φ rises continuously with the mean φ (0.4917 at
    0.547, 0.50 at 0.5558).
    """
    from scipy.optimize import brentq

    from ..builders.shear_cell import start_fluid_phi
    from ..config import load_case

    case = load_case(name)
    ini = case.initial

    def excess(phi):
        c = case.with_overrides([f"particles.phi={phi!r}"])
        return start_fluid_phi(c.N, c.L, c.sigma, ini.crystal_z, ini.crystal_phi,
                               ini.crystal_orientation) - target

    return round(float(brentq(excess, 0.50, 0.56, xtol=1e-7)), 4)


#: the cases run at each calibrated φ. At the stress side those behind the rows that are not
#: melting verdicts (DB5 periodicity; DB7, DB8 stresses and PDFs; DB9, DB10 melted Q6 and PDFs;
#: the gravity runs): every crystal dissolves there, as at NL1's φ, whose runs give the other
#: melting verdicts. At the fluid-density φ every case, from both slabs.
STRESS_CASES = ("DB5", "DB7", "DB8", "DB9", "DB10", "DG1", "DG2")
FLUID_CASES = tuple(CASES)


def calibration_variants(phi: float, suffix: str, starts: bool = True,
                         cases=None) -> list[tuple[str, str, list[str]]]:
    """Every DB and DG case at ``phi`` (run names end in ``suffix``), as at NL1's φ: DB runs to
    a strain of 12 after their equilibration, gravity runs from t = 0 with their 100 Hz window.
    With ``starts``, every DB case also from a (111) slab (close-packed layers parallel to the
    walls, the orientation a crystal grown by shear takes: Ackerson & Pusey, Phys. Rev. Lett.
    61, 1033, 1988), and DB8 also with V0 = 0.33 m/s.
    """
    from ..config import load_case

    out: list[tuple[str, str, list[str]]] = []
    for key, name, over in variants(phi, quick=True):
        if cases is not None and name not in cases and not (starts and name.startswith("DB")):
            continue
        case = load_case(name)
        base = [o for o in over if not o.startswith(("run.", "particles.phi"))]
        base.append(f"particles.phi={phi!r}")
        if name.startswith("DB"):
            base += db_run_length(case)
        else:
            # the settling (t* ≈ 3) and a period of t* ≈ 0.3 fit many times (GRAVITY_TIME)
            base += ["run.frame_interval=0.1", "run.equilibrate_time=0.0",
                     f"run.time={GRAVITY_TIME!r}"]
        out.append((f"{key}{suffix}", name, base))
        if cases is not None and name not in cases:
            out.pop()  # a start variant's case: only the variants below
        if name.startswith("DG"):
            out.append((f"{name}-early{suffix}", name, base + [
                f"run.time={EARLY_TIME!r}", f"run.frame_interval={EARLY_FRAME_INTERVAL!r}"]))
        elif starts and name.startswith("DB"):
            out.append((f"{name}-111{suffix}", name,
                        base + ["initial.crystal_orientation='111'"]))
            if name == "DB8":
                out.append((f"{name}-V0.33{suffix}", name, base + ["collision.V0=0.33"]))
    return out


def run(out_dir="docs/reproduction/dense", runs_dir="runs/reproduce-dense", quick=False,
        scheduler=None, n_workers=None, progress=True, log=print):
    """The study (see the module docstring): NL1's loaded-wall φ, the runs at it and at the
    fluid-density φ, the stress-calibrated φ from DB7 at those two, the runs at that, then the
    analysis, the pages and the figures in ``out_dir``. Returns the analysis of each run by run
    name (see the package docstring for the arguments).
    """
    from ..config import load_case

    t_call = time.time()
    out_dir = Path(out_dir)
    runs_dir = Path(runs_dir) / ("quick" if quick else "full")
    sweep = _Sweeper(runs_dir, scheduler, n_workers, progress, log)
    cal_over = ["run.time=0.5", "run.equilibrate_time=0.2"] if quick else []
    cal_case = load_case(CALIBRATION_CASE).with_overrides(cal_over)
    row = sweep([(CALIBRATION_CASE, CALIBRATION_CASE, cal_over)], "calibration")[CALIBRATION_CASE]
    if row["status"] not in ("finished", "skipped"):
        raise RuntimeError(f"the calibration run {CALIBRATION_CASE} did not finish: {row['error']}")
    phi_nl1 = round(calibrated_phi(_summary(row), cal_case), 4)
    phi_fluid = fluid_density_phi()
    log(f"calibration: {CALIBRATION_CASE} at S*_z = {CALIBRATION_STRESS} opens to phi = {phi_nl1}")
    plan = variants(phi_nl1, quick)
    # DB7 at both φ first: the secant needs them, and the rest then fills both workers
    first = [v for v in plan if v[0] in ("DB7", f"DB7{FLUID_SUFFIX}")]
    rows = sweep(first)
    phi_stress = phi_nl1
    rest = [v for v in plan if v not in first]
    if not quick:
        phi_stress = secant_phi(phi_nl1, _summary(rows["DB7"]), phi_fluid,
                                _summary(rows[f"DB7{FLUID_SUFFIX}"]))
        log(f"calibration: DB7's S*_z = {CALIBRATION_STRESS} at phi = {phi_stress} (secant)")
        rest += calibration_variants(phi_stress, STRESS_SUFFIX, starts=False, cases=STRESS_CASES)
    rows.update(sweep(sorted(rest, key=_expected_cost, reverse=True)))
    rows[CALIBRATION_CASE] = row
    t_analysis = time.perf_counter()
    results = analyse_all(rows, n_workers)
    calibration = {"phi_nl1": phi_nl1, "phi_stress": phi_stress,
                   "phi_fluid": phi_fluid}
    write_pages(results, out_dir, calibration,
                study_cost(results, runs_dir, t_analysis, sweep.ran, n_workers, t_call), quick)
    return results




def secant_phi(phi_a: float, summary_a: dict, phi_b: float, summary_b: dict) -> float:
    """The φ at which DB7's mean S*_z is :data:`CALIBRATION_STRESS`, from DB7 at two φ: the
    secant of ln S*_z against φ (S*_z rises nearly exponentially with φ in a dense flow).
    """
    def stress(s):
        return 0.5 * (s["wall_stress_top_star"] + s["wall_stress_bottom_star"])

    la, lb = math.log(stress(summary_a)), math.log(stress(summary_b))
    phi = phi_a + (math.log(CALIBRATION_STRESS) - la) * (phi_b - phi_a) / (lb - la)
    return round(phi, 4)


class _Sweeper:
    """Runs lists of (name, case, overrides) as sweeps in one folder; remembers whether any
    run was simulated (not all skipped as finished).
    """

    def __init__(self, runs_dir, scheduler, n_workers, progress, log):
        self.runs_dir, self.scheduler, self.n_workers = Path(runs_dir), scheduler, n_workers
        self.progress, self.log, self.ran = progress, log, False

    def __call__(self, plan, sub: str | None = None) -> dict:
        from ..config import load_case
        from . import sweep_case_files

        folder = self.runs_dir / sub if sub else self.runs_dir
        built = {key: load_case(base).with_overrides(over + [f"name={key!r}"])
                 for key, base, over in plan}
        # a start that cannot be built (a sheared packing that never ordered) fails the same
        # way again: its recorded error stands instead of another attempt
        known = {}
        for key, case in built.items():
            err = folder / case.config_id() / "error.txt"
            if err.exists() and "StartError:" in err.read_text():
                last = [ln for ln in err.read_text().splitlines() if "StartError:" in ln][-1]
                known[key] = {"status": "failed", "error": last.strip(), "run_dir": None}
        plan = [p for p in plan if p[0] not in known]
        cases = [(key, built[key].to_dict()) for key, _, _ in plan]
        if not cases:
            return known
        table = sweep_case_files(cases, folder, f"reproduce-dense{'-' + sub if sub else ''}",
                                 self.scheduler, self.n_workers, self.progress, self.log)
        self.ran |= bool((table["status"] == "finished").any())
        rows = {key: dict(r) for (key, _, _), (_, r) in zip(plan, table.iterrows(), strict=True)}
        return {**rows, **known}


def _expected_cost(plan_entry) -> float:
    """A rough cost of one run for the order of submission (longest first, so the last runs
    of a sweep are short and both workers stay busy): gravity runs cost the most, then the
    collision rate, which grows with γ, times the simulated time.
    """
    from ..config import load_case

    key, base, over = plan_entry
    case = load_case(base).with_overrides(over)
    rate = case.apparent_shear_rate * (4.0 if case.gravity_z else 1.0)
    return rate * (case.run.time or 0.0) * case.N


def _summary(row: dict) -> dict:
    return json.loads((Path(row["run_dir"]) / "summary.json").read_text())


def analyse_all(rows: dict, n_workers=None) -> dict:
    """:func:`analyse_run` of every finished row (in ``n_workers`` processes, default 2); a run
    that did not finish keeps its status and error.
    """
    from concurrent.futures import ProcessPoolExecutor

    done = {k: Path(r["run_dir"]) for k, r in rows.items()
            if r["status"] in ("finished", "skipped")}
    with ProcessPoolExecutor(max_workers=n_workers or 2) as pool:
        futures = {k: pool.submit(cached_analysis, d) for k, d in done.items()}
        results = {}
        for k, r in rows.items():
            results[k] = (futures[k].result() if k in futures else
                          {"status": r["status"], "error": r.get("error")})
    return results


#: the analysis of a run is kept beside it, so an interrupted study does not redo it
ANALYSIS_CACHE = "dense_analysis.pkl"


def _analysis_stamp(run_dir: Path) -> str:
    """What the cached analysis depends on: the analysis code and the run's files."""
    import hashlib

    from . import dense_analysis

    h = hashlib.sha256(Path(dense_analysis.__file__).read_bytes())
    for name in ("run.h5", "summary.json"):
        f = Path(run_dir) / name
        if f.exists():
            st = f.stat()
            h.update(f"{name}:{st.st_size}:{st.st_mtime_ns}".encode())
    return h.hexdigest()


def cached_analysis(run_dir: Path) -> dict:
    """:func:`analyse_run`, read back from ``run_dir/dense_analysis.pkl`` when neither the
    analysis code nor the run changed since it was written (a pickle: the results hold
    arrays and fitted PDF objects, and the file never leaves the machine that wrote it).
    """
    import pickle

    path, stamp = Path(run_dir) / ANALYSIS_CACHE, _analysis_stamp(run_dir)
    if path.exists():
        try:
            with open(path, "rb") as f:
                saved = pickle.load(f)
            if saved.get("stamp") == stamp:
                return saved["result"]
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, KeyError):
            pass
    result = analyse_run(run_dir)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        pickle.dump({"stamp": stamp, "result": result}, f)
    tmp.replace(path)
    return result


def study_cost(results: dict, runs_dir: Path, t_analysis: float, ran: bool, n_workers,
               t_call: float = 0.0) -> dict:
    """Runs, the sum of their wall seconds, and the span of the runs this call simulated: from
    the first one's start to the last one's end (each run's ``summary.json`` time less its wall
    seconds; a run finished before ``t_call``, the call's start as a Unix time, was reused, not
    simulated); plus this call's analysis. Without new runs the stored figure of the call that
    ran them is kept (``runs_dir/cost.json``).
    """
    path = Path(runs_dir) / "cost.json"
    finished = [r for r in results.values() if r.get("wall_seconds") is not None]
    cost = {"runs": len(results), "workers": n_workers or 2,
            "run_minutes": sum(r["wall_seconds"] for r in finished) / 60.0}
    if ran or not path.exists():
        ends, starts = [], []
        for r in finished:
            f = Path(r["run_dir"]) / "summary.json"
            if f.exists() and f.stat().st_mtime >= t_call:
                ends.append(f.stat().st_mtime)
                starts.append(f.stat().st_mtime - r["wall_seconds"])
        span = (max(ends) - min(starts)) / 60.0 if ends else 0.0
        cost["simulated"], cost["reused"] = len(ends), len(finished) - len(ends)
        cost["run_span_minutes"] = span
        cost["analysis_minutes"] = (time.perf_counter() - t_analysis) / 60.0
        cost["study_minutes"] = span + cost["analysis_minutes"]
        path.write_text(json.dumps(cost, indent=1) + "\n")
        return cost
    return json.loads(path.read_text())


def write_pages(results: dict, out_dir: Path, calibration: dict | None, cost: dict,
                quick: bool = False) -> None:
    """``dense.json``, ``comparison.md`` (one row per run), ``README.md`` and the figures."""
    from .dense_figures import write_figures
    from .dense_report import readme, run_table

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    before_path = out_dir / "dense_before.json"
    before = json.loads(before_path.read_text()) if before_path.exists() else {}
    # the figures show the runs at the fluid-density φ, where a crystal exists beside its
    # fluid as in the thesis's figures (NL1 is NL1)
    from .dense_report import calibration_view

    view = calibration_view(results, FLUID_SUFFIX)
    write_figures(view if any(k.startswith("DB") for k in view) else results, out_dir)
    (out_dir / "dense.json").write_text(json.dumps(_jsonable(results), indent=1) + "\n")
    (out_dir / "comparison.md").write_text(
        "# Dense study: every run\n\n" + "\n".join(run_table(results)) + "\n")
    (out_dir / "README.md").write_text(readme(results, before, calibration or {}, cost, quick))

