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
import logging
import os
import signal
import socket
import time as _time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._core import codes
from ._version import __version__
from .assembly import default_sample_interval, initial_state, intervals, make_engine
from .box import FrameBox, le_offset, make_box, plate_heights
from .config import Case
from .engine import Engine
from .errors import ConfigError, StateError
from .frame import Frame
from .io import checkpoint as ckpt
from .io.h5md import H5MDWriter, ImageTracker
from .io.manifest import RunManifest, clear_previous_run, foreign_files, h5_run_id, run_outputs
from .io.run_lock import RunFolderLock, read_lock
from .io.validate import check_checkpoint, check_memory, check_output_plan
from .observers import DEFAULT_OBSERVERS, Observer, RunContext, ThermoObserver
from .state import Law, new_particles

_log = logging.getLogger(__name__)
_COMPILE_SECONDS: float | None = None
#: the smallest sampling or frame interval allowed, as a fraction of ~2 mean free times
MIN_SAMPLE_FRACTION = 1e-3
#: signals that stop a run with a checkpoint (Ctrl-C, a scheduler's TERM, a closed terminal)
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP")
                     if hasattr(signal, name))


def _species_names(case: Case) -> list[str]:
    """Names of the case's species (``A`` for a run of one species)."""
    species = case.particles.species
    return [str(sp["name"]) for sp in species] if species else ["A"]


def compile_kernels() -> float:
    """Compile (or load from numba's cache) the common kernel versions once per process: plain
    periodic cells, neighbour lists and a Lees–Edwards grid at rest; returns the seconds it took
    (0 after the first call).

    A sweep calls it once before its workers start, so that they find the common versions in
    numba's on-disk cache. A :class:`Simulation` compiles the exact versions its own engine runs
    (:meth:`Engine.warm_up`) before its clock starts, whatever this did.
    """
    global _COMPILE_SECONDS
    if _COMPILE_SECONDS is not None:
        return 0.0
    t0 = _time.perf_counter()
    rng = np.random.default_rng(0)
    from .builders.initial import fcc_positions
    from .builders.velocities import maxwellian_velocities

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


