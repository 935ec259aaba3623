"""Read-only access to a run folder: ``case.toml``, ``run.h5`` (H5MD), ``summary.json``.

``RunFolder(run_dir)`` opens ``run.h5`` lazily and keeps it open until :meth:`RunFolder.close`
(or the end of a ``with`` block). :meth:`RunFolder.frames` yields the frames as
:class:`~granflow.frame.Frame` objects, each with its :class:`~granflow.box.FrameBox` (under
Lees–Edwards the image offset Δx(t) from the triclinic box edges of the frame, else from the
``lees_edwards_offset`` observable (files of older versions), else (γHt) mod Lx; between walls
the plate heights from the ``plate_bottom_z``/``plate_top_z`` observables), its time and its
step. :meth:`RunFolder.arrays` reads raw (N, 3) arrays.
"""
from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import nullcontext
from pathlib import Path

import h5py
import numpy as np

from ..box import FrameBox
from ..config import Case
from ..frame import Frame

#: boundary kinds whose z axis is periodic
PERIODIC_Z_KINDS = ("periodic", "lees-edwards")

#: H5MD particle groups and the Frame field each fills
FIELDS = {"position": "positions", "velocity": "velocities", "angular_velocity": "omega"}


class RunFolder:
    """A run folder, read-only.

    Parameters
    ----------
    run_dir : path
        The folder holding ``case.toml``, ``run.h5`` and (when finished) ``summary.json``.

    Attributes
    ----------
    dir : Path
    case : granflow.config.Case
    summary : dict
        ``summary.json`` ({} when absent).
    """

    def __init__(self, run_dir):
        self.dir = Path(run_dir)
        self.case = Case.from_file(self.dir / "case.toml")
        s = self.dir / "summary.json"
        self.summary = json.loads(s.read_text()) if s.exists() else {}
        self._f = None
        self._obs_cache: dict = {}

    @classmethod
    def open(cls, run):
        """A context manager for ``run``: a path opens a new RunFolder (closed at the end of the
        ``with`` block); a RunFolder is used as it is (left open for its owner).
        """
        return nullcontext(run) if isinstance(run, cls) else cls(run)

    def __repr__(self) -> str:
        return f"RunFolder({str(self.dir)!r})"

    # --- file ----------------------------------------------------------------------------------
    @property
    def h5(self) -> h5py.File:
        """``run.h5``, opened read-only on first use."""
        if self._f is None:
            self._f = h5py.File(self.dir / "run.h5", "r")
        return self._f

    def close(self) -> None:
        """Close ``run.h5`` (it reopens on the next read)."""
        if self._f is not None:
            self._f.close()
            self._f = None
        self._obs_cache = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- geometry --------------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        """Boundary kind: "periodic", "lees-edwards" or "walls"."""
        return self.case.boundary.kind

    @property
    def periodic_z(self) -> bool:
        """True if z is periodic (periodic and Lees–Edwards boxes)."""
        return self.kind in PERIODIC_Z_KINDS

    @property
    def L(self) -> np.ndarray:
        """Box edges (Lx, Ly, H), (3,) [m]."""
        return np.asarray(self.case.L, dtype=float)

    def _observable_at(self, name: str, t: float):
        """The value of observable ``name`` sampled at time t, or None."""
        key = "observables/" + name
        if key not in self._obs_cache:
            g = self.h5.get(key)
            self._obs_cache[key] = None if g is None or not g["time"].shape[0] else (
                g["time"][:], g["value"][:])
        rec = self._obs_cache[key]
        if rec is None:
            return None
        ot, ov = rec
        j = int(np.argmin(np.abs(ot - t)))
        if abs(ot[j] - t) <= 1e-9 * max(1.0, abs(t)):
            return float(ov[j])
        return None

    def _edges_offset(self, k: int) -> float | None:
        """Δx of frame k from the triclinic ``box/edges`` (the x component of the third box
        vector), or None when the file stores the edges otherwise.
        """
        edges = self.h5["particles/all/box"].get("edges")
        if not isinstance(edges, h5py.Group) or edges["value"].ndim != 3:
            return None
        return float(edges["value"][k, 2, 0])

    def box(self, k: int) -> FrameBox:
        """The :class:`~granflow.box.FrameBox` of frame k (Lees–Edwards offset, plate heights).

        Parameters
        ----------
        k : int
            Frame index.
        """
        t = float(self._cached("frame_times", "particles/all/position/time")[k])
        case = self.case
        box = FrameBox(self.L, (True, True, self.periodic_z), shear_rate=case.shear_rate)
        if case.lees_edwards:
            off = self._edges_offset(k)
            if off is None:
                off = self._observable_at("lees_edwards_offset", t)
            return FrameBox(box.L, box.periodic, off, box.shear_rate) if off is not None \
                else box.at(t)
        if case.walls:
            zb = self._observable_at("plate_bottom_z", t)
            zt = self._observable_at("plate_top_z", t)
            if zb is not None and zt is not None:
                return FrameBox(box.L, box.periodic, walls=(zb, zt))
        return box

    # --- frames ----------------------------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Frames in ``run.h5``."""
        return int(self.h5["particles/all/position/time"].shape[0])

    def _cached(self, key, path):
        if key not in self._obs_cache:
            self._obs_cache[key] = self.h5[path][:]
        return self._obs_cache[key]

    @property
    def frame_times(self) -> np.ndarray:
        """Time of each frame, (n_frames,) [s]."""
        return self._cached("frame_times", "particles/all/position/time").copy()

    @property
    def frame_steps(self) -> np.ndarray:
        """Events executed at each frame, (n_frames,) int."""
        return self._cached("frame_steps", "particles/all/position/step").copy()

    @property
    def production_start(self) -> float:
        """Simulated time at which production began [s]."""
        s = self.summary
        if "sim_time" in s and "production_time" in s:
            return float(s["sim_time"]) - float(s["production_time"])
        return float(self.case.equilibrate_time)

    def frame_indices(self, frames="production") -> np.ndarray:
        """Indices of the frames chosen by "production", "all" or an explicit sequence.

        "production": the frames at or after :attr:`production_start` (all frames if none).
        """
        n = self.n_frames
        if isinstance(frames, str):
            if frames == "all":
                return np.arange(n)
            if frames == "production":
                t = self.frame_times
                t0 = self.production_start
                idx = np.nonzero(t >= t0 - 1e-9 * max(1.0, abs(t0)))[0]
                return idx if len(idx) else np.arange(n)
            raise ValueError(f"frames must be 'production', 'all' or indices, not {frames!r}")
        return np.asarray(frames, dtype=int)

    def arrays(self, k: int, names=("position", "velocity")):
        """Raw arrays of frame k.

        Parameters
        ----------
        k : int
            Frame index.
        names : sequence of str
            Among "position" [m], "velocity" [m/s], "angular_velocity" [1/s].

        Returns
        -------
        ndarray (N, 3), or a tuple of them when several names are given
        """
        g = self.h5["particles/all"]
        out = tuple(np.asarray(g[f"{name}/value"][k], dtype=float) for name in names)
        return out if len(out) > 1 else out[0]

    def frame(self, k: int, fields=("position", "velocity")) -> Frame:
        """Frame k with its box, time and step.

        Parameters
        ----------
        k : int
            Frame index.
        fields : sequence of str
            What to read: "position" (always read), "velocity", "angular_velocity".
        """
        k = int(k)
        names = ["position"] + [f for f in fields if f != "position"]
        unknown = set(names) - set(FIELDS)
        if unknown:
            raise ValueError(f"unknown frame fields {sorted(unknown)}; choose from {list(FIELDS)}")
        data = self.arrays(k, names)
        data = data if isinstance(data, tuple) else (data,)
        kw = {FIELDS[n]: a for n, a in zip(names, data, strict=True)}
        t = self._cached("frame_times", "particles/all/position/time")[k]
        step = self._cached("frame_steps", "particles/all/position/step")[k]
        return Frame(self.box(k), time=float(t), step=int(step), species=self.species, **kw)

    @property
    def species(self) -> np.ndarray | None:
        """(N,) species index of each particle of a mixture (in the order of the case's
        ``[particles] species``), the frames' ``species``; None with one species.
        """
        if not self.case.mixture:
            return None
        if "species" not in self._obs_cache:
            ds = self.h5["particles/all"].get("species")
            sp = np.asarray(ds[:], dtype=np.int64) if ds is not None else None
            if sp is None or not sp.any():  # written before run files held the species
                sp = self.case.species_of_particles()
            self._obs_cache["species"] = sp
        return self._obs_cache["species"]

    def frames(self, frames="production", fields=("position", "velocity"),
               stride: int = 1) -> Iterator[Frame]:
        """Iterate over frames (read one at a time).

        Parameters
        ----------
        frames : "production" | "all" | sequence of int
            As for :meth:`frame_indices`.
        fields : sequence of str
            As for :meth:`frame`.
        stride : int
            Every ``stride``-th of the chosen frames.

        Yields
        ------
        Frame
        """
        for k in self.frame_indices(frames)[::stride]:
            yield self.frame(int(k), fields)

    def observable(self, name: str):
        """(time (S,) [s], value (S, ...)) of an observable series."""
        g = self.h5[f"observables/{name}"]
        return g["time"][:], g["value"][:]
