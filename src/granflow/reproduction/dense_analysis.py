"""The dense study's measurements of one walled run (:func:`analyse_run`).

Stress on the whole walls and on square sensors (docs/physics.md §9: thesis eq. 3.36 on an area
A_s), their PDFs and periodicity; Q6 of the starting crystal region and of the bottom of the cell
by both definitions (docs/physics.md §6); profiles with the fluid's shear rate, the crystal's
velocity and the bed's sliding; the loaded wall's gap. :mod:`granflow.reproduction.dense` runs
the study, :mod:`~granflow.reproduction.dense_report` and
:mod:`~granflow.reproduction.dense_figures` turn these numbers into pages and figures.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

SAMPLE_RATE = 1000.0  # Hz, inside the experiments' 125 Hz – 2 kHz (docs/physics.md §9)
#: the bottom 0.01–0.2 m of our cell (z from the bottom plate): fluid in the DB starts, and
#: where a crystal settles under gravity. (The thesis centres z on the cell, so its region
#: "0.01 ≤ z ≤ 0.2", crystallised at the start, is our 0.26–0.45 m: the crystal region.)
BOTTOM_REGION = (0.01, 0.2)


#: the band of periods t* = γ/f searched for the thesis's DG2 period (t* ≈ 0.3)
BAND_T_STAR = (0.1, 3.0)


def band_peak(f, P, gamma, band):
    """The strongest Welch-PSD peak with period t* = γ/f inside ``band``: its t*, and its
    prominence over the median PSD of the band (white noise ≈ 2–3, a clear tone ≫ 10). The
    periodicity measure's global peak sits at the lowest frequencies in the gravity runs (the
    slow drift of a settling bed), so a period of t* ≈ 0.3 needs this band-limited look.
    """
    f, P = np.asarray(f), np.asarray(P)
    sel = (f > 0) & (f >= gamma / band[1]) & (f <= gamma / band[0])
    if sel.sum() < 5:
        return {}
    fb, Pb = f[sel], P[sel]
    k = int(np.argmax(Pb))
    return {"band_period_t_star": float(gamma / fb[k]),
            "band_prominence": float(Pb[k] / np.median(Pb)), "band_t_star": list(band)}


#: wall-stress sensor (thesis eq. 3.36 on an area A_s, docs/physics.md §9): square tiles of
#: this side in diameters, sampled at SAMPLE_RATE; chosen once, on DB7 (see the README)
SENSOR_SIDE_SIGMA = 4.0
#: the sensor sides [σ] of the sensor scan (:func:`sensor_scan`), run on the cases whose rows
#: compare the top and bottom PDF shapes (DB7, DB8)
SCAN_SIDES_SIGMA, SCAN_CASES = (2.0, 4.0, 8.0, 16.0), ("DB7", "DB8")
#: the thesis's region of partial melting and recrystallisation under gravity (its Fig. 4.30:
#: −0.1 < z < −0.02 about the cell's centre), in our z from the bottom plate
MID_REGION = (0.15, 0.23)
#: snapshot times t* = γt of the gravity figures: Fig. 4.29 (t* = 2), Fig. 4.30 (t* = 2 and
#: 0.3 later), Fig. 4.27 (t* = 3); taken where a run has a frame within 0.1 of them
SNAPSHOT_T_STAR = (2.0, 2.3, 3.0)
#: the profiles of the start are averaged over the frames of its first half second
START_WINDOW = 0.5


def analyse_run(run_dir: Path) -> dict:
    """Everything the study measures in one walled run (all lengths in m, stresses as S*).

    * whole-wall S*_z(t) of both walls, and the same on square sensors of side
      ``SENSOR_SIDE_SIGMA`` σ: PDFs (pooled over the sensors), fits, periodicity of one
      sensor's signal, the mean impacts per sensor per window;
    * Q6(t) of the starting crystal region and of the bottom 0.01–0.2 m, both as the global
      bond average (thesis eq. 3.16) and as the mean per-particle q6; Ŵ_l at the end;
    * slice profiles of u_x and φ, the fluid's shear rate and the crystal's velocity;
    * for a loaded wall, the mean gap and the mean φ it implies.
    """
    from ..analysis import SliceProfiles, Steinhardt, WallStress
    from ..analysis.signals import StressPDF
    from ..io.run_folder import RunFolder

    res: dict = {"run_dir": str(run_dir), "status": "finished"}
    with RunFolder(run_dir) as run:
        case = run.case
        s = run.summary
        L = run.L
        sigma = case.sigma
        gamma = case.apparent_shear_rate
        res.update({k: s.get(k) for k in ("wall_stress_top_star", "wall_stress_bottom_star",
                                          "slip_velocity_top", "slip_velocity_bottom",
                                          "collisions", "wall_event_share", "mean_gap",
                                          "wall_seconds", "sim_time", "mean_e", "T",
                                          "T_local_star")})
        res.update({"case": case.name, "phi": case.particles.phi, "N": case.N,
                    "e0": case.collision.e0, "mu": case.collision.mu, "L": L, "sigma": sigma,
                    "gamma": gamma, "start": s.get("start") or {},
                    "initial_kind": case.initial.kind,
                    "orientation": case.initial.crystal_orientation})
        if s.get("mean_gap"):
            res["phi_mean"] = case.particles.phi * L[2] / s["mean_gap"]
        t0 = run.production_start
        g = run.h5["wall_impulses"]
        imp = {k: g[k][:] for k in ("time", "wall", "impulse", "x", "y")}
        common = dict(sigma=sigma, density=case.particles.density, shear_rate=gamma)
        ws = WallStress(sample_rate=SAMPLE_RATE, area=L[0] * L[1], **common)
        ws.compute(**imp, t_start=t0)
        res["signal_times"] = ws.times
        walls = list(np.asarray(ws.walls))
        if 1 in walls and imp["time"].size:
            # from t = 0, melting included (thesis Fig. 4.14), at 100 Hz
            ws0 = WallStress(sample_rate=100.0, area=L[0] * L[1], **common)
            ws0.compute(**imp, t_start=0.0, walls=[1])
            res["signal_from_start_top"] = -ws0.stress_star[0, :, 2]
            res["signal_from_start_rate"] = 100.0
        sensors, on_sensors = sensor_signals(imp, t0, SENSOR_SIDE_SIGMA * sigma, L,
                                             case.wall_velocities, common)
        for w, label, sign in WALLS:
            if w not in walls:
                continue
            sig = sign * ws.stress_star[walls.index(w), :, 2]
            res[f"signal_{label}"] = sig
            if len(sig) >= 20:
                pdf = StressPDF().compute(sig)
                res[f"pdf_{label}"] = pdf
                res[f"pdf_{label}_summary"] = pdf_summary(pdf)
            # the shape of one impact's impulse: an exponential distribution has
            # <J²>/<J>² = 2; a sensor seeing about one impact per window shows this distribution
            jz = np.abs(imp["impulse"][(imp["wall"] == w) & (imp["time"] >= t0), 2])
            if len(jz):
                res[f"impulse_moment_ratio_{label}"] = float(np.mean(jz ** 2) / np.mean(jz) ** 2)
            sens, lam = on_sensors[label]  # (n_sensors, K), impacts per sensor per window
            res[f"sensor_signal_{label}"] = sens[0]
            res[f"sensor_{label}_impacts_per_window"] = lam
            if sens.size >= 20:
                pdf = StressPDF().compute(sens.ravel())
                res[f"sensor_pdf_{label}"] = pdf
                res[f"sensor_pdf_{label}_summary"] = pdf_summary(pdf)
            if sens.shape[1] >= 200:
                res[f"periodicity_{label}"] = periodicity(sens[0], gamma)
        if case.name.split("-")[0] in SCAN_CASES:
            res["sensor_scan"] = sensor_scan(imp, t0, sigma, L, case.wall_velocities, common)
        res["sensor"] = {"side": SENSOR_SIDE_SIGMA * sigma, "side_sigma": SENSOR_SIDE_SIGMA,
                         "count": int(sensors.n_sensors),
                         "area_sigma2": float(sensors.sensor_area_star),
                         "sample_rate": SAMPLE_RATE}
        start = res["start"]
        region = tuple(start["crystal_z"]) if "crystal_z" in start else None
        if region is not None and run.n_frames:
            regions = {"": region, "_bottom": BOTTOM_REGION, "_mid": MID_REGION}
            glob = {k: Steinhardt(sigma, l=(6,), z_range=z) for k, z in regions.items()}
            tq: list[float] = []
            series: dict[str, list[float]] = {f"q6{k}{v}": [] for k in regions
                                              for v in ("", "_local")}
            for frame in run.frames("all", ("position",)):
                for k, st in glob.items():
                    st.compute(frame)
                    series[f"q6{k}"].append(float(st.Q[0]))
                    series[f"q6{k}_local"].append(float(st.q_mean[0]))
                tq.append(frame.time)
            res["q6_times"] = np.asarray(tq)
            res.update({k: np.asarray(v) for k, v in series.items()})
            st = Steinhardt(sigma, z_range=region).compute(
                run.frame(run.n_frames - 1, ("position",)))
            res["W_hat_end"] = dict(zip(map(int, st.l), map(float, st.W_hat), strict=True))
            res["Q_end"] = dict(zip(map(int, st.l), map(float, st.Q), strict=True))
            res["crystal_region"] = region
        try:
            prof = SliceProfiles.from_run(run, check=False)
            res["profile_z"] = prof.z
            res["profile_ux"] = prof.velocity[:, 0]
            res["profile_phi"] = prof.phi
            res.update(flow_structure(prof.z, prof.velocity[:, 0], prof.phi, sigma, L[2],
                                      region, case.wall_velocities))
            early = [k for k, t in enumerate(run.frame_times) if t <= START_WINDOW]
            if len(early) >= 2:
                sp = SliceProfiles.from_run(run, n_slices=len(prof.z), frames=early, check=False)
                res["start_profile_z"] = sp.z
                res["start_profile_ux"] = sp.velocity[:, 0]
                res["start_profile_phi"] = sp.phi
        except ValueError:
            pass
        if run.n_frames:
            res["last_positions"] = run.arrays(run.n_frames - 1, ("position",))
            times = run.frame_times * gamma
            res["snapshots"] = {}
            for t_star in SNAPSHOT_T_STAR:
                near = int(np.argmin(np.abs(times - t_star)))
                if abs(times[near] - t_star) <= 0.1:
                    res["snapshots"][t_star] = run.arrays(near, ("position",))
    return res


#: each wall's id and name, and the sign that makes its normal stress compressive (the impulse
#: on the particles points up at the bottom wall and down at the top one)
WALLS = ((0, "bottom", 1.0), (1, "top", -1.0))


def sensor_signals(imp: dict, t0: float, side: float, L, wall_velocities, common: dict):
    """Compressive S*_z on square sensors of side ``side`` [m] moving with their walls, sampled
    at :data:`SAMPLE_RATE` from ``t0``: the :class:`~granflow.analysis.wall_stress.SensorStress`
    and, by wall name ("bottom", "top"), (signals (n_sensors, K), λ impacts per sensor per
    window).
    """
    from ..analysis.wall_stress import SensorStress

    sensors = SensorStress(SAMPLE_RATE, side, (L[0], L[1]), wall_velocity=wall_velocities,
                           **common)
    sensors.compute(**imp, t_start=t0)
    ids = list(np.asarray(sensors.walls))
    return sensors, {label: (sign * sensors.stress_star[ids.index(w), :, :, 2],
                             float(sensors.impacts_per_window[ids.index(w)]))
                     for w, label, sign in WALLS if w in ids}


def sensor_scan(imp: dict, t0: float, sigma: float, L, wall_velocities, common: dict) -> list:
    """The pooled sensor PDF of both walls at each side of :data:`SCAN_SIDES_SIGMA` (at
    :data:`SAMPLE_RATE`): per side, for "top" and "bottom", λ (impacts per sensor per window),
    the skewness, and the whole and tail best fits. A compound Poisson sum has skewness
    ⟨J³⟩/(⟨J²⟩^{3/2} λ^{1/2}) (docs/physics.md eq. 9.0.6), so the family should follow λ; the
    scan shows whether any one sensor gives a wall pair the shapes the thesis reports.
    """
    from scipy.stats import skew

    from ..analysis.signals import StressPDF

    rows = []
    for side in SCAN_SIDES_SIGMA:
        if side * sigma > min(L[0], L[1]):
            continue
        _, on_sensors = sensor_signals(imp, t0, side * sigma, L, wall_velocities, common)
        row: dict = {"side_sigma": side}
        for label, (signals, lam) in on_sensors.items():
            x = signals.ravel()
            if x.size < 20:
                continue
            pdf = StressPDF().compute(x)
            row[label] = {"impacts_per_window": lam, "skewness": float(skew(x)),
                          "best_fit": pdf.best_fit, "tail_best_fit": pdf.tail_best_fit}
        rows.append(row)
    return rows


def pdf_summary(pdf) -> dict:
    """The numbers of a :class:`~granflow.analysis.signals.StressPDF` the study reports."""
    return {"mean": pdf.mean, "std": pdf.std, "peak_to_mean": pdf.peak_to_mean,
            "best_fit": pdf.best_fit, "tail_best_fit": pdf.tail_best_fit, "n": pdf.n}


def periodicity(signal, gamma) -> dict:
    """Periodicity of one stress signal (:class:`~granflow.analysis.signals.Periodicity`) with
    the band-limited peak of :func:`band_peak`.
    """
    from ..analysis.signals import Periodicity

    try:
        per = Periodicity().compute(signal, 1.0 / SAMPLE_RATE)
    except ValueError as exc:
        return {"error": str(exc)}
    out = {"is_periodic": bool(per.is_periodic), "ridge_persistence": float(per.ridge_persistence),
           "peak_prominence": float(per.peak_prominence), "peak_frequency": float(per.peak_frequency),
           "period_t_star": float(gamma / per.peak_frequency) if per.peak_frequency else None}
    out.update(band_peak(per.psd_frequencies, per.psd, gamma, BAND_T_STAR))
    return out


def flow_structure(z, ux, phi, sigma: float, H: float, region, wall_velocities) -> dict:
    """Shear rate of the fluid, velocity of the crystal, and bed sliding from a profile.

    The fluid is the gap outside the starting crystal region and two diameters from any wall
    or from the crystal's faces (the whole gap but the two diameters next to each wall when there
    was no crystal); its shear rate is the least-squares slope of u_x(z) there. The crystal's
    velocity is the mean u_x inside its region. ``bed_velocity`` is the mean u_x of the bottom
    0.01–0.2 m, as a fraction of the top wall's speed relative to the bottom wall.
    """
    z, ux, phi = map(np.asarray, (z, ux, phi))
    ub, ut = wall_velocities
    fluid = (z > 2 * sigma) & (z < H - 2 * sigma)
    if region is not None:
        fluid &= (z < region[0] - 2 * sigma) | (z > region[1] + 2 * sigma)
    out: dict = {}
    if fluid.sum() >= 3:
        slope = np.polyfit(z[fluid], ux[fluid], 1)[0]
        out["fluid_shear_rate"] = float(abs(slope))
        out["fluid_z"] = [float(z[fluid].min()), float(z[fluid].max())]
    if region is not None:
        inside = (z >= region[0]) & (z <= region[1])
        if inside.any():
            out["crystal_velocity"] = float(ux[inside].mean())
            out["crystal_phi"] = float(phi[inside].mean())
    bed = (z >= BOTTOM_REGION[0]) & (z <= BOTTOM_REGION[1])
    if bed.any() and ut != ub:
        out["bed_velocity_fraction"] = float((ux[bed].mean() - ub) / (ut - ub))
    return out


def _jsonable(results):
    def conv(v):
        if isinstance(v, dict):
            return {str(k): conv(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [conv(x) for x in v]
        if isinstance(v, np.ndarray):
            return None if v.size > 2000 else v.tolist()
        if isinstance(v, (np.floating, np.integer)):
            return v.item()
        if hasattr(v, "compute"):
            return None
        return v

    out = {}
    for name, r in results.items():
        out[name] = {k: conv(v) for k, v in r.items()
                     if not (k.endswith("_positions") or k == "snapshots"
                             or k.startswith(("signal_", "sensor_signal_"))
                             or (k.startswith(("pdf_", "sensor_pdf_")) and not k.endswith("_summary")))}
    return out
