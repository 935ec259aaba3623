"""The dense study's verdicts and pages: every number the thesis gives for DB1–DB14, DG1, DG2
and NL1 beside ours, before and after the calibration, with the agreement decided by a rule
stated next to each row.

:data:`THESIS_MELTING` and the constants below are the thesis's findings (its §4.2, Table 4.2,
Figs. 4.13–4.31; docs/physics.md §12.2). Every number on the generated pages comes from the
results of :func:`granflow.reproduction.dense.analyse_run` (``results``) and, for the "before"
column, from the stored numbers of the previous pass (``dense_before.json``: mean φ 0.547,
whole-wall stresses, the fcc (100) start only).
"""
from __future__ import annotations

import math

import numpy as np

from . import fmt as _f

#: run names of the runs at the stress-calibrated φ and at the fluid-density φ end in these
STRESS_SUFFIX, FLUID_SUFFIX = "-stress", "-fluid"
#: the thesis's melting verdicts: frictional runs melt, smooth runs keep their crystal except
#: DB12 (γ = 6 s⁻¹, e0 = 0.84, where "phase coexistence is not possible")
THESIS_MELTING = {f"DB{k}": ("melts" if k in (3, 4, 9, 10, 12, 13, 14) else "keeps")
                  for k in range(1, 15)}
#: Q6 of the crystal region after the frictional runs melt it (DB9, DB10)
THESIS_Q6_MELTED = {"DB9": 0.414, "DB10": 0.422}
#: mean S*_z (top, bottom) of DB7 (the calibration) and DB8
THESIS_MEAN_SZ = {"DB7": (11.5, 11.5), "DB8": (4.65, 3.6)}
#: Ŵ_4, Ŵ_6, Ŵ_8, Ŵ_10 of the solid region
THESIS_W_HAT = {4: -0.135, 6: -0.013, 8: 0.057, 10: 0.036}
#: PDF families: (run, wall) → thesis family ("exponential" is a statement about the tail above
#: the mean, "gaussian" about the whole PDF)
THESIS_PDF = {("DB7", "top"): "exponential", ("DB7", "bottom"): "gaussian",
              ("DB8", "top"): "exponential", ("DB8", "bottom"): "gaussian",
              ("DB9", "top"): "gaussian", ("DB10", "top"): "gaussian",
              ("DG1", "bottom"): "exponential", ("DG2", "bottom"): "exponential"}
#: fluid-region and apparent shear rate of the start (Fig. 4.12): 5.6 / 4 s⁻¹
THESIS_FLUID_SHEAR_RATIO = 5.6 / 4.0
#: DG1: settled by t* ≈ 3; DG2: melting and recrystallisation with a period t* ≈ 0.3
THESIS_SETTLE_T_STAR, THESIS_DG2_PERIOD = 3.0, 0.3
#: Q6 of a region, averaged over the last fifth of a run: above CRYSTAL_Q6 the crystal is
#: kept, below FLUID_Q6 it has melted (fcc 0.5745; the global bond-averaged Q6 of a fluid is
#: near 0, because it averages over all bonds)
CRYSTAL_Q6, FLUID_Q6 = 0.3, 0.15
#: a bed is static when its mean velocity is below this fraction of the top wall's speed
STATIC_BED_FRACTION = 0.05
#: a band peak is a tone when its PSD exceeds the band's median this many times
TONE_PROMINENCE = 10.0


