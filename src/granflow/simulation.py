"""A run of a case: build the state, equilibrate, produce, sample, write, checkpoint, resume.

Run contract
------------
``Simulation(case, out_dir).run()`` goes through two phases, *equilibrate* (optional) and
*production*, each ended by a simulated time or a number of collisions per particle (a pair
collision counts once for each of its two particles). Every ``sample_interval`` the engine
streams all particles to the sample time; observers read the sample, trajectory frames go to
``run.h5`` and observable series are kept. Averages in ``summary.json`` cover production only.

The run folder holds ``case.toml`` (the resolved case), ``run.h5`` (H5MD), ``checkpoint.h5`` and,
when finished, ``summary.json`` and ``collision_profiles.json`` (per-slice dissipation Γ* and
mean e from every production collision). A checkpoint is written every ``checkpoint_seconds`` of wall time,
on Ctrl-C and at the end; ``Simulation.resume(out_dir).run()`` continues from it and executes the
same events bit for bit as an uninterrupted run (the kernels keep no hidden state and every
stream-to-sample happens at the same simulated times).
"""
from __future__ import annotations

import json
import math
import signal
import time as _time
from pathlib import Path

import numpy as np

from . import __version__
from ._core import codes
from .box import le_offset, make_box, plate_heights
from .builders import build_initial
from .builders.shear_cell import build_shear_cell
from .config import Case
from .engine import Engine
from .errors import ConfigError
from .io import checkpoint as ckpt
from .io.h5md import H5MDWriter
from .observers import ThermoObserver
from .observers.collision_profiles import CollisionProfileObserver
from .observers.group import ObserverGroup
from .observers.diffusion import DiffusionObserver
from .observers.labelling import LabellingObserver
from .observers.walls import WallObserver
from .state import Box, Law, new_particles

_COMPILE_SECONDS: float | None = None
#: a recollision within this fraction of the estimated mean free time counts as "rapid"
COLLAPSE_FRACTION = 1e-7


def compile_kernels() -> float:
    """Compile (or load from numba's cache) every kernel once; returns the seconds it took."""
    global _COMPILE_SECONDS
    if _COMPILE_SECONDS is not None:
        return 0.0
    t0 = _time.perf_counter()
    rng = np.random.default_rng(0)
    from .builders.initial import fcc_positions, maxwellian_velocities

    L = np.array([5.0, 5.0, 5.0])
    r = fcc_positions(32, L, 1.0)
    for lees_edwards, skin in ((0, None), (0, 0.4), (1, None)):
        p = new_particles(r, maxwellian_velocities(32, 1.0, rng), np.zeros((32, 3)), np.ones(32))
        law = Law(sigma=1.0, K=0.4, restitution=1, e0=0.9, V0=1.0, alpha=0.2, mu=0.1, beta0=0.4,
                  tc=0.0, overlap_tol=1e-9, collapse_time=1e-9)
        box = make_box(L, 1.0 if lees_edwards else 0.0, bool(lees_edwards))
        eng = Engine(p, box, law, buffer_capacity=64, skin=skin)
        eng.advance(1.0, max_collisions=200, on_events=lambda b, n: None)
        eng.reorder()
        eng.stream_all()
    _COMPILE_SECONDS = _time.perf_counter() - t0
    return _COMPILE_SECONDS


def law_of(case: Case) -> Law:
    c = case["collision"]
    return Law(sigma=case.sigma, K=c["K"], restitution=0 if c["restitution"] == "constant" else 1,
               e0=c["e0"], V0=c["V0"], alpha=c["alpha"], mu=c["mu"],
               beta0=c["beta0"] if c["mu"] > 0 else -1.0, tc=c["tc"], overlap_tol=1e-9,
               collapse_time=COLLAPSE_FRACTION * 0.5 * default_sample_interval(case))


def box_of(case: Case) -> Box:
    return make_box(case.L, case.shear_rate, case.lees_edwards)