class Simulation:
    """One run of a case, writing into ``out_dir`` (or nowhere if ``out_dir`` is None).

    ``observers``: observer instances to add to (or, by equal ``name``, replace) those that
    :data:`~granflow.observers.DEFAULT_OBSERVERS` make for the case.
    """

    def __init__(self, case: Case, out_dir=None, progress: bool = True,
                 observers: Sequence[Observer] = (), force: bool = False, _restore=None):
        self.case = case
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.progress = progress
        self.force = force
        self._lock: RunFolderLock | None = None
        self.manifest: RunManifest | None = None
        #: where ``force`` moved a previous run's files (None: nothing was moved)
        self.moved_aside: Path | None = None
        self.intervals = intervals(case)
        self.sample_interval, self.frame_interval = self.intervals
        #: (N,) species index of each particle by id (a mixture), or None (one species)
        self.species = case.species_of_particles() if case.mixture else None
        if _restore is None:
            # every check that can refuse the run comes before the (possibly long) build
            self._check_plan()
            self._claim_folder()
        self.start_info: dict = {}
        t_build = _time.perf_counter()
        if _restore is None:
            self.run_id: str | None = (self.manifest.run_id if self.manifest is not None
                                       else None)
            try:
                start = initial_state(case)
                self.engine = make_engine(case, start)
                #: seconds spent compiling (or loading) the kernels of this engine, this session
                self.compile_seconds = self.engine.warm_up()
            except BaseException:
                self._abandon_folder()  # a refused start leaves the folder as it found it
                raise
            #: seconds spent building the initial state and the engine (kernels excluded)
            self.start_seconds = _time.perf_counter() - t_build - self.compile_seconds
            _log.debug("%s: initial state (%s) and engine built in %.2f s; kernels of its "
                       "engine (%s grid, %s search) ready in %.2f s", case.name, case.initial.kind,
                       self.start_seconds, type(self.engine.cells).__name__,
                       "list" if self.engine.nb.enabled else "cell", self.compile_seconds)
            #: compile seconds of this run's earlier sessions (a resumed run)
            self.compile_seconds_before = 0.0
            self.start_info = start.info
            self.n_records: dict[str, int] = {}
            self.phase = "equilibrate"
            self.phase_t0 = 0.0
            self.phase_c0 = 0
            self.next_sample = 0.0
            self.next_frame = 0.0
            self.series: dict[str, list] = {k: [] for k in self._series_names()}
            self.wall_seconds = 0.0
            self.n_frames = 0
            self.status = "new"
        else:
            tuples, meta = _restore
            self.engine = make_engine(case, restored=tuples)
            self.compile_seconds = self.engine.warm_up()
            for key in ("phase", "phase_t0", "phase_c0", "next_sample", "next_frame", "series",
                        "wall_seconds", "n_frames", "status"):
                setattr(self, key, meta[key])
            self.n_records = dict(meta.get("n_records", {}))
            self.start_seconds = meta.get("start_seconds")
            self.compile_seconds_before = float(meta.get("compile_seconds", 0.0))
            self.start_info = meta.get("start_info", {})
            self.run_id = meta.get("run_id")
        #: what a resume found damaged in run.h5 and rebuilt (see :meth:`_salvage_trajectory`)
        self.recovered: list[dict] = list(_restore[1].get("recovered", [])) if _restore else []
        #: image counts of the written frames (run.h5 ``image``), followed at every sample
        self.images = ImageTracker(case.L, not case.walled, case.shear_rate)
        if _restore is not None and "images" in _restore[1]:
            arrays = {k[len("images_"):]: a for k, a in _restore[1].get("arrays", {}).items()
                      if k.startswith("images_")}
            self.images.load_state(_restore[1]["images"], arrays)
        self.observers = self._make_observers(observers)
        if _restore is not None:
            states = _restore[1]["observers"]
            for obs in self.observers:
                if obs.name in states:
                    obs.load_state(states[obs.name])
        self.writer: H5MDWriter | None = None
        self._interrupted = False
        #: the signal that stopped the run (None: not stopped by a signal)
        self.stop_signal: int | None = None
        self._writing = False

    def _make_observers(self, given: Sequence[Observer]) -> list[Observer]:
        ctx = RunContext(self.case, self.intervals, self.engine)
        replaced = {o.name for o in given}
        made = [cls.from_case(self.case, ctx) for cls in DEFAULT_OBSERVERS
                if cls.name not in replaced]
        out = [o for o in made if o is not None] + list(given)
        names = [o.name for o in out]
        if len(set(names)) != len(names):
            raise ValueError(f"observer names must be unique within a run: {names}")
        return out

    # --- the run folder ------------------------------------------------------------------------
    def _check_plan(self) -> None:
        """Refuse a run that cannot fit in memory or on disk, or never finishes sampling."""
        case = self.case
        n_walls = 2 * case.walls.count if case.walls is not None else 0
        check_memory(case.N, n_walls, case.run.buffer_size, case.neighbour_search == "lists")
        run = case.run
        # about two mean free times: a sample much more often than this sees the same
        # configuration again and only fills memory and disk
        t_free = default_sample_interval(case)
        # (frames are written at samples, so a shorter frame interval means every sample)
        dt = self.sample_interval
        if dt < MIN_SAMPLE_FRACTION * t_free:
            raise ConfigError(
                f"[run] sample_interval = {dt!r} s: below {MIN_SAMPLE_FRACTION:g} × the "
                f"estimated mean free time ({0.5 * t_free:.3g} s); nothing changes between such "
                f"samples; give at least {MIN_SAMPLE_FRACTION * t_free:.3g} s")
        if run.time is not None:
            t_end = (run.equilibrate_time or 0.0) + run.time
        else:
            # collisions per particle → time, at the Enskog rate f_c = 2/t_free (per particle)
            cpp = (run.collisions_per_particle or 0.0) + (
                run.equilibrate_collisions_per_particle or 0.0)
            t_end = cpp * 0.5 * t_free + (run.equilibrate_time or 0.0)
        check_output_plan(self.out_dir, case.N, 0.0, t_end, self.sample_interval,
                          self.frame_interval)

    def _claim_folder(self, purpose: str = "run") -> None:
        """Lock the run folder for this process; a new run also checks what the folder holds.

        A new run refuses a folder with another run's files or a user's own files unless
        ``force``, which moves the previous run's files into ``previous-<time>/`` first.
        """
        out = self.out_dir
        if purpose == "run":
            self.manifest = None
        if out is None:
            return
        self._created_folder = not out.exists()
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(f"run folder {out}: cannot create it ({exc.strerror or exc})"
                              ) from None
        if not out.is_dir() or not os.access(out, os.W_OK | os.X_OK):
            raise ConfigError(f"run folder {out}: not a writable folder")
        self._acquire_lock(purpose)
        if purpose != "run":
            return
        try:
            present = run_outputs(out) + foreign_files(out)
            if present and not self.force:
                shown = ", ".join(present[:6]) + (", ..." if len(present) > 6 else "")
                raise ConfigError(
                    f"run folder {out} is not empty ({shown}); `granflow resume {out}` continues "
                    "a run there, --force (force=True) moves a previous run's files into "
                    "previous-<time>/, or choose another --out folder")
            self.manifest = RunManifest.new(out, self.case.config_id())
            self.moved_aside = clear_previous_run(out, self.manifest)
        except BaseException:
            self._release_lock()
            raise

    def _abandon_folder(self) -> None:
        """Undo :meth:`_claim_folder` of a run that never started: its manifest, its lock, and
        the folder itself if this run created it.
        """
        out = self.out_dir
        if out is None:
            return
        if self.manifest is not None:
            self.manifest.path.unlink(missing_ok=True)
        self._release_lock()
        if getattr(self, "_created_folder", False):
            try:
                out.rmdir()
            except OSError:
                pass  # not empty: something else is there now; leave it

    def _acquire_lock(self, purpose: str) -> None:
        assert self.out_dir is not None
        if self._lock is not None:
            return
        info = read_lock(self.out_dir)
        if info and info.get("pid") == os.getpid() and info.get("host") == socket.gethostname():
            return  # the caller (a sweep worker) holds the folder for us
        self._lock = RunFolderLock(self.out_dir, purpose).acquire()

    def _release_lock(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def close(self) -> None:
        """Release the run folder (done at the end of :meth:`run`; for a run never started)."""
        self._release_lock()

    @property
    def thermo(self) -> ThermoObserver:
        """The run's :class:`~granflow.observers.ThermoObserver` (temperature, stresses)."""
        for o in self.observers:
            if isinstance(o, ThermoObserver):
                return o
        raise LookupError("this run has no ThermoObserver")

    def observer(self, name: str) -> Observer | None:
        """The run's observer called ``name``, or None."""
        return next((o for o in self.observers if o.name == name), None)

    # --- construction from a run folder -----------------------------------------------------------
    @classmethod
    def resume(cls, out_dir, progress: bool = True,
               observers: Sequence[Observer] = ()) -> Simulation:
        """Continue the run in ``out_dir`` from its checkpoint (the same events as unbroken)."""
        out_dir = Path(out_dir)
        case_file = out_dir / "case.toml"
        ck = out_dir / "checkpoint.h5"
        if not case_file.exists() or not ck.exists():
            raise ConfigError(f"{out_dir} is not a resumable run folder: it needs case.toml and "
                              "checkpoint.h5")
        lock = None
        info = read_lock(out_dir)
        if not (info and info.get("pid") == os.getpid()):
            lock = RunFolderLock(out_dir, "resume").acquire()
        try:
            case = Case.from_file(case_file)
            restore = check_checkpoint(ck)
            if restore[1].get("config_id") != case.config_id():
                raise ConfigError(f"{case_file} was changed after the checkpoint was written "
                                  "(its config_id differs); start a new run instead")
            sim = cls(case, out_dir, progress=progress, observers=observers, _restore=restore)
        except BaseException:
            if lock is not None:
                lock.release()
            raise
        sim._lock = lock
        sim.manifest = RunManifest.load(out_dir)
        return sim

    def _series_names(self):
        names = ["time", "step", "temperature", "kinetic_energy", "collisions"]
        if self.case.lees_edwards:
            names.append("lees_edwards_offset")
        if self.case.walled:
            names += ["plate_bottom_z", "plate_top_z"]
        if self.case.gravity_z:
            names.append("potential_energy")
        return names

    # --- phases -----------------------------------------------------------------------------------
    def _targets(self):
        """(stop time, stop collision count) of the current phase; None where not set."""
        run = self.case.run
        half_N = self.case.N / 2
        if self.phase == "equilibrate":
            t_len = run.equilibrate_time
            cpp = run.equilibrate_collisions_per_particle
            if t_len is None and cpp is None:
                t_len = 0.0
        else:
            t_len = run.time
            cpp = run.collisions_per_particle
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
            for obs in self.observers:
                obs.start(eng.time)

    # --- sampling ---------------------------------------------------------------------------------
    def _sample(self):
        eng = self.engine
        t = eng.time
        eng.stream_all(t)
        # in particle-id order: slots are renumbered for memory locality during the run
        N = self.case.N
        if self.case.walled:  # slots keep their order; wall hemispheres are not sampled
            r = eng.p.r[:N].copy()
            r[:, :2] = np.mod(r[:, :2], eng.box.L[:2])
            v = eng.p.v[:N].copy()
            omega = eng.p.omega[:N].copy()
        else:
            r = eng.in_id_order(np.mod(eng.p.r, eng.box.L))
            v = eng.in_id_order(eng.p.v)
            omega = eng.in_id_order(eng.p.omega)
        energy = eng.kinetic_energy()
        frame = Frame(FrameBox.from_state(eng.box, t), r, v, t, omega=omega, step=eng.events,
                      species=self.species)
        for obs in self.observers:
            obs.on_sample(frame)
        s = self.series
        s["time"].append(t)
        s["step"].append(eng.events)
        s["temperature"].append(self.thermo.temperature(r, v))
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
        image = self.images.update(r, t, le_offset(eng.box, t)) if self.writer is not None \
            else None
        if self.writer is not None and t >= self.next_frame - 1e-12 * max(1.0, abs(t)):
            self.writer.write_frame(eng.events, t, r, v, omega, le_offset=le_offset(eng.box, t),
                                    image=image if self.writer.image is not None else None)
            self.n_frames += 1
            self.next_frame = t + self.frame_interval
        self.next_sample = t + self.sample_interval

    # --- output -----------------------------------------------------------------------------------
    def _open_output(self, resuming: bool):
        if self.out_dir is None:
            return
        out = self.out_dir
        self._acquire_lock("resume" if resuming else "run")
        h5 = out / "run.h5"
        if not resuming:
            (out / "case.toml").write_text(self.case.to_toml())
        fresh = False
        if resuming:
            # a file of another run is refused before anything is done to it; a file too
            # damaged to tell is checked once it is rebuilt
            self._check_run_id(h5, unreadable_ok=True)
            fresh = self._salvage_trajectory(h5)
            if not fresh:
                self._check_run_id(h5)
        # a new run.h5 is created exclusively ("x"), a resumed one only opened ("r+"): neither
        # can truncate the file of another run
        case = self.case
        reopen = resuming and not fresh
        self.writer = H5MDWriter(h5, case.N, case.L, case.to_toml(), case.shear_rate,
                                 case.lees_edwards, resume_frames=self.n_frames if reopen else None,
                                 mode="r+" if reopen else "x", run_id=self.run_id,
                                 walls=case.walled, mass=case.masses(),
                                 diameter=case.diameters(),
                                 species=case.species_of_particles(),
                                 species_names=_species_names(case), image=True,
                                 author=case.run.author)
        if self.manifest is not None and not resuming:
            for name, purpose in (("case.toml", "resolved case"), ("run.h5", "trajectory"),
                                  ("checkpoint.h5", "checkpoint"), ("summary.json", "summary")):
                self.manifest.add(name, purpose)
            for obs in self.observers:
                own = getattr(obs, "FILE", None)
                if own:
                    self.manifest.add(own, obs.name)
            self.manifest.save()
        if resuming:
            for name, n in self.n_records.items():
                self.writer.truncate_records(name, n)

    def _check_run_id(self, h5: Path, unreadable_ok: bool = False) -> None:
        found = h5_run_id(h5) if h5.exists() else None
        if self.run_id is None or found == self.run_id or (found is None and unreadable_ok):
            return
        raise StateError(f"{h5} does not belong to the checkpoint of {self.out_dir} (its run id "
                         f"{found!r} is not {self.run_id!r}): it was replaced by another run; "
                         "start a new run with --force")

    def _salvage_trajectory(self, h5: Path) -> bool:
        """Check that ``run.h5`` reads back up to the checkpoint; if not (a run killed while
        HDF5 was writing), move it aside and rebuild it from what is readable
        (:mod:`granflow.io.salvage`), recording the loss in :attr:`recovered` and the summary.
        Returns True when a new file must be started (nothing of the old one was readable).
        """
        from .io import salvage

        why = salvage.damage(h5, self.n_frames, self.n_records) if h5.exists() else "missing"
        if why is None:
            return False
        report: dict[str, Any]
        if not h5.exists():
            report = {"damaged_file": None, "frames_kept": None, "frames_lost": self.n_frames,
                      "records_kept": dict.fromkeys(self.n_records, 0),
                      "records_lost": dict(self.n_records), "unreadable": ["run.h5 is missing"]}
        else:
            report = salvage.rebuild(h5, self.n_frames, self.n_records)
        report["reason"] = why
        fresh = report["frames_kept"] is None or salvage.damage(h5, 0, {}) is not None
        if fresh:
            if h5.exists():
                h5.replace(h5.with_name(h5.name + ".unusable"))
            report["frames_kept"], report["frames_lost"] = 0, self.n_frames
            report["records_kept"] = dict.fromkeys(self.n_records, 0)
            report["records_lost"] = dict(self.n_records)
        self.n_frames = report["frames_kept"]
        self.n_records = dict(report["records_kept"])
        self.recovered.append(report)
        _log.warning("%s could not continue the run (%s): moved to %s and rebuilt from what "
                     "reads back; %d of the checkpoint's frames kept, %d lost; records lost: %s. "
                     "The run continues from its checkpoint (the observables and summary are "
                     "intact: they live in the checkpoint).", h5, why, report["damaged_file"],
                     report["frames_kept"], report["frames_lost"], report["records_lost"])
        return fresh

    def _meta(self) -> dict:
        return {"phase": self.phase, "phase_t0": self.phase_t0, "phase_c0": self.phase_c0,
                "next_sample": self.next_sample, "next_frame": self.next_frame,
                "series": self.series, "wall_seconds": self.wall_seconds,
                "n_frames": self.n_frames, "status": self.status,
                "n_records": self.n_records, "start_info": self.start_info,
                "recovered": self.recovered,
                "run_id": self.run_id, "start_seconds": self.start_seconds,
                "images": self.images.state_dict(),
                "compile_seconds": self.compile_seconds_before + self.compile_seconds,
                "observers": {o.name: o.state_dict() for o in self.observers},
                "config_id": self.case.config_id(),
                "version": __version__}

    def checkpoint(self):
        """Write observables and an exact checkpoint (no-op without an output folder)."""
        if self.out_dir is None:
            return
        # a signal arriving now is honoured after the write, never in the middle of it
        self._writing = True
        try:
            if self.writer is not None:
                self.writer.write_observables(self.series)
                self.writer.flush()
            ckpt.save(self.out_dir / "checkpoint.h5", self.engine, self._meta(),
                      arrays={f"images_{k}": a for k, a in self.images.arrays().items()})
        finally:
            self._writing = False

    def summary(self) -> dict:
        """The run's headline numbers (``summary.json``; fields in docs/output.md)."""
        eng = self.engine
        case = self.case
        counts = eng.counters()
        wall = max(self.wall_seconds, 1e-300)
        out = {"case": case.name, "config_id": case.config_id(), "status": self.status,
               "N": case.N, "phi": case.particles.phi, "diameter": case.sigma,
               "mass": case.mass, "box": list(case.L), "shear_rate": case.shear_rate,
               "events": counts["events"], "collisions": counts["collisions"],
               "cell_crossings": counts["cell_crossings"], "stale_events": counts["stale"],
               "edge_wraps": counts["edge_wraps"], "cell_slabs": int(eng.cells.slabs),
               "sim_time": eng.time, "wall_seconds": self.wall_seconds,
               "kernel_seconds": eng.wall_seconds,
               "compile_seconds": self.compile_seconds_before + self.compile_seconds,
               "start_seconds": self.start_seconds,
               "events_per_second": counts["events"] / wall,
               "collisions_per_second": counts["collisions"] / wall,
               "granflow_version": __version__}
        if self.stop_signal is not None:
            out["stop_signal"] = signal.Signals(self.stop_signal).name
        if self.recovered:
            out["recovered"] = self.recovered
        if case.walled:
            out["apparent_shear_rate"] = case.apparent_shear_rate
            out["wall_velocities"] = list(case.wall_velocities)
            out["wall_event_share"] = counts["wall_collisions"] / max(counts["events"], 1)
            out["plate_collisions"] = counts["plate_collisions"]
            out["load_updates"] = counts["load_updates"]
            if case.loaded:
                out["load_pressure"] = case.load_pressure
                scale = case.stress_scale
                out["load_star"] = case.load_pressure / scale if scale > 0 else None
            out["start"] = self.start_info
        for obs in self.observers:
            out.update(obs.summary(out))
        return out

    # --- the run ----------------------------------------------------------------------------------
    def run(self, max_samples: int | None = None) -> dict:
        """Run to the end (or until Ctrl-C, or ``max_samples`` samples, for tests).

        Returns the summary; ``summary["status"]`` is "finished" or "interrupted".
        """
        if self.status == "finished":
            try:
                summ = self.summary()
                if self.out_dir is not None and not (self.out_dir / "summary.json").exists():
                    self._write_final_files(summ)  # a finished run whose final files were lost
                return summ
            finally:
                self._release_lock()
        resuming = self.status != "new"
        # the handlers come first: a signal while run.h5 is created is honoured, not fatal
        old_handlers = {}
        for sig in STOP_SIGNALS:
            try:
                old_handlers[sig] = signal.signal(sig, self._on_stop_signal)
            except ValueError:  # not the main thread: the caller handles signals
                break
        bar = None
        samples = 0
        try:
            self._open_output(resuming)
            self.status = "running"
            bar = self._progress_bar()
            t_start = _time.perf_counter()
            last_ck = t_start
            if not resuming:
                self._sample()
                # from the first moment on, an interrupted run can be resumed
                self.checkpoint()
            while self.phase != "done":
                if self._interrupted:  # a stop requested before the run started
                    self.status = "interrupted"
                    self.checkpoint()
                    return self.summary()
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
                if now - last_ck > self.case.run.checkpoint_seconds:
                    self.checkpoint()
                    last_ck = now
            self.wall_seconds += _time.perf_counter() - t_start
            self.status = "finished"
            self.checkpoint()
            summ = self.summary()
            self._write_final_files(summ)
            return summ
        finally:
            if bar is not None:
                bar.close(f"t = {self.engine.time:.4g} s, {self.engine.collisions:.3g} collisions",
                          "finished" if self.status == "finished" else "stopped")
            for sig, handler in old_handlers.items():
                signal.signal(sig, handler)
            if self.writer is not None:
                self.writer.close()
                self.writer = None
            self._release_lock()

    def _on_events(self, buf, n):
        for obs in self.observers:
            obs.on_events(buf, n)
            for name, rec in obs.records().items():
                if self.writer is not None and len(rec):
                    self.writer.append_records(name, rec)
                    self.n_records[name] = self.n_records.get(name, 0) + len(rec)

    def _write_final_files(self, summ: dict) -> None:
        if self.out_dir is None:
            return
        if self.images.ambiguous:
            _log.warning("%d particle steps between samples were longer than %.0f %% of a box "
                         "edge: their run.h5 image counts may be off by one box (sample more "
                         "often)", self.images.ambiguous, 100 * self.images.max_jump)
        for obs in self.observers:
            obs.write_files(self.out_dir)
        # summary.json last: its presence means the run's files are complete
        tmp = self.out_dir / "summary.json.tmp"
        tmp.write_text(json.dumps(summ, indent=2) + "\n")
        tmp.replace(self.out_dir / "summary.json")

    def _on_stop_signal(self, signum, frame):
        if self._interrupted and not self._writing:  # a second signal: stop at once
            raise KeyboardInterrupt
        self.request_stop(signum)

    def request_stop(self, signum: int = signal.SIGINT) -> None:
        """Stop the run at the next sample with a checkpoint, as a stop signal does (the CLI
        passes on a signal that arrived while the run was being set up).
        """
        self._interrupted = True
        self.stop_signal = self.stop_signal or signum

    # --- progress -----------------------------------------------------------------------------------
    def _progress_bar(self):
        if not self.progress:
            return None
        from .progress import Progress

        return Progress(self.case.name, logger=_log)

    def _update_bar(self, bar):
        run = self.case.run
        has_eq = bool(run.equilibrate_time) or bool(run.equilibrate_collisions_per_particle)
        t_stop, c_stop = self._targets()
        eng = self.engine
        if t_stop is not None:
            frac = (eng.time - self.phase_t0) / max(t_stop - self.phase_t0, 1e-300)
            where = f"t = {eng.time:.4g}/{t_stop:.4g} s, {eng.collisions:.3g} collisions"
        else:
            frac = (eng.collisions - self.phase_c0) / max(c_stop - self.phase_c0, 1)
            where = f"t = {eng.time:.4g} s, {eng.collisions:.3g}/{c_stop:.3g} collisions"
        total = 0.5 * frac if (has_eq and self.phase == "equilibrate") else (
            0.5 + 0.5 * frac if has_eq else frac)
        rate = eng.collisions / max(self.wall_seconds, 1e-9)
        bar.update(total, f"{self.phase} {where}, {rate:.3g} collisions/s")