def late_mean(q) -> float | None:
    """Mean of a series over its last fifth (None for fewer than 2 values)."""
    if q is None or len(q) < 2:
        return None
    return float(np.mean(np.asarray(q, float)[-max(1, len(q) // 5):]))


#: an ordered region that shears at more than this fraction of the apparent rate is a stack of
#: sliding layers, not a kept crystal
SLIDING_SHEAR_FRACTION = 0.5


def region_shear_fraction(r: dict) -> float | None:
    """|du_x/dz| inside the starting crystal region (least squares over its slices) over the
    apparent shear rate: ≈ 0 for a crystal carried as a plug, ≈ 1 or more for a region that
    shears with the flow (None without a profile).
    """
    z, u, reg, gamma = (r.get(k) for k in ("profile_z", "profile_ux", "crystal_region", "gamma"))
    if z is None or u is None or reg is None or not gamma:
        return None
    z, u = np.asarray(z, float), np.asarray(u, float)
    inside = (z >= reg[0]) & (z <= reg[1])
    if inside.sum() < 3:
        return None
    return float(abs(np.polyfit(z[inside], u[inside], 1)[0]) / gamma)


def melting_verdict(r: dict, key: str = "q6") -> str | None:
    """"keeps", "slides", "partly melts" or "melts" from the late global Q6 of the crystal
    region and its own shear rate: Q6 above ``CRYSTAL_Q6`` is a kept crystal when the region
    moves as a plug, and "slides" when it shears at more than ``SLIDING_SHEAR_FRACTION`` of the
    apparent rate (hexagonal layers that keep their in-plane order and slide over each other,
    the sliding-layer state of sheared crystals: Ackerson & Pusey, Phys. Rev. Lett. 61, 1033,
    1988; a global Q6 of about 0.44 against the fcc's 0.5745).
    """
    q = late_mean(r.get(key))
    if q is None:
        return None
    if q > CRYSTAL_Q6:
        shear = region_shear_fraction(r)
        return "slides" if shear is not None and shear > SLIDING_SHEAR_FRACTION else "keeps"
    return "melts" if q < FLUID_Q6 else "partly melts"


def melting_agrees(ours: str | None, thesis: str) -> bool | None:
    """A thesis "melts" is met by our "melts" or "partly melts"; "keeps" only by "keeps"
    (sliding layers are neither a kept solid nor a melt).
    """
    if ours is None:
        return None
    return ours == "keeps" if thesis == "keeps" else ours in ("melts", "partly melts")


def melting_count(view: dict, suffix: str) -> tuple[int, list[str]]:
    """The melting verdicts of the runs ``<case><suffix>`` in ``view`` (one calibration's runs
    by case name): how many agree with the thesis, and the cases that do not (with our
    verdict). Cases without such a run are not counted.
    """
    ok, wrong = 0, []
    for name, verdict in THESIS_MELTING.items():
        ours = melting_verdict(view.get(f"{name}{suffix}", {}))
        agrees = melting_agrees(ours, verdict)
        if agrees is None:
            continue
        if agrees:
            ok += 1
        else:
            wrong.append(f"{name} ({ours}; thesis: {verdict})")
    return ok, wrong


def _keep_shear(view: dict) -> str:
    """The range of region shear fractions of the (100) runs of ``view`` that keep."""
    kept = [x for k in THESIS_MELTING if k in view and melting_verdict(view[k]) == "keeps"
            if (x := region_shear_fraction(view[k])) is not None]
    return f"{_f(min(kept))}–{_f(max(kept))}" if kept else "–"


def _duration_t_star(r: dict) -> float | None:
    """γ times the last Q6 sample time of a run: the t* its bottom-region series covers."""
    t = r.get("q6_times")
    return float(np.asarray(t)[-1] * r["gamma"]) if t is not None and len(t) else None


def settle_t_star(r: dict) -> float | None:
    """First t* = γt at which the bottom region's global Q6 exceeds CRYSTAL_Q6 (None: never)."""
    q, t = r.get("q6_bottom"), r.get("q6_times")
    if q is None or t is None:
        return None
    above = np.flatnonzero(np.asarray(q) > CRYSTAL_Q6)
    return float(np.asarray(t)[above[0]] * r["gamma"]) if len(above) else None


def pdf_family(r: dict, wall: str, family: str, sensor: bool = True) -> str | None:
    """Our family of the PDF that a thesis statement ``family`` is about: the tail fit for an
    exponential claim, the whole-PDF fit for a Gaussian one (sensor PDFs unless ``sensor`` is
    False or the run has none).
    """
    summ = (r.get(f"sensor_pdf_{wall}_summary") if sensor else None) or r.get(f"pdf_{wall}_summary")
    if not summ:
        return None
    return summ.get("tail_best_fit" if family == "exponential" else "best_fit")


def _word(ok: bool | None) -> str:
    return "–" if ok is None else ("agrees" if ok else "disagrees")


def _within(ours, thesis, rel) -> bool | None:
    return None if ours is None else abs(ours / thesis - 1) <= rel


def thesis_rows(now: dict, before: dict, calibration: str = "stress") -> list[dict]:
    """One row per thesis number or verdict: quantity, role (calibration / prediction), thesis
    value, ours before, ours now, the agreement rule and the verdict (now). ``calibration``:
    "stress" (φ from DB7's S*_z, whose rows are then calibrations) or "fluid" (φ from the
    fluid's density, so DB7's S*_z is a prediction too).
    """
    rows: list[dict] = []

    def add(quantity, role, thesis, b, n, ok, rule):
        rows.append({"quantity": quantity, "role": role, "thesis": thesis, "before": b,
                     "now": n, "verdict": _word(ok), "rule": rule, "ok": ok})

    nl1 = now.get("NL1", {})
    add("NL1: mean φ of DB7 with the top wall held at S*_z = 11.5",
        "calibration input" if calibration == "stress" else "–",
        "not given", "0.547 (our choice)", _f(nl1.get("phi_mean")), None,
        "sets φ for every other run")
    for name in ("DB7", "DB8"):
        t, b_th = THESIS_MEAN_SZ[name]
        for wall, th in (("top", t), ("bottom", b_th)):
            key = f"wall_stress_{wall}_star"
            role = "calibration" if name == "DB7" and calibration == "stress" else "prediction"
            rel = 0.15 if name == "DB7" else 0.25
            add(f"{name} mean S*_z, {wall} wall", role, f"{th:g}",
                _f(before.get(name, {}).get(key)), _f(now.get(name, {}).get(key)),
                _within(now.get(name, {}).get(key), th, rel), f"within {rel:.0%}")
    ratio = {k: _ratio(d.get("DB8", {}).get("wall_stress_top_star"),
                       d.get("DB7", {}).get("wall_stress_top_star")) for k, d in
             (("now", now), ("before", before))}
    add("S*_z DB8 / DB7 (top), the peaks halve", "prediction", "0.40",
        _f(ratio["before"]), _f(ratio["now"]), _within(ratio["now"], 0.40, 0.25), "within 25 %")
    pm = {k: _ratio(_get(d, "DB8", "pdf_top_summary", "peak_to_mean", k == "now"),
                    _get(d, "DB7", "pdf_top_summary", "peak_to_mean", k == "now"))
          for k, d in (("now", now), ("before", before))}
    add("peak/mean of the top-wall stress, DB8 / DB7", "prediction", "≈ 1",
        _f(pm["before"]), _f(pm["now"]), _within(pm["now"], 1.0, 0.2), "within 20 %")
    for name, verdict in THESIS_MELTING.items():
        ours, prev = melting_verdict(now.get(name, {})), melting_verdict(before.get(name, {}))
        extra = [f"{v}: {melting_verdict(now.get(f'{name}-{v}', {})) or '–'}"
                 for v in ("111", "sheared") if f"{name}-{v}" in now]
        add(f"{name} crystal (γ = {_f(now.get(name, {}).get('gamma'))}, "
            f"e0 = {_f(now.get(name, {}).get('e0'))}, μ = {_f(now.get(name, {}).get('mu'))})",
            "prediction", verdict, prev or "–",
            (ours or "–") + (f" ({'; '.join(extra)})" if extra else ""),
            melting_agrees(ours, verdict),
            "late Q6 > 0.3 keeps (slides if the region shears at > 0.5 γ), < 0.15 melts "
            "(fcc (100) start)")
    for name, th in THESIS_Q6_MELTED.items():
        r, rb = now.get(name, {}), before.get(name, {})
        g, loc = late_mean(r.get("q6")), late_mean(r.get("q6_local"))
        ok = None if loc is None or g is None else (abs(loc - th) <= 0.1 * th
                                                    or abs(g - th) <= 0.1 * th)
        add(f"{name} Q6 after melting", "prediction", f"{th:g}",
            f"global {_f(late_mean(rb.get('q6')))}",
            f"global {_f(g)}, per-particle {_f(loc)}", ok,
            "either definition within 10 %")
    w = now.get("DB7", {}).get("W_hat_end") or {}
    wb = before.get("DB7", {}).get("W_hat_end") or {}
    kept = melting_verdict(now.get("DB7", {})) == "keeps"
    add("Ŵ_4, Ŵ_6, Ŵ_8, Ŵ_10 of the solid region (DB7 at the end)", "prediction",
        ", ".join(f"{v:g}" for v in THESIS_W_HAT.values()),
        ", ".join(_f(wb.get(str(k), wb.get(k))) for k in THESIS_W_HAT),
        ", ".join(_f(w.get(k, w.get(str(k)))) for k in THESIS_W_HAT) +
        ("" if kept else " (the crystal melted)"),
        None if not kept else all(abs(w.get(k, np.nan) - v) <= max(0.01, 0.15 * abs(v))
                                  for k, v in THESIS_W_HAT.items()),
        "each within 15 % or 0.01, if the crystal survives")
    for (name, wall), fam in THESIS_PDF.items():
        ours = pdf_family(now.get(name, {}), wall, fam)
        prev = pdf_family(before.get(name, {}), wall, fam, sensor=False)
        add(f"{name} {wall}-wall stress PDF", "prediction", fam, prev or "–",
            f"{ours or '–'} (sensor; whole wall "
            f"{pdf_family(now.get(name, {}), wall, fam, sensor=False) or '–'})",
            None if ours is None else ours == fam,
            "AIC of the tail fit (exponential claims) or of the whole fit (Gaussian claims)")
    per = now.get("DB5", {}).get("periodicity_top") or {}
    perb = before.get("DB5", {}).get("periodicity_top") or {}
    add("DB5 top-wall stress periodic (Fig. 4.25)", "prediction", "periodic",
        str(perb.get("is_periodic", "–")), str(per.get("is_periodic", "–")),
        per.get("is_periodic"), "wavelet ridge persistence and PSD prominence")
    ratio_now = _ratio(now.get("DB7", {}).get("fluid_shear_rate"), now.get("DB7", {}).get("gamma"))
    sheared = now.get("DB7-sheared", {})
    ratio_sh = _ratio(sheared.get("fluid_shear_rate"), sheared.get("gamma"))
    add("fluid-region / apparent shear rate of the start (Fig. 4.12)", "prediction",
        f"{THESIS_FLUID_SHEAR_RATIO:.2f}", _f(_before_fluid_ratio(before.get("DB7", {}))),
        _f(ratio_now) + (f" (sheared start {_f(ratio_sh)})" if ratio_sh else ""),
        _within(ratio_now, THESIS_FLUID_SHEAR_RATIO, 0.15), "within 15 %")
    early = now.get("DG1-early") or now.get("DG1", {})
    ts, tsb = settle_t_star(early), settle_t_star(before.get("DG1", {}))
    # not within the 100 Hz window: the whole run's frames may still show it later
    late = None if ts is not None else settle_t_star(now.get("DG1", {}))
    ts_text = (f"t* = {_f(ts)}" if ts is not None else
               f"t* = {_f(late)} (not in the first {_f(_duration_t_star(early))} of t*)"
               if late is not None else "never (bottom Q6 ≤ 0.3)")
    add("DG1: the crystal settles at the bottom by t* ≈ 3", "prediction", "t* ≈ 3",
        f"t* = {_f(tsb)}", ts_text,
        # a run that measured the bottom region and never ordered disagrees; no run, no verdict
        None if early.get("q6_bottom") is None else (
            ts is not None and ts <= 2 * THESIS_SETTLE_T_STAR), "t* ≤ 6")
    bed, bedb = (now.get("DG1", {}).get("bed_velocity_fraction"),
                 _before_bed(before.get("DG1", {})))
    add("DG1: a static bed under 3–4 flowing layers", "prediction", "bed at rest",
        f"bed at {_f(bedb)} of the wall speed", f"bed at {_f(bed)} of the wall speed",
        None if bed is None else abs(bed) < STATIC_BED_FRACTION, "|u_bed| < 5 % of γH")
    p2 = now.get("DG2", {}).get("periodicity_bottom") or {}
    p2b = before.get("DG2", {}).get("periodicity_bottom") or {}
    tone = p2.get("band_period_t_star")
    add("DG2: partial melting and recrystallisation with a period t* ≈ 0.3", "prediction",
        "t* ≈ 0.3", f"t* = {_f(p2b.get('band_period_t_star'))} "
        f"(× {_f(p2b.get('band_prominence'))})",
        f"t* = {_f(tone)} (× {_f(p2.get('band_prominence'))} the band's median PSD)",
        None if tone is None else (0.2 <= tone <= 0.45
                                   and p2.get("band_prominence", 0) >= TONE_PROMINENCE),
        "strongest bottom-wall PSD peak with t* in [0.1, 3] at 0.2–0.45, ≥ 10 × median")
    return rows


def _get(d, name, sec, key, sensor):
    r = d.get(name, {})
    summ = (r.get(f"sensor_{sec}") if sensor else None) or r.get(sec) or {}
    return summ.get(key)


def _ratio(a, b):
    return None if a is None or b in (None, 0) else a / b


def _before_fluid_ratio(r: dict):
    from .dense_analysis import flow_structure

    if "profile_z" not in r:
        return None
    fs = flow_structure(r["profile_z"], r["profile_ux"], r["profile_phi"], r["sigma"], r["L"][2],
                        r.get("crystal_region"), (-0.5 * r["gamma"] * r["L"][2],
                                                  0.5 * r["gamma"] * r["L"][2]))
    return _ratio(fs.get("fluid_shear_rate"), r["gamma"])


def _before_bed(r: dict):
    from .dense_analysis import flow_structure

    if "profile_z" not in r:
        return None
    fs = flow_structure(r["profile_z"], r["profile_ux"], r["profile_phi"], r["sigma"], r["L"][2],
                        None, (0.0, r["gamma"] * r["L"][2]))
    return fs.get("bed_velocity_fraction")


def thesis_table(sets: list[tuple[str, list[dict]]]) -> list[str]:
    """Rows of :func:`thesis_rows`, one (label, rows) set per calibration, as one Markdown
    table: the thesis, ours before, then ours and the verdict under each calibration.
    """
    head = "| quantity | role | thesis | ours before | " + " | ".join(
        f"{label} | verdict" for label, _ in sets) + " | rule |"
    out = [head, "|" + "---|" * (5 + 2 * len(sets))]
    for k, r in enumerate(sets[0][1]):
        cells = " | ".join(f"{rows[k]['now']} | {rows[k]['verdict']}" for _, rows in sets)
        roles = list(dict.fromkeys(rows[k]["role"] for _, rows in sets))
        role = roles[0] if len(roles) == 1 else "; ".join(
            f"{label.split(',')[0]}: {rows[k]['role']}" for label, rows in sets)
        out.append(f"| {r['quantity']} | {role} | {r['thesis']} | {r['before']} | "
                   f"{cells} | {r['rule']} |")
    return out


def calibration_view(results: dict, suffix: str) -> dict:
    """The runs of one calibration renamed as the cases (``DB7-111-fluid`` → ``DB7-111``),
    with NL1 (the calibration run itself) kept.
    """
    view = {k[: -len(suffix)]: v for k, v in results.items() if k.endswith(suffix)}
    if "NL1" in results:
        view["NL1"] = results["NL1"]
    return view


def sensitivity_rows(now: dict, before: dict, cases, phi_nl1=None, phi_fluid=None,
                     suffix: str = FLUID_SUFFIX) -> list[str]:
    """How each melting verdict moves with φ, the start, V0 and the cell size: the late global
    Q6 of the crystal region and its verdict in every variant that was run.
    """
    columns = [("fcc (100)", ""), ("fcc (111)", "-111"), ("V0 = 0.33 m/s", "-V0.33"),
               ("0.5 × 0.5 m cell", "-quarter")]
    head = ("| case | thesis | " + " | ".join(f"{c}, φ {_f(phi_nl1, 4)}" for c, _ in columns)
            + " | " + " | ".join(f"{c}, φ {_f(phi_fluid, 4)}" for c, _ in columns[:3])
            + " | before (φ 0.547, 2 s + 10 s runs) |")
    out = [head, "|" + "---|" * (3 + len(columns) + 3)]
    for name in cases:
        cells = []
        keys = [f"{name}{v}" for _, v in columns] + [f"{name}{v}{suffix}" for _, v in columns[:3]]
        for r in [now.get(k, {}) for k in keys] + [before.get(name, {})]:
            v = melting_verdict(r)
            cells.append("–" if v is None else f"{v} ({_f(late_mean(r.get('q6')), 2)})")
        out.append(f"| {name} | {THESIS_MELTING.get(name, '–')} | " + " | ".join(cells) + " |")
    return out


def run_table(results: dict) -> list[str]:
    """One row per run: start, φ, Q6 (both definitions) start → end, S*_z, PDF families."""
    out = ["| run | φ | start | Q6 crystal region, global: start → end | per-particle q6: "
           "start → end | Q6 bottom 0.01–0.2 m: start → end | S*_z top / bottom | "
           "sensor PDF top (whole / tail) | sensor PDF bottom (whole / tail) | "
           "impacts per sensor window (top) | wall s |", "|---|" * 11]
    out[-1] = "|" + "---|" * 11
    for name, r in results.items():
        if r.get("status") not in ("finished", "skipped"):
            out.append(f"| {name} | run {r.get('status')}: {_one_line(r.get('error'))} |"
                       + " |" * 10)
            continue
        kind = {"sheared-packing": "sheared packing",
                "crystal-fluid": f"fcc ({r.get('orientation')}) slab"}.get(
                    r.get("initial_kind"), r.get("initial_kind") or "–")

        def se(key, r=r):
            q = r.get(key)
            return "–" if q is None or len(q) < 2 else f"{_f(float(q[0]))} → {_f(late_mean(q))}"

        top = r.get("sensor_pdf_top_summary") or {}
        bot = r.get("sensor_pdf_bottom_summary") or {}
        out.append(
            f"| {name} | {_f(r.get('phi_mean') or r.get('phi'))} | {kind} | {se('q6')} | "
            f"{se('q6_local')} | {se('q6_bottom')} | {_f(r.get('wall_stress_top_star'))} / "
            f"{_f(r.get('wall_stress_bottom_star'))} | {top.get('best_fit', '–')} / "
            f"{top.get('tail_best_fit', '–')} | {bot.get('best_fit', '–')} / "
            f"{bot.get('tail_best_fit', '–')} | {_f(r.get('sensor_top_impacts_per_window'))} | "
            f"{_f(r.get('wall_seconds'))} |")
    return out


def _one_line(text, limit: int = 300) -> str:
    return " ".join(str(text or "").split())[:limit]


CALIBRATION_STRESS = 11.5


def readme(results: dict, before: dict, calibration: dict, cost: dict, quick: bool = False,
           explanations: dict | None = None) -> str:
    """The study's README: calibration, sensor, the thesis table with its tally, both Q6
    definitions, the sensitivity table, the sheared start, and the figures; every number is
    read from ``results`` (this pass), ``before`` (the previous pass) and ``cost``.
    ``explanations`` maps a quantity of :func:`thesis_rows` to the measurement that explains a
    disagreement.
    """
    phi = calibration.get("phi_stress")
    phi_nl1, phi_fluid = calibration.get("phi_nl1"), calibration.get("phi_fluid")
    stress = calibration_view(results, STRESS_SUFFIX)
    if not any(k.startswith("DB") for k in stress):
        stress = results
    fluid = calibration_view(results, FLUID_SUFFIX)
    # the melting verdicts of the cases not run at a calibrated φ: at the stress side those at
    # NL1's φ (the fluid starts below freezing there too), at the fluid-density φ the previous
    # pass's runs
    borrowed: dict[str, list[str]] = {"stress": [], "fluid": []}
    if stress is not results:
        for name in THESIS_MELTING:
            if name not in stress and name in results:
                stress[name] = results[name]
                borrowed["stress"].append(name)
    if any(k.startswith("DB") for k in fluid):
        for name in THESIS_MELTING:
            if name not in fluid and name in before:
                fluid[name] = before[name]
                borrowed["fluid"].append(name)
    rows = thesis_rows(stress, before)
    sets = [(f"φ {_f(phi, 4)} (stress)", rows)]
    sets_views = [(sets[0][0], stress)]
    if any(k.startswith("DB") for k in fluid):
        sets.append((f"φ {_f(phi_fluid, 4)} (fluid density)",
                     thesis_rows(fluid, before, calibration="fluid")))
        sets_views.append((sets[1][0], fluid))
    nl1, db7 = results.get("NL1", {}), results.get("DB7", {})
    out = ["# Dense bounded flows against the thesis: DB1–DB14, DG1, DG2 and NL1", "",
           "Generated by `granflow reproduce dense`" + (" --quick (0.2 s runs: a smoke test, "
                                                        "nothing here is converged)" if quick
                                                        else "") +
           ". Every number on this page is read from the runs (`dense.json`); the per-run table "
           "is `comparison.md`. \"Before\" is the previous pass (mean φ 0.547, our choice; "
           "whole-wall stresses; fcc (100) start only; `dense_before.json`).", ""]
    reused = cost.get("reused") or 0
    per_worker = (cost["run_minutes"] / cost["workers"]
                  if cost.get("run_minutes") is not None and cost.get("workers") else None)
    out += ["**Cost.** " + f"{cost.get('runs', '–')} runs; their wall seconds sum to "
            f"{_f(cost.get('run_minutes'))} min, "
            f"{_f(per_worker)} min per worker on "
            f"{cost.get('workers', '–')} Dask workers. "
            + (f"This call simulated {cost.get('simulated')} of them ({reused} were reused: "
               "the same configuration, already finished by an earlier call), from the first "
               "one's start to the last one's end in " if reused else
               "From the first run's start to the last run's end ")
            + f"{_f(cost.get('run_span_minutes'))} min, then "
            f"{_f(cost.get('analysis_minutes'))} min of analysis "
            f"({_f(cost.get('study_minutes'))} min in all"
            + (f"; {cost['note']}" if cost.get("note") else "") + ").", ""]
    out += ["## Two calibrations of the density, each from one thesis number", ""]
    db7_nl1, db7_s = results.get("DB7", {}), stress.get("DB7", {})
    db7_f = fluid.get("DB7", {})
    if phi is not None:
        out += [
            "The thesis gives no mean φ for its DB cells. Two of its numbers each fix one, and "
            "they disagree; we run both and predict everything else from each.", "",
            f"**From the stress** (DB7's mean S*_z = {CALIBRATION_STRESS:g}). NL1 is DB7 with "
            f"the top wall held at S*_z = {CALIBRATION_STRESS:g}; it opens the cell from "
            f"H = {_f(nl1.get('L', [0, 0, None])[2])} m to a mean gap of "
            f"{_f(nl1.get('mean_gap'), 4)} m, a mean φ of {_f(phi_nl1, 4)}. Its load is "
            "normalised with the nominal γ = 2U/H, which the wider gap lowers: DB7 at "
            f"φ = {_f(phi_nl1, 4)} between fixed walls gives S*_z = "
            f"{_f(db7_nl1.get('wall_stress_top_star'))}, and at φ = {_f(phi_fluid, 4)} "
            f"{_f(db7_f.get('wall_stress_top_star'))}. The secant of ln S*_z between the two "
            f"puts S*_z = {CALIBRATION_STRESS:g} at **φ = {_f(phi, 4)}**; DB7 run there gives "
            f"S*_z = {_f(db7_s.get('wall_stress_top_star'))} (top) and "
            f"{_f(db7_s.get('wall_stress_bottom_star'))} (bottom). σ = "
            f"{_f(db7_s.get('sigma'), 4)} m with the thesis's N = 9679 in 1 × 1 × 0.5 m.", "",
            f"**From the fluid's density** (the thesis's fluid beside the crystal is at "
            f"φ ≈ 0.50, its Fig. 4.12c). Our crystal-plus-fluid start has its fluid at 0.50 at "
            f"a mean φ of **{_f(phi_fluid, 4)}**, found from the start's geometry without a run "
            "(σ follows the mean φ; the fcc (100) slab in 0.26–0.45 m keeps its sites; the "
            "fluid is the rest). DB7's start there puts the fluid at φ = "
            f"{_f((db7_f.get('start') or {}).get('fluid_phi'), 4)} and the slab at "
            f"{_f((db7_f.get('start') or {}).get('crystal_phi'))}; at φ = {_f(phi, 4)} the "
            f"fluid starts at {_f((db7_s.get('start') or {}).get('fluid_phi'))}, below the "
            "hard-sphere freezing density 0.494, so no crystal can coexist with it.", ""]
    sens = db7.get("sensor") or {}
    out += ["## Wall stress on a sensor, as the thesis measured it", "",
            f"- Thesis eq. 3.36 is a stress on a sensor of area A_s. Ours are squares of side "
            f"{_f(sens.get('side_sigma'))}σ ({_f(sens.get('side'))} m, A_s = "
            f"{_f(sens.get('area_sigma2'))} σ²), {sens.get('count', '–')} per wall, moving with "
            f"their wall, sampled at {_f(sens.get('sample_rate'))} Hz (the experiments the thesis "
            "cites sampled at 125 Hz – 2 kHz). Chosen once, on DB7, so that a sensor sees about "
            "one impact per window: DB7 has "
            f"λ = {_f(db7.get('sensor_top_impacts_per_window'))} impacts per sensor per window "
            "on the top wall. The whole wall sees about "
            f"{_f(_whole_wall_impacts(db7))} per window, and a sum of that many impulses is "
            "Gaussian by the central limit theorem.",
            "- Every PDF, periodicity and scalogram below uses these sensors; the whole-wall "
            "family is given beside it.", ""]
    out += sensor_scan_lines([(label, view) for label, view in
                              [(f"φ {_f(phi_nl1, 4)}", results), (f"φ {_f(phi_fluid, 4)}", fluid)]
                              if view.get("DB7", {}).get("sensor_scan")])
    out += ["## The thesis's numbers beside ours", ""]
    for (label, set_rows), (_, view) in zip(sets, sets_views, strict=True):
        counted = [r for r in set_rows if r["ok"] is not None and r["role"] == "prediction"]
        n_ok = sum(bool(r["ok"]) for r in counted)
        melt = [r for r in set_rows if " crystal (" in r["quantity"]]
        m_ok = sum(bool(r["ok"]) for r in melt)
        out.append(f"- At {label}: **{n_ok} of {len(counted)} predictions agree**; of the "
                   f"{len(melt)} melting verdicts **{m_ok} agree** from the fcc (100) slab "
                   "(calibration rows and rows without a number are not counted).")
        ok111, wrong111 = melting_count(view, "-111")
        if ok111 + len(wrong111):
            out.append(
                f"  From the fcc (111) slab, whose close-packed layers lie parallel to the walls "
                "as in a crystal grown by shear (Ackerson & Pusey 1988), "
                f"**{ok111} of {ok111 + len(wrong111)}** agree"
                + (f"; disagreeing: {', '.join(wrong111)}." if wrong111 else "."))
            sliding = [k for k in THESIS_MELTING
                       if melting_verdict(view.get(f"{k}-111", {})) == "slides"]
            if sliding:
                shear = [x for k in sliding
                         if (x := region_shear_fraction(view[f"{k}-111"])) is not None]
                q6 = [x for k in sliding if (x := late_mean(view[f"{k}-111"].get("q6"))) is not None]
                out.append(
                    f"  {len(sliding)} of these (111) slabs slide: their region keeps a global "
                    f"Q6 of {_f(min(q6))}–{_f(max(q6))} while shearing at "
                    f"{_f(min(shear))}–{_f(max(shear))} × the apparent rate, hexagonal layers "
                    "sliding over each other rather than a crystal carried as a plug (the (100) "
                    "slabs that keep shear at "
                    + _keep_shear(view) + " × the apparent rate).")
    parts = []
    if borrowed["stress"]:
        parts.append(f"at the stress side {', '.join(borrowed['stress'])} are the runs at "
                     f"NL1's φ {_f(phi_nl1, 4)}")
    if borrowed["fluid"]:
        parts.append(f"at φ {_f(phi_fluid, 4)} {', '.join(borrowed['fluid'])} are the previous "
                     "pass's runs (2 s + 10 s, a strain of 2.5 at γ = 0.25 and 17–72 above)")
    if parts:
        out.append("- Melting verdicts not run at the calibrated φ: " + "; ".join(parts) + ".")
    out.append("")
    out += thesis_table(sets)
    out += ["", "## Both Q6 definitions", "",
            "- Global Q6 (thesis eq. 3.16): one average of Y_6m over all bonds of the region; "
            "fcc 0.5745, near 0 for a fluid region of thousands of particles. Per-particle q6: "
            "each particle's own Q6 over its bonds, then the mean; fcc 0.5745 too, but a dense "
            "fluid keeps about 0.45.", ""]
    for label, view in sets_views:
        for name, th in THESIS_Q6_MELTED.items():
            r = view.get(name, {})
            g, loc = late_mean(r.get("q6")), late_mean(r.get("q6_local"))
            if g is None or loc is None:
                continue
            closer = "per-particle" if abs(loc - th) < abs(g - th) else "global"
            out.append(f"- {name} at {label}, at the end: global {_f(g)}, per-particle "
                       f"{_f(loc)}; the thesis's {th:g} is closer to the {closer} definition "
                       f"({_f(abs(loc - th) / th * 100, 2)} % against "
                       f"{_f(abs(g - th) / th * 100, 2)} %).")
    cases = [n for n in THESIS_MELTING if any(
        r["quantity"].startswith(f"{n} crystal") and r["ok"] is False for r in rows)]
    cases = list(dict.fromkeys(cases + [n for n in THESIS_MELTING
                                        if f"{n}-V0.33" in results]))
    out += ["", "## What would flip a melting verdict", "",
            "Late global Q6 of the starting crystal region in each variant (keeps > 0.3 when the "
            "region moves as a plug, slides when it shears at more than half the apparent rate; "
            "melts < 0.15): the cases whose verdict disagrees, and those run with every "
            "variant.", ""]
    out += sensitivity_rows(results, before, cases, phi_nl1, phi_fluid)
    sh = results.get("DB7-sheared", {})
    out += ["", "## The crystal grown by shear", ""]
    if sh.get("status") in ("finished", "skipped"):
        sp = (sh.get("start") or {}).get("sheared_packing", {})
        out.append(f"- DB7 from a sheared packing: the region reached Q6 = {_f(sp.get('q6'))} "
                   f"after a strain of {_f(sp.get('strain'))}; then "
                   f"{melting_verdict(sh) or '–'} (late Q6 {_f(late_mean(sh.get('q6')))}).")
    else:
        out.append(f"- DB7 from a packing sheared between irregular walls at φ = "
                   f"{_f(phi_nl1)}: {_one_line(sh.get('error'), 1000) or 'not run'}")
    from pathlib import Path

    phase_csv = Path(__file__).resolve().parents[3] / "docs" / "reproduction" / \
        "phase-diagram" / "phase_diagram.csv"
    out += ["", "## Where we disagree, and the measurement that explains it", ""]
    for (label, set_rows), (_, view) in zip(sets, sets_views, strict=True):
        found = explain(set_rows, view, phase_csv)
        if explanations:
            found.update(explanations)
        out += [f"### At {label}", ""] + [f"- **{q}.** {text}" for q, text in found.items()]
        out.append("")
    out += ["", "## Figures", "", f"Drawn from the runs at φ = {_f(phi_fluid, 4)} (the "
            "fluid-density calibration, where a crystal exists beside its fluid as in the "
            "thesis's figures); NL1's from NL1.", "",
            "| file | thesis | what to look for |", "|---|---|---|"]
    out += [f"| `{f}` | {t} | {w} |" for f, t, w in FIGURE_NOTES]
    return "\n".join(out) + "\n"


#: (file, thesis figure, what to look for) of every figure the study writes
FIGURE_NOTES = [
    ("q6.png", "4.13, 4.24", "global (solid) and per-particle (dotted) Q6 of the crystal region"),
    ("start_profiles.png", "4.12", "the crystal's plateau in φ and its flat u_x"),
    ("signal_pdf_DB7_top.png", "4.18", "stick-slip peaks and the tail above the mean"),
    ("signal_pdf_DB7_bottom.png", "4.21", "the fluid side"),
    ("signal_pdf_DB8_top.png", "4.19", "peaks against DB7's"),
    ("signal_pdf_DB8_bottom.png", "4.22", "the fluid side"),
    ("signal_pdf_DB9_top.png", "4.15", "frictional: Gaussian"),
    ("signal_pdf_DB10_top.png", "4.16", "frictional: Gaussian"),
    ("signal_pdf_DG1_bottom.png", "4.28", "the bed's wall"),
    ("signal_pdf_DG2_bottom.png", "4.31", "the bed's wall"),
    ("signal_pdf_NL1_top.png", "–", "the loaded wall"),
    ("melting_DB9.png", "4.14", "the stress while Q6 falls"),
    ("profiles_frictional.png", "4.17", "no plateau left in φ"),
    ("profiles_smooth.png", "4.20", "crystal next to the top wall, fluid at the bottom"),
    ("profiles_gravity.png", "4.27b", "the bed at the bottom"),
    ("profiles_NL1.png", "–", "the loaded cell beside DB7"),
    ("pdf_family.png", "4.23", "top-wall PDFs at four γ and two e0"),
    ("scalogram_DB5.png", "4.25", "a ridge at one scale = a period"),
    ("scalogram_DB9.png", "4.26", "no ridge"),
    ("q6_gravity.png", "4.27", "bottom region against the starting crystal region"),
    ("partial_melting_DG2.png", "4.30", "Q6 in the first 0.5 s at 100 Hz; the region at two "
     "times 0.3 apart"),
    ("DG1_t3_snapshot.png", "4.27a", "y–z projection at t* = 3"),
    ("DG2_t2_snapshot.png", "4.29", "y–z projection at t* = 2"),
    ("DG1_snapshot.png", "–", "y–z projection at the end"),
    ("DG2_snapshot.png", "–", "y–z projection at the end"),
]


def _fluid_phi(r: dict):
    z, phi, fz = r.get("profile_z"), r.get("profile_phi"), r.get("fluid_z")
    if z is None or fz is None:
        return None
    z, phi = np.asarray(z), np.asarray(phi)
    sel = (z >= fz[0]) & (z <= fz[1])
    return float(phi[sel].mean()) if sel.any() else None


def _whole_wall_impacts(r: dict):
    lam, sens = r.get("sensor_top_impacts_per_window"), r.get("sensor") or {}
    if lam is None or not sens.get("side") or "L" not in r:
        return None
    return lam * r["L"][0] * r["L"][1] / sens["side"] ** 2


#: the hard-sphere freezing and melting densities (Hoover & Ree 1968): a fluid below freezing
#: cannot coexist with a crystal
HS_FREEZING, HS_MELTING = 0.494, 0.545


def _phase_boundary(e0: float, csv_path) -> str | None:
    """The smooth-sphere coexistence boundary of the phase-diagram study at the grid e0
    nearest ``e0``: the shear rates it found coexisting and fluid.
    """
    import csv
    from pathlib import Path

    if not Path(csv_path).exists():
        return None
    with open(csv_path, newline="") as f:
        rows = [(float(r["gamma"]), float(r["e0"]), r["phase"])
                for r in csv.DictReader(f) if float(r["mu"]) == 0.0]
    if not rows:
        return None
    e_grid = min({e for _, e, _ in rows}, key=lambda e: abs(e - e0))
    line = sorted((g, p) for g, e, p in rows if e == e_grid)
    coex = [f"{g:g}" for g, p in line if p == "coexisting"]
    flu = [f"{g:g}" for g, p in line if p == "uniform fluid"]
    def at(rates):
        return f"at γ = {', '.join(rates)} s⁻¹" if rates else "at none of its shear rates"

    return (f"the phase-diagram study (φ 0.547, constant-strain runs) at e0 = {e_grid:g} finds "
            f"coexistence {at(coex)} and a uniform fluid {at(flu)}")


def scan_invariant(scan: list, wall: str) -> list[float]:
    """skewness × √λ of each sensor side of a sensor scan on ``wall``: a compound Poisson sum
    keeps it at ⟨J³⟩/⟨J²⟩^{3/2}, the single impulse's shape, whatever the sensor
    (docs/physics.md eq. 9.0.8).
    """
    return [row[wall]["skewness"] * math.sqrt(row[wall]["impacts_per_window"])
            for row in scan if wall in row and row[wall]["impacts_per_window"] > 0]


#: two walls' skewness × √λ (medians over the sensor sides) within this fraction count as one
#: single-impulse shape; two λ within LAMBDA_SAME as the same impact count
SHAPE_SAME, LAMBDA_SAME = 0.15, 0.05


def _scan_note(inv_t: list, inv_b: list, lams: list, ratio: list) -> str:
    """What one run's sensor scan says about the thesis's pair of shapes (exponential top,
    Gaussian bottom), worded by the numbers: the single-impulse shapes of the two walls, and
    which wall collects more impacts per sensor.
    """
    m_t, m_b, r = float(np.median(inv_t)), float(np.median(inv_b)), float(np.median(ratio))
    same_shape = abs(m_t / m_b - 1) <= SHAPE_SAME
    text = (f"skewness × √λ is {_f(min(inv_t))}–{_f(max(inv_t))} on the top wall and "
            f"{_f(min(inv_b))}–{_f(max(inv_b))} on the bottom over a "
            f"{_f(max(lams) / min(lams), 2)}-fold range of λ (medians {_f(m_t)} and {_f(m_b)}: "
            + ("one single-impulse shape on both walls" if same_shape else
               "the single impulses differ in shape") + "); the top wall takes "
            f"{_f(r, 3)} × the bottom's impacts per sensor. ")
    if not same_shape:
        return text + "The family then depends on more than λ; the table shows it per side."
    if abs(r - 1) <= LAMBDA_SAME:
        return text + ("With one shape and the same λ, every sensor gives both walls the same "
                       "family, so none gives the thesis's pair (exponential top, Gaussian "
                       "bottom).")
    if r > 1:
        return text + ("The thesis's pair (exponential top, Gaussian bottom) needs the "
                       "crystal-side wall to take fewer, larger impacts than the fluid side; "
                       "here it takes more, so no sensor gives it.")
    return text + ("The top wall takes fewer impacts, so a sensor with λ ≈ 1 on the top wall "
                   f"has λ ≈ {_f(1 / r, 2)} on the bottom"
                   + (", Gaussian by the table: that sensor gives the thesis's pair."
                      if 1 / r >= 4 else ", still short of the λ ≳ 4 where the table turns "
                      "Gaussian."))


def sensor_scan_lines(views: list) -> list[str]:
    """The DB7 (and DB8) sensor scans: per sensor side, λ and the whole / tail fit of both
    walls, and what they show about the thesis's pair of shapes (exponential top, Gaussian
    bottom).
    """
    if not views:
        return []
    out = ["### The PDF family against the sensor side", "",
           "The same impulses cut into sensors of four sides (1 kHz). The family follows the "
           "impacts per sensor per window λ, as a compound Poisson sum does (docs/physics.md "
           "eq. 9.0.6: skewness ∝ λ^(-1/2)):", "",
           "| run | side | λ top | top: whole / tail | skewness top | λ bottom | "
           "bottom: whole / tail | skewness bottom |", "|---|---|---|---|---|---|---|---|"]
    notes = []
    for label, view in views:
        for name in ("DB7", "DB8"):
            scan = view.get(name, {}).get("sensor_scan") or []
            for row in scan:
                t, b = row.get("top", {}), row.get("bottom", {})
                out.append(f"| {name}, {label} | {_f(row['side_sigma'])}σ | "
                           f"{_f(t.get('impacts_per_window'))} | {t.get('best_fit', '–')} / "
                           f"{t.get('tail_best_fit', '–')} | {_f(t.get('skewness'))} | "
                           f"{_f(b.get('impacts_per_window'))} | {b.get('best_fit', '–')} / "
                           f"{b.get('tail_best_fit', '–')} | {_f(b.get('skewness'))} |")
            if not scan:
                continue
            inv_t, inv_b = scan_invariant(scan, "top"), scan_invariant(scan, "bottom")
            ratio = [row["top"]["impacts_per_window"] / row["bottom"]["impacts_per_window"]
                     for row in scan if "top" in row and "bottom" in row
                     and row["bottom"]["impacts_per_window"] > 0]
            lams = [row[w]["impacts_per_window"] for row in scan for w in ("top", "bottom")
                    if w in row and row[w]["impacts_per_window"] > 0]
            if inv_t and inv_b and ratio:
                notes.append(f"- {name}, {label}: " + _scan_note(inv_t, inv_b, lams, ratio))
    return out + [""] + notes + [""]


def _momentum_balance(r: dict, thesis) -> str:
    """Why the mean normal stress is the same on both walls of a cell without gravity: the
    particles' z momentum stays bounded, so over a long run the mean normal force of the bottom
    wall on them equals that of the top wall; a top/bottom difference is a short window's.
    """
    top, bottom = r.get("wall_stress_top_star"), r.get("wall_stress_bottom_star")
    text = ("Without gravity the time-mean normal forces of the two walls on the particles are "
            "equal (their z momentum stays bounded), so a long run has one mean S*_z: ours "
            f"bottom / top = {_f(_ratio(bottom, top), 3)}")
    if thesis:
        text += f", the thesis's {_f(thesis[1] / thesis[0], 2)}"
    return text + "."


def explain(rows: list[dict], view: dict, phase_csv=None) -> dict[str, str]:
    """For each row of :func:`thesis_rows` that disagrees, the measurements of ``view`` (the
    runs of one calibration, named as the cases) that explain it: quantity → text.
    """
    out: dict[str, str] = {}
    for row in rows:
        if row["ok"] is not False:
            continue
        q = row["quantity"]
        name = q.split()[0].rstrip(":")
        r = view.get(name, {})
        if " crystal (" in q:
            start = r.get("start") or {}
            fluid_phi = start.get("fluid_phi")
            parts = [f"late global Q6 {_f(late_mean(r.get('q6')))}, per-particle "
                     f"{_f(late_mean(r.get('q6_local')))} after a strain of "
                     f"{_f((r.get('sim_time') or 0) * r.get('gamma', 0))}"]
            if fluid_phi is not None:
                parts.append(f"the fluid beside the slab starts at φ = {_f(fluid_phi)} "
                             f"(hard-sphere freezing {HS_FREEZING}, melting {HS_MELTING})"
                             + ("; below freezing the slab dissolves whatever the shear"
                                if fluid_phi < HS_FREEZING else ""))
            if row["thesis"] == "keeps" and phase_csv is not None and r.get("e0"):
                b = _phase_boundary(r["e0"], phase_csv)
                if b:
                    parts.append(f"at γ = {_f(r.get('gamma'))} s⁻¹, {b}")
            for v in ("111", "V0.33", "quarter", "sheared"):
                rv = view.get(f"{name}-{v}")
                if rv and melting_verdict(rv):
                    parts.append(f"{v} variant: {melting_verdict(rv)} "
                                 f"(Q6 {_f(late_mean(rv.get('q6')))})")
            out[q] = "; ".join(parts) + "."
        elif "S*_z" in q or "peak/mean" in q:
            r7, r8 = view.get("DB7", {}), view.get("DB8", {})
            out[q] = (f"DB7: S*_z {_f(r7.get('wall_stress_top_star'))}, mean e "
                      f"{_f(r7.get('mean_e'))}, T*_local {_f(r7.get('T_local_star'))}; DB8: "
                      f"S*_z {_f(r8.get('wall_stress_top_star'))}, mean e {_f(r8.get('mean_e'))}, "
                      f"T*_local {_f(r8.get('T_local_star'))}. DB8's stress is "
                      f"{_f(_ratio(r8.get('wall_stress_top_star'), r7.get('wall_stress_top_star')))}"
                      " of DB7's (thesis 0.40) while their mean e differ by "
                      f"{_f((r7.get('mean_e') or 0) - (r8.get('mean_e') or 0), 2)}.")
            if "bottom wall" in q:
                out[q] += " " + _momentum_balance(r, THESIS_MEAN_SZ.get(name))
        elif "stress PDF" in q:
            wall = "top" if "top-wall" in q else "bottom"
            out[q] = (f"λ = {_f(r.get(f'sensor_{wall}_impacts_per_window'))} impacts per "
                      f"sensor per window; single impulses have ⟨J²⟩/⟨J⟩² = "
                      f"{_f(r.get(f'impulse_moment_ratio_{wall}'))} (an exponential "
                      "distribution has 2), so the tail of a sensor's PDF follows the "
                      "single-impact distribution; the whole wall, about "
                      f"{_f(_whole_wall_impacts(r))} impacts per window, is "
                      f"{(r.get(f'pdf_{wall}_summary') or {}).get('best_fit', '–')}.")
            lam_ratio = _ratio(r.get("sensor_top_impacts_per_window"),
                               r.get("sensor_bottom_impacts_per_window"))
            if lam_ratio is not None:
                out[q] += (f" The top wall sees {_f(lam_ratio, 3)} × the bottom's impacts per "
                           "sensor; a sensor PDF's family follows λ (the sensor-side table).")
        elif "periodic" in q:
            per = r.get("periodicity_top") or {}
            out[q] = (f"ridge persistence {_f(per.get('ridge_persistence'))}, PSD peak "
                      f"{_f(per.get('peak_prominence'))} × the median at t* = "
                      f"{_f(per.get('period_t_star'))}; the crystal's late Q6 is "
                      f"{_f(late_mean(r.get('q6')))}.")
        elif "shear rate" in q:
            r7 = view.get("DB7", {})
            fz = r7.get("fluid_z")
            fz = [None, None] if fz is None else list(fz)
            out[q] = (f"the fluid z ∈ [{_f(fz[0])}, {_f(fz[1])}] m shears at "
                      f"{_f(r7.get('fluid_shear_rate'))} s⁻¹ against the apparent "
                      f"{_f(r7.get('gamma'))}; the crystal region moves at "
                      f"{_f(r7.get('crystal_velocity'))} m/s (walls ±"
                      f"{_f(0.5 * r7.get('gamma', 0) * np.asarray(r7.get('L', (0, 0, 0)), float)[2])} m/s), "
                      f"its late Q6 {_f(late_mean(r7.get('q6')))}.")
        elif q.startswith("DG1"):
            e = view.get("DG1-early", {})
            qb = e.get("q6_bottom")
            out[q] = (f"bottom 0.01–0.2 m: global Q6 at most "
                      f"{_f(float(np.max(qb)) if qb is not None and len(qb) else None)} over "
                      f"the first {_f(e.get('sim_time'))} s (100 Hz), "
                      f"{_f(late_mean(view.get('DG1', {}).get('q6_bottom')))} at the end of "
                      f"DG1; the bed moves at {_f(view.get('DG1', {}).get('bed_velocity_fraction'))}"
                      " of the top wall's speed.")
        elif q.startswith("DG2"):
            e = view.get("DG2-early", {})
            qb = e.get("q6_bottom")
            out[q] = (f"bottom-region global Q6 at most "
                      f"{_f(float(np.max(qb)) if qb is not None and len(qb) else None)} over "
                      f"the first {_f(e.get('sim_time'))} s, "
                      f"{_f(late_mean(view.get('DG2', {}).get('q6_bottom')))} at the end: no "
                      "settled crystal forms that could melt and recrystallise.")
        elif "Q6 after melting" in q:
            out[q] = (f"global {_f(late_mean(r.get('q6')))}, per-particle "
                      f"{_f(late_mean(r.get('q6_local')))} (a dense fluid's per-particle q6 is "
                      "≈ 0.44–0.46 at φ 0.45–0.50).")
    return out