def default_sample_interval(case: Case) -> float:
    """About two mean free times: 2/f_c, f_c = 4 n σ² g0 √(πT) (SPEC §4.5), with the CS g0 and
    the initial temperature, or the kinetic-theory steady temperature of a sheared run."""
    from .theory import T_star, carnahan_starling

    phi = case["particles"]["phi"]
    sigma = case.sigma
    T = case["initial"]["temperature"]
    if case.lees_edwards and case["collision"]["e0"] < 1.0:
        T = max(T, float(T_star(phi, case["collision"]["e0"], g0="cs")) * (sigma * case.shear_rate) ** 2)
    n = case.N / float(np.prod(case.L))
    f_c = 4 * n * sigma ** 2 * float(carnahan_starling(phi)) * math.sqrt(math.pi * T)
    return 2.0 / f_c


class Simulation:
    """One run of a case, writing into ``out_dir`` (or nowhere if ``out_dir`` is None)."""

    def __init__(self, case: Case, out_dir=None, progress: bool = True, _restore=None):
        self.case = case
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.progress = progress
        self.compile_seconds = compile_kernels()
        run = case["run"]
        self.sample_interval = run.get("sample_interval") or default_sample_interval(case)
        self.frame_interval = run.get("frame_interval") or 10 * self.sample_interval
        self.observer = ObserverGroup(
            ThermoObserver(case.N, case.mass, case.sigma, case.L, case.shear_rate,
                           case["particles"]["density"], case["collision"]["K"]),
            collisions=CollisionProfileObserver.from_case(case))
        if case.walls:
            self.observer.extras["walls"] = WallObserver(
                case.N, 0, case.L[0] * case.L[1], case.sigma, case["particles"]["density"],
                case.apparent_shear_rate, case.wall_velocities,
                plates=lambda: plate_heights(self.engine.box, self.engine.time), mass=case.mass)
        self.start_info = {}
        if _restore is None:
            rng = np.random.default_rng(case["initial"]["seed"])
            if case.walls:
                r, v, omega, inv_mass, box, self.start_info = build_shear_cell(case, rng)
            else:
                r, v, omega = build_initial(case, rng)
                inv_mass = np.full(case.N, 1.0 / case.mass)
                box = box_of(case)
            p = new_particles(r, v, omega, inv_mass)
            lab = case.labelling
            planes = (lab["z0"], lab["z0"] + lab["thickness"]) if lab else ()
            self.engine = Engine(p, box, law_of(case), buffer_capacity=run["buffer_size"],
                                 skin=case.skin, z_planes=planes)
            self.n_wall_records = 0
            self.phase = "equilibrate"
            self.phase_t0 = 0.0
            self.phase_c0 = 0
            self.next_sample = 0.0
            self.next_frame = 0.0
            self.series = {k: [] for k in self._series_names()}
            self.wall_seconds = 0.0
            self.n_frames = 0
            self.status = "new"
        else:
            tuples, meta = _restore
            self.engine = Engine(tuples["particles"], tuples["box"], law_of(case),
                                 buffer_capacity=run["buffer_size"], cells=tuples["cells"],
                                 calendar=tuples["calendar"], control=tuples["control"],
                                 neighbours=tuples["neighbours"], ids=tuples["ids"])
            for key in ("phase", "phase_t0", "phase_c0", "next_sample", "next_frame", "series",
                        "wall_seconds", "n_frames", "status"):
                setattr(self, key, meta[key])
            self.n_wall_records = meta.get("n_wall_records", 0)
            self.start_info = meta.get("start_info", {})
            self.observer.load_state_dict(meta["observer"])
        if case.walls:
            self.observer.extras["walls"].top_first = int(self.engine.box.wall_first[1])
        if "diffusion" in case.data:
            dif = case["diffusion"]
            self.observer.extras["diffusion"] = DiffusionObserver(
                case.L, case.sigma, case.shear_rate, self.sample_interval, dif["msd_every"],
                dif["vacf_particles"], le_offset=lambda t: le_offset(self.engine.box, t),
                vacf_samples=dif["vacf_samples"])
            if _restore is not None and "diffusion" in meta["observer"].get("_extras", {}):
                self.observer.extras["diffusion"].load_state_dict(
                    meta["observer"]["_extras"]["diffusion"])
        if case.labelling:
            lab = case.labelling
            obs = LabellingObserver(
                lab["z0"], lab["thickness"], case.L[2], case.L[0] * case.L[1], case.N,
                -1 if lab["direction"] == "down" else 1, lab["p"], lab["bins"], lab["seed"],
                case.sigma, case.apparent_shear_rate, ids=lambda: self.engine.ids)
            self.observer.extras["labelling"] = obs
            if _restore is not None and "labelling" in meta["observer"].get("_extras", {}):
                obs.load_state_dict(meta["observer"]["_extras"]["labelling"])
        self.writer = None
        self._interrupted = False

    # --- construction from a run folder -----------------------------------------------------------
    @classmethod
    def resume(cls, out_dir, progress: bool = True) -> "Simulation":
        out_dir = Path(out_dir)
        case_file = out_dir / "case.toml"
        ck = out_dir / "checkpoint.h5"
        if not case_file.exists() or not ck.exists():
            raise ConfigError(f"{out_dir} is not a resumable run folder: it needs case.toml and "
                              "checkpoint.h5")
        case = Case.load(case_file)
        restore = ckpt.load(ck)
        if restore[1].get("config_id") != case.config_id():
            raise ConfigError(f"{case_file} was changed after the checkpoint was written "
                              "(its config_id differs); start a new run instead")
        return cls(case, out_dir, progress=progress, _restore=restore)

    def _series_names(self):
        names = ["time", "step", "temperature", "kinetic_energy", "collisions"]
        if self.case.lees_edwards:
            names.append("lees_edwards_offset")
        if self.case.walls:
            names += ["plate_bottom_z", "plate_top_z"]
        if self.case.gravity:
            names.append("potential_energy")
        return names

    # --- phases -----------------------------------------------------------------------------------
    def _targets(self):
        """(stop time, stop collision count) of the current phase; None where not set."""
        run = self.case["run"]
        half_N = self.case.N / 2
        if self.phase == "equilibrate":
            t_len = run.get("equilibrate_time")
            cpp = run.get("equilibrate_collisions_per_particle")
            if t_len is None and cpp is None:
                t_len = 0.0
        else:
            t_len = run.get("time")
            cpp = run.get("collisions_per_particle")
        t_stop = self.phase_t0 + t_len if t_len is not None else None
        c_stop = self.phase_c0 + int(round(cpp * half_N)) if cpp is not None else None
        return t_stop, c_stop

    def _phase_done(self):
        t_stop, c_stop = self._targets()
        eng = self.engine
        if t_stop is not None and eng.time >= t_stop:
            return True
        if c_stop is not None and eng.collisions >= c_stop:
            return True
        return False

    def _next_phase(self):
        eng = self.engine
        self.phase = "production" if self.phase == "equilibrate" else "done"
        self.phase_t0 = eng.time
        self.phase_c0 = eng.collisions
        self.next_sample = eng.time
        if self.phase == "production":
            self.observer.start(eng.time)

    # --- sampling ---------------------------------------------------------------------------------
    def _sample(self):
        eng = self.engine
        t = eng.time
        eng.stream_all(t)
        # in particle-id order: slots are renumbered for memory locality during the run
        N = self.case.N
        if self.case.walls:  # slots keep their order; wall hemispheres are not sampled
            r = eng.p.r[:N].copy()
            r[:, :2] = np.mod(r[:, :2], eng.box.L[:2])
            v = eng.p.v[:N].copy()
            omega = eng.p.omega[:N].copy()
        else:
            r = eng.in_id_order(np.mod(eng.p.r, eng.box.L))
            v = eng.in_id_order(eng.p.v)
            omega = eng.in_id_order(eng.p.omega)
        energy = eng.kinetic_energy()
        self.observer.on_sample(t, r, v, omega, energy)
        s = self.series
        s["time"].append(t)
        s["step"].append(eng.events)
        s["temperature"].append(self.observer.temperature(r, v))
        s["kinetic_energy"].append(energy)
        s["collisions"].append(eng.collisions)
        if "lees_edwards_offset" in s:
            s["lees_edwards_offset"].append(le_offset(eng.box, t))
        if "plate_top_z" in s:
            zb, zt = plate_heights(eng.box, t)
            s["plate_bottom_z"].append(float(zb))
            s["plate_top_z"].append(float(zt))
        if "potential_energy" in s:
            s["potential_energy"].append(eng.potential_energy())
        if self.writer is not None and t >= self.next_frame - 1e-12 * max(1.0, abs(t)):
            self.writer.write_frame(eng.events, t, r, v, omega)
            self.n_frames += 1
            self.next_frame = t + self.frame_interval
        self.next_sample = t + self.sample_interval

    # --- output -----------------------------------------------------------------------------------
    def _open_output(self, resuming: bool):
        if self.out_dir is None:
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if not resuming:
            (self.out_dir / "case.toml").write_text(self.case.to_toml())
        self.writer = H5MDWriter(self.out_dir / "run.h5", self.case.N, self.case.L,
                                 self.case.to_toml(), self.case.shear_rate,
                                 self.case.lees_edwards,
                                 resume_frames=self.n_frames if resuming else None)
        if resuming:
            self.writer.truncate_wall_impulses(self.n_wall_records)

    def _meta(self) -> dict:
        return {"phase": self.phase, "phase_t0": self.phase_t0, "phase_c0": self.phase_c0,
                "next_sample": self.next_sample, "next_frame": self.next_frame,
                "series": self.series, "wall_seconds": self.wall_seconds,
                "n_frames": self.n_frames, "status": self.status,
                "n_wall_records": self.n_wall_records, "start_info": self.start_info,
                "observer": self.observer.state_dict(), "config_id": self.case.config_id(),
                "version": __version__}

    def checkpoint(self):
        """Write observables and an exact checkpoint (no-op without an output folder)."""
        if self.out_dir is None:
            return
        if self.writer is not None:
            self.writer.write_observables(self.series)
            self.writer.flush()
        ckpt.save(self.out_dir / "checkpoint.h5", self.engine, self._meta())

    def summary(self) -> dict:
        eng = self.engine
        case = self.case
        counts = eng.counters()
        wall = max(self.wall_seconds, 1e-300)
        out = {"case": case.name, "config_id": case.config_id(), "status": self.status,
               "N": case.N, "phi": case["particles"]["phi"], "diameter": case.sigma,
               "mass": case.mass, "box": list(case.L), "shear_rate": case.shear_rate,
               "events": counts["events"], "collisions": counts["collisions"],
               "cell_crossings": counts["cell_crossings"], "stale_events": counts["stale"],
               "edge_wraps": counts["edge_wraps"], "cell_slabs": int(eng.cells.slabs),
               "sim_time": eng.time, "wall_seconds": self.wall_seconds,
               "kernel_seconds": eng.wall_seconds, "compile_seconds": _COMPILE_SECONDS,
               "events_per_second": counts["events"] / wall,
               "collisions_per_second": counts["collisions"] / wall,
               "granflow_version": __version__}
        out.update(self.observer.summary(elastic=case.is_elastic))
        if case.walls:
            out["apparent_shear_rate"] = case.apparent_shear_rate
            out["wall_velocities"] = list(case.wall_velocities)
            out["wall_event_share"] = counts["wall_collisions"] / max(counts["events"], 1)
            out["plate_collisions"] = counts["plate_collisions"]
            out["load_updates"] = counts["load_updates"]
            out.update(self.observer.extras["walls"].summary())
            if case.loaded:
                out["load_pressure"] = case.load_pressure
                scale = case["particles"]["density"] * case.sigma ** 2 * case.apparent_shear_rate ** 2
                out["load_star"] = case.load_pressure / scale if scale > 0 else None
            out["start"] = self.start_info
        if "labelling" in self.observer.extras:
            out.update(self.observer.extras["labelling"].summary())
        if "diffusion" in self.observer.extras and out.get("collision_rate"):
            out.update(self.observer.extras["diffusion"].summary(1.0 / out["collision_rate"]))
        return out

    # --- the run ----------------------------------------------------------------------------------
    def run(self, max_samples: int | None = None) -> dict:
        """Run to the end (or until Ctrl-C, or ``max_samples`` samples, for tests).

        Returns the summary; ``summary["status"]`` is "finished" or "interrupted".
        """
        if self.status == "finished":
            return self.summary()
        resuming = self.status != "new"
        self._open_output(resuming)
        self.status = "running"
        old_handler = None
        try:
            old_handler = signal.signal(signal.SIGINT, self._on_sigint)
        except ValueError:  # not the main thread
            old_handler = None
        bar = self._progress_bar()
        t_start = _time.perf_counter()
        last_ck = t_start
        samples = 0
        try:
            if not resuming:
                self._sample()
            while self.phase != "done":
                if self._phase_done():
                    self._next_phase()
                    if self.phase == "done":
                        break
                    self._sample()
                    continue
                t_stop, c_stop = self._targets()
                t_next = self.next_sample if t_stop is None else min(self.next_sample, t_stop)
                max_c = None if c_stop is None else c_stop - self.engine.collisions
                status = self.engine.advance(t_next, max_c, on_events=self._on_events)
                if status == codes.STATUS_TIME and self.engine.time >= self.next_sample:
                    self._sample()
                elif status == codes.STATUS_COLLISIONS:
                    self._sample()
                samples += 1
                now = _time.perf_counter()
                self.wall_seconds += now - t_start
                t_start = now
                if bar is not None:
                    self._update_bar(bar)
                if self._interrupted or (max_samples is not None and samples >= max_samples):
                    self.status = "interrupted"
                    self.checkpoint()
                    return self.summary()
                if now - last_ck > self.case["run"]["checkpoint_seconds"]:
                    self.checkpoint()
                    last_ck = now
            self.wall_seconds += _time.perf_counter() - t_start
            self.status = "finished"
            self.checkpoint()
            summ = self.summary()
            if self.out_dir is not None:
                (self.out_dir / "summary.json").write_text(json.dumps(summ, indent=2) + "\n")
                self.observer.extras["collisions"].save(self.out_dir / "collision_profiles.json")
                if "diffusion" in self.observer.extras:
                    self.observer.extras["diffusion"].save(self.out_dir / "diffusion_curves.npz")
            return summ
        finally:
            if bar is not None:
                bar.close()
            if old_handler is not None:
                signal.signal(signal.SIGINT, old_handler)
            if self.writer is not None:
                self.writer.close()
                self.writer = None

    def _on_events(self, buf, n):
        self.observer.on_events(buf, n)
        if "walls" in self.observer.extras:
            rec = self.observer.extras["walls"].drain()
            if rec is not None and self.writer is not None:
                self.writer.append_wall_impulses(rec)
                self.n_wall_records += len(rec)

    def _on_sigint(self, signum, frame):
        if self._interrupted:  # a second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self._interrupted = True

    # --- progress -----------------------------------------------------------------------------------
    def _progress_bar(self):
        if not self.progress:
            return None
        from tqdm.auto import tqdm

        return tqdm(total=1.0, unit="run", desc=self.case.name, disable=None,
                    bar_format="{desc} {percentage:3.0f}%|{bar}| {postfix}")

    def _update_bar(self, bar):
        run = self.case["run"]
        eq_t = run.get("equilibrate_time")
        eq_c = run.get("equilibrate_collisions_per_particle")
        t_stop, c_stop = self._targets()
        if t_stop is not None:
            frac = (self.engine.time - self.phase_t0) / max(t_stop - self.phase_t0, 1e-300)
        else:
            frac = (self.engine.collisions - self.phase_c0) / max(c_stop - self.phase_c0, 1)
        has_eq = bool(eq_t) or bool(eq_c)
        total = 0.5 * frac if (has_eq and self.phase == "equilibrate") else (
            0.5 + 0.5 * frac if has_eq else frac)
        bar.n = min(1.0, total)
        rate = self.engine.events / max(self.wall_seconds, 1e-9)
        bar.set_postfix_str(f"{self.phase} t={self.engine.time:.4g} s, "
                            f"{self.engine.collisions:.3e} coll, {rate:.3g} events/s",
                            refresh=False)
        bar.refresh()
