"""Run report: ``granflow analyse DIR`` → ``DIR/figures/*.png``, ``DIR/analysis.json`` and
``DIR/report.html``, one static page that reads as a results page: the case's parameters with
units, a steady-state verdict for the production phase (first against second half, block-averaged
standard errors), the measured T*, p*, S*_xz, Γ*, D* beside kinetic theory (docs/physics.md §8,
unbounded shear only) with the deviations, every summary quantity with its meaning, symbol and
unit (the definitions are :data:`granflow.report.quantities.QUANTITIES`), the analysis numbers
and every figure with a caption saying what to look for.

The standard figures of a periodic or Lees–Edwards run: temperature history; slice profiles with
fluctuation bars (φ, u_x, T_j, and Γ*, mean e when ``collision_profiles.json`` was recorded by
the on-the-fly observer); g(r) with its contact value against the g0 forms; Steinhardt Q_l, Ŵ_l
(l = 4, 6, 8, 10) of the last frame and Q6 over the run; snapshots (y–z projection of the whole
box, of a layer and of a labelled subset, the velocity field, a 3D view); wall stress signals
when the run recorded wall impulses.
"""
from __future__ import annotations

import html
import json
import math
import time as _time
import warnings
from pathlib import Path

import numpy as np

from ..analysis import RDF, CollisionProfiles, SliceProfiles, Steinhardt, feed, series
from ..analysis.profiles import LooseCiccottiWarning
from ..io.run_folder import RunFolder
from ..progress import Progress
from . import figures
from . import mixture as M
from . import quantities as Q

#: stages of :func:`analyse` counted by its progress report
STAGES = 6

#: figures in the order the page shows them, with captions (trusted HTML): what each shows and
#: what to look for
CAPTIONS = {
    "temperature": "Granular temperature T* = T/(σγ)² (T in m²/s² without shear) against the "
                   "strain γt; the dotted line marks the start of production. Look for a flat, "
                   "noisy plateau after the line: a trend there means the averages are not "
                   "steady-state values.",
    "profiles": "Slice profiles across z (time means over the production frames; bars ±1 s.d. "
                "of the per-frame profiles): solid fraction φ, streamwise velocity "
                "u<sub>x</sub> with the imposed γ(z − H/2), the temperature components "
                "T<sub>x</sub>, T<sub>y</sub>, T<sub>z</sub> and, when recorded, the "
                "dissipation Γ* and mean e per slice. In homogeneous shear all are flat and "
                "u<sub>x</sub> follows the dashed line; layering, slip or a hot/cold band "
                "shows as structure.",
    "profiles_species": M.CAPTIONS["profiles_species"],
    "collisions_pairs": M.CAPTIONS["collisions_pairs"],
    "rdf": "Radial distribution function g(r) of the production frames against r/σ; the "
           "contact value g(σ⁺) (black dot, extrapolated from the first bins) beside the "
           "g<sub>0</sub> forms of docs/physics.md §5 (open markers). Look for which "
           "g<sub>0</sub> form the dot sits on, and for split second peaks (crystallisation).",
    "partial_rdf": M.CAPTIONS["partial_rdf"],
    "scaled_rdf": M.CAPTIONS["scaled_rdf"],
    "q6": "Global bond-orientational order Q<sub>6</sub> (bonds within 1.2σ) over the run, "
          "with the fcc level 0.575. A disordered fluid of a few thousand spheres stays near "
          "0.02–0.05; a rise toward the fcc line means ordering.",
    "q6_species": M.CAPTIONS["q6_species"],
    "snapshot": "Particle centres of the last frame projected on the y–z plane. Look for "
                "voids, clusters or bands across z (clustering instability, layering).",
    "snapshot_layer": "y–z projection of the layer around x = L<sub>x</sub>/2, one diameter "
                      "thick on either side: the local packing, free of the projection's "
                      "overlap. Ordered rows mean crystal-like layers.",
    "snapshot_labelled": "The particles in the lowest fifth of the box at the first "
                         "production frame (red), seen at the last frame: how far mixing "
                         "across z went during production.",
    "velocity_field": "Mean velocity (u<sub>x</sub>, u<sub>z</sub>) on an x–z grid (last "
                      "frame, averaged over y), coloured by u<sub>x</sub>. Under shear the "
                      "arrows grow linearly with z; vortices or a plug would show here.",
    "view3d": "3D view of the last frame, coloured by height z.",
    "wall_stress": "Wall stress signals (scaled by ρ<sub>s</sub> σ² γ²) and the friction "
                   "ratios S<sub>x</sub>/S<sub>z</sub>, S<sub>y</sub>/S<sub>z</sub> of each "
                   "wall (docs/physics.md §9). Steady shear gives signals that fluctuate about "
                   "constant means, equal and opposite shear on the two walls.",
}


def _evenly(idx, k):
    idx = np.asarray(idx)
    if len(idx) <= k:
        return idx
    return idx[np.unique(np.linspace(0, len(idx) - 1, k).round().astype(int))]


def _clean(x):
    """JSON-safe copy (nan → None)."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    return x


def analyse(run_dir, n_slices: int | None = None, rdf_frames: int = 50,
            order_frames: int = 500, q6_region=None, write_html: bool = True,
            progress: bool = True) -> dict:
    """Compute the standard analyses of a run folder, write the figures, ``analysis.json`` and
    ``report.html``; return the analysis numbers (with ``figures`` and ``seconds``).

    ``progress``: report the stages done (:class:`granflow.progress.Progress`).
    """
    t0 = _time.perf_counter()
    run_dir = Path(run_dir)
    figdir = run_dir / "figures"
    figdir.mkdir(exist_ok=True)
    res: dict = {"figures": {}}
    bar = Progress(f"analyse {run_dir.name}", enabled=progress)
    with RunFolder(run_dir) as run:
        case = run.case
        title = case.name + ":"
        L = run.L
        sigma = case.sigma
        gamma = case.apparent_shear_rate  # Lees–Edwards γ, or U/H of a walled cell
        res["kind"] = run.kind
        # spheres of several sizes: each its own diameter; a mixture: species too
        diam = case.diameters() if case.sized else None
        species = run.species if case.mixture else None
        names = M.species_names(case) if case.mixture else None
        if diam is not None:
            res["sizes"] = {"mixture": case.mixture, "species": names,
                            "mean_diameter": sigma,
                            "polydispersity": float(np.std(diam) / np.mean(diam))}
        start = run.summary.get("start") or {}
        if q6_region is None and "crystal_z" in start:
            # a crystal-plus-fluid start: follow the crystal's own region (thesis Fig. 4.12)
            q6_region = tuple(start["crystal_z"])
        prod = run.frame_indices("production")
        if run.n_frames == 0:
            raise ValueError(f"{run_dir}/run.h5 holds no frames")
        last = int(prod[-1])

        # temperature history
        bar.update(0 / STAGES, "temperature history")
        t, T = run.observable("temperature")
        fig, ax = figures.figure(figsize=(6, 3.5))
        figures.temperature_history(ax, t, T, sigma, gamma, star_label=r"$T^*$")
        ax.axvline(run.production_start * (gamma or 1.0), color="0.6", ls=":", lw=0.8)
        ax.set_title(f"{title} granular temperature")
        res["figures"]["temperature"] = figures.save(fig, figdir / "temperature.png")

        # slice profiles (+ collision profiles from the on-the-fly observer, if recorded)
        bar.update(1 / STAGES, "slice profiles")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", LooseCiccottiWarning)
            prof = SliceProfiles.from_run(run, n_slices=n_slices)
        res["loose_ciccotti_warnings"] = [str(w.message) for w in caught
                                          if issubclass(w.category, LooseCiccottiWarning)]
        lc = prof.loose_ciccotti()
        res["profiles"] = {"n_slices": prof.n_slices, "n_frames": prof.n_frames,
                           "phi_mean": float(prof.phi.mean()),
                           "phi_flatness": float(np.max(np.abs(prof.phi / prof.phi.mean() - 1))),
                           "T_flatness": float(np.max(np.abs(prof.temperature
                                                             / prof.temperature.mean() - 1))),
                           "T_components_mean": prof.temperature_components.mean(axis=0),
                           "max_gradient_ratio": float(np.nanmax(lc["gradient_ratio"])),
                           "min_particles_per_slice": float(np.min(lc["count"]))}
        Tc = prof.temperature_components.mean(axis=0)
        res["profiles"]["Tx_over_Tz"] = float(Tc[0] / Tc[2])
        res["profiles"]["Ty_over_Tz"] = float(Tc[1] / Tc[2])
        if gamma:
            slope = float(np.polyfit(prof.z, prof.velocity[:, 0], 1)[0])
            res["profiles"]["ux_slope_over_gamma"] = slope / gamma
        cp = None
        cpath = run_dir / "collision_profiles.json"
        if cpath.exists():
            cp = CollisionProfiles.load(cpath)
            res["collisions"] = {"gamma_star_mean": cp.gamma_star_mean,
                                 "gamma_star": cp.gamma_star, "mean_e": cp.mean_e,
                                 "n_windows": cp.n_windows}
            if run.summary.get("pxz_star"):
                res["collisions"]["gamma_over_pxz_star"] = (cp.gamma_star_mean
                                                            / run.summary["pxz_star"])
        res["figures"]["profiles"] = figures.profiles_figure(prof, figdir / "profiles.png", cp,
                                                             title, gamma)
        if case.mixture:
            M.species_profiles(prof, res, figdir, title, gamma)
            M.pair_collisions(run_dir, case, cp, res, figdir, title, run.summary)

        # g(r)
        bar.update(2 / STAGES, "g(r)")
        if case.mixture:
            # partial g_st(r), each cut at its own σ_st (the g(r) of all pairs against one σ̄
            # would blur the contact peaks of the pairs into one)
            M.partial_rdf(run, case, _evenly(prod, rdf_frames), res, figdir, title)
        elif case.sized and run.periodic_z:
            # a size distribution: g against r/σ_ij, every contact at 1
            M.scaled_rdf(run, case, _evenly(prod, rdf_frames), res, figdir, title, run.summary)
        else:
            rdf = feed(run.frames(_evenly(prod, rdf_frames), ("position",)),
                       RDF(sigma, r_max=min(3.0 * sigma, 0.49 * float(np.min(L)))))
            try:
                # one contact value at one σ: meaningless when the spheres differ in size
                comp = None if case.sized else rdf.contact_comparison()
            except ValueError:
                comp = None
            res["rdf"] = {"n_frames": rdf.n_frames, "contact": comp}
            res["figures"]["rdf"] = figures.rdf_figure(rdf, figdir / "rdf.png", comp, title)

        # Steinhardt: last frame, all l; Q6 over the frames
        bar.update(3 / STAGES, "Steinhardt order")
        last_frame = run.frame(last)
        r_last, v_last = last_frame.positions, last_frame.velocities
        # several sizes: a pair is a bond when closer than 1.2 σ_ij (Steinhardt's docstring)
        st = Steinhardt(sigma, z_range=q6_region, diameters=diam,
                        species=species).compute(last_frame)
        res["steinhardt_last_frame"] = st.as_dict()
        per_species = {}
        if species is not None:
            per_species = {f"Q6_{k}": (lambda a, k=k: float(a.Q_species[k, 0]))
                           for k in range(len(names or ()))}
        q6 = series(run.frames(_evenly(np.arange(run.n_frames), order_frames), ("position",)),
                    Steinhardt(sigma, l=(6,), z_range=q6_region, diameters=diam,
                               species=species), Q6=lambda a: float(a.Q[0]), **per_species)
        Q6, tq = q6["Q6"], q6["time"]
        res["q6_series"] = {"n_frames": len(Q6), "mean_production": float(
            np.mean(Q6[tq >= run.production_start])) if np.any(tq >= run.production_start)
            else float(np.mean(Q6)), "region": q6_region}
        res["figures"]["q6"] = figures.order_series_figure(
            tq, Q6, figdir / "q6.png", 6, title, gamma,
            label="whole box" if q6_region is None else f"{q6_region[0]:g} ≤ z < {q6_region[1]:g}")
        if per_species:
            M.species_order(np.array([q6[k] for k in per_species]), tq, run.production_start,
                            res, names or [], figdir, title, gamma)

        # snapshots
        bar.update(4 / STAGES, "snapshots")
        sized = {} if diam is None else {"diameters": diam}
        coloured = dict(sized, species=species, names=names) if species is not None else sized
        res["figures"]["snapshot"] = figures.snapshot_yz(r_last, L, sigma, figdir / "snapshot.png",
                                                         title=title, **coloured)
        xm = 0.5 * L[0]
        res["figures"]["snapshot_layer"] = figures.snapshot_yz(
            r_last, L, sigma, figdir / "snapshot_layer.png", x_range=(xm - sigma, xm + sigma),
            title=title, **coloured)
        r_first = run.frame(int(prod[0]), ("position",)).positions
        labels = np.mod(r_first[:, 2], L[2]) < 0.2 * L[2]
        res["figures"]["snapshot_labelled"] = figures.snapshot_yz(
            r_last, L, sigma, figdir / "snapshot_labelled.png", labels=labels, title=title,
            **sized)
        res["figures"]["velocity_field"] = figures.velocity_field(
            r_last, v_last, L, figdir / "velocity_field.png", shear_rate=gamma, title=title)
        res["figures"]["view3d"] = figures.view3d(r_last, L, sigma, figdir / "view3d.png",
                                                  title=title, **coloured)
        # wall stress: needs the engine's wall impulse record (not written yet)
        bar.update(5 / STAGES, "wall stress")
        if "wall_impulses" in run.h5:
            from ..analysis import WallStress

            g = run.h5["wall_impulses"]
            ws = WallStress(sample_rate=float(g.attrs.get("sample_rate", 500.0)),
                            area=L[0] * L[1], sigma=sigma,
                            density=case.particles.density, shear_rate=gamma)
            ws.compute(time=g["time"][:], wall=g["wall"][:], impulse=g["impulse"][:],
                       x=g["x"][:], y=g["y"][:])
            res["wall_stress"] = {"stress_mean": ws.stress_mean, "friction": ws.friction}
            res["figures"]["wall_stress"] = figures.wall_stress_figure(
                ws, figdir / "wall_stress.png", title)
        summary = run.summary
        toml = case.to_toml()
    bar.close()
    res["seconds"] = _time.perf_counter() - t0
    res["figures"] = {k: str(Path(v).relative_to(run_dir)) for k, v in res["figures"].items()}
    res["steady_state"] = _steady_state(run_dir, case)
    res["theory"] = Q.theory_comparison(case, summary)
    res = _clean(res)
    (run_dir / "analysis.json").write_text(json.dumps(res, indent=1) + "\n")
    if write_html:
        write_report(run_dir, toml, summary, res)
    return res


def _esc(x) -> str:
    return html.escape(str(x))


def _analysis_rows(res: dict) -> list[tuple[str, str, str, str]]:
    """(quantity in words, symbol, value, unit) of the analysis numbers of ``res``."""
    fv = Q.format_value
    rows: list[tuple[str, str, str, str]] = []
    p = res.get("profiles", {})
    add = rows.append
    words = {"n_slices": ("slices across z", "", "count"),
             "n_frames": ("production frames in the profiles", "", "count"),
             "phi_mean": ("mean solid fraction of the slices", "⟨φ⟩", Q._ONE),
             "phi_flatness": ("largest relative deviation of a slice's φ from the mean",
                              "max|φ/⟨φ⟩ − 1|", Q._ONE),
             "T_flatness": ("largest relative deviation of a slice's T from the mean",
                            "max|T/⟨T⟩ − 1|", Q._ONE),
             "Tx_over_Tz": ("temperature anisotropy, streamwise over gradient",
                            "T<sub>x</sub>/T<sub>z</sub>", Q._ONE),
             "Ty_over_Tz": ("temperature anisotropy, lateral over gradient",
                            "T<sub>y</sub>/T<sub>z</sub>", Q._ONE),
             "ux_slope_over_gamma": ("slope of the u<sub>x</sub> profile over γ",
                                     "(du<sub>x</sub>/dz)/γ", Q._ONE),
             "max_gradient_ratio": ("largest Loose–Ciccotti gradient ratio "
                                    "(docs/physics.md §4.3)", "", Q._ONE),
             "min_particles_per_slice": ("fewest particles in a slice", "", "count")}
    for k, (label, sym, unit) in words.items():
        if p.get(k) is not None:
            v = p[k]
            add((label, sym, fv(int(v) if unit == "count" else v), unit))
    c = res.get("collisions")
    if c:
        add(("dissipation from the collision profiles, mean of the slices", "Γ<sup>*</sup>",
             fv(c["gamma_star_mean"]), Q._STAR_G))
        if c.get("gamma_over_pxz_star") is not None:
            add(("energy balance: dissipation over shear work, 1 in steady homogeneous shear "
                 "(docs/physics.md (4.4.3))", "Γ<sup>*</sup>/S<sup>*</sup><sub>xz</sub>",
                 fv(c["gamma_over_pxz_star"]), Q._ONE))
    rc = (res.get("rdf") or {}).get("contact")
    if rc:
        add(("radial distribution at contact, measured", "g(σ<sup>+</sup>)",
             fv(rc["measured"], err=rc.get("measured_err")), Q._ONE))
        for k in ("carnahan-starling", "goldshtein", "lun-savage", "ma-ahmadi", "torquato"):
            if rc.get(k) is not None:
                add((f"g<sub>0</sub> of {k} at φ = {Q.format_number(rc['phi'])} "
                     "(docs/physics.md §5)", "g<sub>0</sub>(φ)", fv(rc[k]), Q._ONE))
    st = res.get("steinhardt_last_frame")
    if st:
        for l, Qv, W in zip(st["l"], st["Q"], st["W_hat"], strict=True):
            val = f"{fv(Qv)} / {fv(W)}" if Qv is not None and W is not None else "—"
            add(("bond order, last frame (docs/physics.md §6)",
                 f"Q<sub>{l}</sub> / Ŵ<sub>{l}</sub>", val, Q._ONE))
    q = res.get("q6_series")
    if q:
        add(("bond order Q6, mean over production", "⟨Q<sub>6</sub>⟩",
             fv(q["mean_production"]), Q._ONE))
    if res.get("seconds") is not None:
        add(("time this analysis took", "", fv(res["seconds"], 3), "s"))
    return rows


def _summary_tables(summary: dict, errors: dict) -> str:
    """One table per :data:`granflow.report.quantities.GROUPS` entry: quantity, symbol, value,
    unit, meaning; a null value is shown with its reason or left out.
    """
    out = []
    for group, heading in Q.GROUPS.items():
        rows = []
        for key, q in Q.QUANTITIES.items():
            if q.group != group or key not in summary:
                continue
            v = summary[key]
            err = summary.get(f"{key}_error")
            if err is None:
                err = errors.get(key)
            if v is None:
                if key not in Q.NONE_REASONS:
                    continue
                val = f"<span class='na'>{_esc(Q.NONE_REASONS[key])}</span>"
            else:
                val = _esc(Q.format_value(v, err=err))
            rows.append(f"<tr data-key='{_esc(key)}'><td>{_esc(q.label)}</td>"
                        f"<td class='sym'>{q.symbol}</td><td class='num'>{val}</td>"
                        f"<td>{q.unit}</td><td class='desc'>{q.description}</td></tr>")
        if rows:
            out.append(f"<h3>{_esc(heading)}</h3><table class='q'><thead><tr><th>quantity</th>"
                       "<th>symbol</th><th>value</th><th>unit</th><th>meaning</th></tr>"
                       f"</thead><tbody>{''.join(rows)}</tbody></table>")
    return "".join(out)


def _theory_html(th: dict) -> str:
    if not th.get("applicable"):
        return f"<p class='na' id='theory-na'>{th.get('reason')}</p>"
    g0s = list(Q.THEORY_G0)
    head = "".join(f"<th>theory, {Q.THEORY_G0[g]}</th><th>Δ</th>" for g in g0s)
    rows = []
    for r in th["rows"]:
        q = Q.QUANTITIES[r["key"]]
        m = r["measured"]
        mv = (_esc(Q.format_value(m, err=r.get("error"))) if m is not None
              else "<span class='na'>not measured</span>")
        cells = []
        for g in g0s:
            d = r["deviation"].get(g)
            cls = "" if d is None else (" class='bad'" if abs(d) > 10 else "")
            cells.append(f"<td class='num theory'>{_esc(Q.format_number(r['theory'][g]))}</td>"
                         f"<td class='num'{cls}>"
                         f"{'—' if d is None else _esc(f'{d:+.1f} %')}</td>")
        rows.append(f"<tr data-key='{_esc(r['key'])}'><td>{_esc(q.label)}</td>"
                    f"<td class='sym'>{q.symbol}</td><td class='num measured'>{mv}</td>"
                    f"{''.join(cells)}<td>{q.unit}</td></tr>")
    ee = th.get("e_eff") or {}
    note = ""
    if ee:
        note = ("<p>Theory: Enskog-type kinetic theory of steady simple shear of smooth "
                "inelastic spheres (Lun et al., J. Fluid Mech. 140, 223 (1984); "
                "docs/physics.md §8.1–8.2), at the self-consistent effective restitution "
                "e<sub>eff</sub> of the collision law (docs/physics.md §8.6): "
                + ", ".join(f"e<sub>eff</sub> = {_esc(Q.format_number(v, 5))} with "
                            f"{Q.THEORY_G0[g]}" for g, v in ee.items())
                + ". Z and f<sub>c</sub> are Enskog's at the measured T (docs/physics.md "
                "(8.1.8), (4.5.3)). Δ = measured/theory − 1; first-order Enskog theory is "
                "good to a few per cent at e ≈ 0.9 and φ ≲ 0.4, so |Δ| above 10 % is marked."
                "</p>")
    else:
        note = ("<p>No shear: only Enskog's Z and collision frequency f<sub>c</sub> at the "
                "measured T apply (docs/physics.md (8.1.8), (4.5.3)). Δ = measured/theory − 1."
                "</p>")
    return (f"<table class='q' id='theory'><thead><tr><th>quantity</th><th>symbol</th>"
            f"<th>measured</th>{head}<th>unit</th></tr></thead><tbody>{''.join(rows)}"
            f"</tbody></table>{note}")


_SERIES_WORDS = {"T_star": ("scaled granular temperature", "T<sup>*</sup>"),
                 "T": ("granular temperature", "T"),
                 "pxz_star": ("scaled shear stress", "S<sup>*</sup><sub>xz</sub>")}


def _steady_html(steady: dict, run_verdict) -> str:
    rule = (f"<p class='rule'>Rule: the production window is split in two halves; each half's "
            f"mean has a standard error from {Q.STEADY_BLOCKS} block means (block averaging). "
            f"A difference of the two means larger than {Q.STEADY_SIGMAS:g} standard errors is a "
            f"drift; a drift smaller than {100 * Q.STEADY_TOLERANCE:g} % of the mean is still "
            "counted steady (within tolerance).</p>")
    if not steady:
        return rule + "<p class='na'>No production series stored: not tested.</p>"
    rows, overall = [], []
    for key, r in steady.items():
        label, sym = _SERIES_WORDS.get(key, (key, ""))
        if r["verdict"] == "untested":
            rows.append(f"<tr data-key='{_esc(key)}'><td>{_esc(label)}</td>"
                        f"<td class='sym'>{sym}</td><td colspan='4' class='na'>untested: "
                        f"{r['n']} production samples (need {4 * Q.STEADY_BLOCKS})</td></tr>")
            continue
        overall.append(r["verdict"])
        rel = 100 * r["relative_drift"]
        cls = "ok" if r["verdict"] != "not steady" else "bad"
        word = ("steady" if r["verdict"] == "steady" else
                f"steady within tolerance: drift of {rel:+.2f} % ({r['sigmas']:.1f} s.e.)"
                if r["verdict"] == "steady within tolerance" else
                f"not steady: drift of {rel:+.2f} % over the production phase "
                f"({r['sigmas']:.1f} s.e.)")
        fv = Q.format_value
        rows.append(f"<tr data-key='{_esc(key)}'><td>{_esc(label)}</td><td class='sym'>{sym}"
                    f"</td><td class='num'>{_esc(fv(r['first'], err=r['first_err']))}</td>"
                    f"<td class='num'>{_esc(fv(r['second'], err=r['second_err']))}</td>"
                    f"<td class='num'>{rel:+.2f} %</td><td class='{cls}'>{_esc(word)}</td></tr>")
    if not overall:
        head = "<p class='verdict na'>Steady state: untested (production too short).</p>"
    elif "not steady" in overall:
        head = "<p class='verdict bad'>Steady state: <b>not steady</b>.</p>"
    else:
        head = "<p class='verdict ok'>Steady state: <b>steady</b>.</p>"
    run = ""
    if isinstance(run_verdict, dict) and run_verdict.get("steady") is not None:
        run = ("<p>The run's own trend test (10 block means, Student-t test of their slope at "
               "α = 0.01, 2 % tolerance; summary.json) says: <b>"
               + ("steady" if run_verdict["steady"] else "not steady") + "</b>.</p>")
    return (head + rule + "<table class='q' id='steady'><thead><tr><th>series</th>"
            "<th>symbol</th><th>first half</th><th>second half</th><th>drift</th>"
            f"<th>verdict</th></tr></thead><tbody>{''.join(rows)}</tbody></table>" + run)


def write_report(run_dir, case_toml: str, summary: dict, res: dict) -> Path:
    """Write ``report.html``: the case's parameters, the steady-state verdict, the summary
    quantities (with meaning, symbol and unit), the kinetic-theory comparison, the analysis
    numbers and every figure with its caption. The page's script counts the images that
    loaded into ``data-images-loaded`` on <body>.
    """
    from ..config import Case

    run_dir = Path(run_dir)
    case = Case.from_toml(case_toml)
    name = _esc(summary.get("case", run_dir.name))
    steady = res.get("steady_state")
    if steady is None:
        steady = _steady_state(run_dir, case)
    th = res.get("theory")
    if th is None:
        th = Q.theory_comparison(case, summary)
    # standard errors of the means of the stored series (the whole production window)
    errors = {}
    for key, r in (steady or {}).items():
        if r.get("verdict") != "untested" and r.get("first_err") is not None:
            errors[key] = 0.5 * math.hypot(r["first_err"], r["second_err"])
    if "T_star" in errors:
        errors["T"] = errors["T_star"] * (case.sigma * case.shear_rate) ** 2
    th_rows = th.get("rows", [])
    for r in th_rows:
        if r.get("error") is None and r["key"] in errors:
            r["error"] = errors[r["key"]]
    warn = [f"<p class='warn'>⚠ {_esc(w)}</p>" for w in res.get("loose_ciccotti_warnings", [])]
    for k in Q.WARNINGS:
        v = summary.get(k)
        for w in ([v] if isinstance(v, str) else (v or [])):
            warn.append(f"<p class='warn'>⚠ {_esc(k.replace('_', ' '))}: {_esc(w)}</p>")
    for rec in summary.get("recovered") or []:
        lost = {k: n for k, n in (rec.get("records_lost") or {}).items() if n}
        warn.append(
            "<p class='warn'>⚠ a resume found run.h5 damaged ("
            + _esc(str(rec.get("reason", ""))) + "): it was moved to "
            + _esc(str(rec.get("damaged_file"))) + " and rebuilt; "
            + f"{rec.get('frames_lost', 0)} frames before the checkpoint are lost"
            + (", and " + _esc(", ".join(f"{n} rows of /{k}" for k, n in lost.items()))
               if lost else "")
            + ". The run's state and averages are those of an unbroken run.</p>")
    if summary.get("status") not in (None, "finished"):
        warn.insert(0, f"<p class='warn'>⚠ run status: {_esc(summary.get('status'))}</p>")
    missing = Q.unexplained_keys(summary)
    if missing:  # keys this version of the page does not know: shown raw, flagged
        warn.append("<p class='warn'>⚠ summary keys without a definition: "
                    + _esc(", ".join(missing)) + "</p>")
    params = []
    last = None
    for group, label, value, unit in Q.case_parameters(case, summary):
        g = f"<th rowspan='1'>{_esc(group)}</th>" if group != last else "<td></td>"
        last = group
        params.append(f"<tr>{g}<td>{label}</td><td>{value}</td><td>{unit}</td></tr>")
    figs = []
    sizes = res.get("sizes")
    captions = dict(CAPTIONS)
    mixture_html = ""
    if sizes:  # spheres of several sizes: captions that say so, and the species section
        captions.update(M.CAPTIONS if sizes.get("mixture") else M.SIZED_CAPTIONS)
        mixture_html = ("<h2 id='sizes'>Sizes and species</h2>"
                        + M.html_section(res, M.mean_diameter_notes(case)))
    for n, key in enumerate((k for k in CAPTIONS if k in res["figures"]), start=1):
        src = _esc(res["figures"][key])
        figs.append(f"<figure id='fig-{key}'><img src='{src}' alt='{_esc(key)} figure'>"
                    f"<figcaption><b>Figure {n}.</b> {captions[key]}</figcaption></figure>")
    analysis = "".join(f"<tr><td>{a}</td><td class='sym'>{b}</td><td class='num'>{_esc(c)}"
                       f"</td><td>{d}</td></tr>" for a, b, c, d in _analysis_rows(res))
    kind = {"lees-edwards": "unbounded simple shear (Lees–Edwards)", "periodic":
            "periodic box", "walls": "shear between walls"}.get(case.boundary.kind,
                                                                case.boundary.kind)
    desc = f"<p class='desc'>{_esc(case.description)}</p>" if case.description else ""
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>granflow report: {name}</title>
<style>
body {{ font-family: sans-serif; max-width: 1150px; margin: 1em auto; padding: 0 1em;
       color: #222; line-height: 1.35; }}
h2 {{ border-bottom: 1px solid #ccc; padding-bottom: 2px; margin-top: 1.6em; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1em; }}
th, td {{ border: 1px solid #ddd; padding: 3px 8px; text-align: left; font-size: 90%;
         vertical-align: top; }}
thead th {{ background: #f2f2f2; }}
td.num {{ text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }}
td.sym {{ white-space: nowrap; font-family: serif; font-style: italic; }}
td.desc {{ color: #555; font-size: 85%; }}
.na {{ color: #777; font-style: italic; white-space: normal; }}
table.q {{ width: 100%; }} td.desc {{ width: 38%; }}
table.params td:nth-child(2) {{ width: 32%; }}
.ok {{ color: #176a1b; }} .bad {{ color: #b00; font-weight: bold; }}
p.verdict {{ font-size: 115%; }}
p.rule {{ color: #555; font-size: 90%; }}
pre {{ background: #f6f6f6; padding: 0.6em; font-size: 85%; overflow-x: auto; }}
figure {{ margin: 1.2em 0; }} img {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 90%; color: #333; max-width: 900px; }}
.warn {{ color: #a40; }}
</style></head>
<body data-images-total="{len(figs)}" data-images-loaded="pending">
<h1>granflow run report: {name}</h1>
<p>{_esc(kind)}; run folder <code>{_esc(run_dir)}</code>, configuration id
<code>{_esc(summary.get('config_id', ''))}</code>, granflow {_esc(summary.get('granflow_version', ''))}.
Units are SI; starred quantities are dimensionless, scaled by σ (diameter), γ (shear rate) and
ρ<sub>s</sub> (material density) as in docs/physics.md (conventions): T* = T/(σγ)²,
S* = S/(ρ<sub>s</sub>σ²γ²), Γ* = Γ/(ρ<sub>s</sub>σ²γ³), D* = D/(σ²γ).</p>
{desc}
{''.join(warn)}
<h2 id="case">Case parameters</h2>
<table class='params'><tbody>{''.join(params)}</tbody></table>
<h2 id="steady-state">Steady state of the production phase</h2>
{_steady_html(steady, summary.get('steady_state'))}
<h2 id="theory-comparison">Measured against kinetic theory</h2>
{_theory_html(th)}
<h2 id="summary">Summary</h2>
{_summary_tables(summary, errors)}
<h2 id="analysis">Analysis</h2>
<table class='q'><thead><tr><th>quantity</th><th>symbol</th><th>value</th><th>unit</th></tr>
</thead><tbody>{analysis}</tbody></table>
{mixture_html}<h2 id="figures">Figures</h2>
{''.join(figs)}
<h2 id="case-toml">case.toml</h2>
<details><summary>The resolved case as run</summary><pre>{_esc(case_toml)}</pre></details>
<script>
window.addEventListener("load", function () {{
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) {{
    if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;
  }}
  document.body.setAttribute("data-images-loaded", String(ok));
}});
</script>
</body></html>
"""
    out = run_dir / "report.html"
    out.write_text(page)
    return out


def _steady_state(run_dir, case) -> dict:
    """:func:`granflow.report.quantities.half_drift` of each stored production series."""
    try:
        series = Q.production_series(run_dir, case)
    except (OSError, KeyError):
        return {}
    return {k: Q.half_drift(t, x) for k, (t, x) in series.items()}
