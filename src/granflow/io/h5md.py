"""H5MD 1.1 (HDF5 for molecular data, de Buyl et al., Comput. Phys. Commun. 185, 1546 (2014)).

Layout written by :class:`H5MDWriter` (F frames of N particles, S observable samples)::

    /h5md                      version = [1, 1]
        author                 name (and email when known)
        creator                name = "granflow", version
        modules/units          version = [1, 0], system = "SI"
    /particles/all
        box                    dimension = 3, boundary = (periodic, periodic, periodic | none)
            edges              step, time, value (F, 3) or, Lees–Edwards, (F, 3, 3)  [m]
        position               step (F,), time (F,) [s], value (F, N, 3)            [m]
        velocity               step, time, value (F, N, 3)                          [m s-1]
        angular_velocity       step, time, value (F, N, 3)                          [rad s-1]
        species                (N,) int: index into the case's [particles] species, 0 with one
        mass                   (N,) float                                           [kg]
        diameter               (N,) float                                           [m]
    /observables/<name>        step (S,), time (S,) [s], value (S,)
    /parameters                attribute case_toml (the resolved case)

``step`` and ``time`` of the box edges, velocities and angular velocities are hard links to
those of ``position``: the frames share one time axis, as H5MD requires of the box. The
``unit`` attributes follow the H5MD ``units`` module (SI symbols, powers written ``s-1``), and
every string attribute is a fixed-length string, as H5MD asks. ``angular_velocity`` and
``diameter`` are granflow's own elements (H5MD allows elements it does not name); with one
species the spheres of a run are identical and ``species`` is 0 throughout, a mixture's
particles carry their species index (in the order of the case's ``[particles] species``) and
their own mass and diameter.

Boundaries: a periodic or Lees–Edwards box is periodic along all three axes; between walls z
is ``none`` and its edge (the gap H) is a placeholder. A Lees–Edwards box is stored as the
triclinic cell of its images, the rows of ``edges/value[k]`` being the box vectors
a = (Lx, 0, 0), b = (0, Ly, 0), c = (Δx, 0, Lz) with Δx(t_k) the image offset in [0, Lx) at
frame k; the offset is also the observable ``lees_edwards_offset`` and the shear rate an
attribute of the box group. Positions are wrapped into [0, Lx) × [0, Ly) × [0, Lz), which is
one periodic image of the triclinic cell.
"""
from __future__ import annotations

import getpass
import os
from pathlib import Path

import h5py
import numpy as np

from .._version import __version__
from ..box import lees_edwards_offset

#: units (H5MD units module notation) of the per-particle time series
FRAME_UNITS = {"position": "m", "velocity": "m s-1", "angular_velocity": "rad s-1"}

#: units of the observable series granflow writes (dimensionless ones have none)
OBSERVABLE_UNITS = {
    "temperature": "m+2 s-2", "kinetic_energy": "J", "potential_energy": "J",
    "lees_edwards_offset": "m", "plate_bottom_z": "m", "plate_top_z": "m",
}

#: version of the H5MD units module the files follow
UNITS_MODULE_VERSION = (1, 0)

#: the environment variable naming the author when the case names none
AUTHOR_ENV = "GRANFLOW_AUTHOR"

#: a case TOML longer than this (bytes) is stored as a dataset: HDF5 keeps attributes in the
#: object header, which holds at most 64 KiB
MAX_ATTR_BYTES = 48 * 1024


def fixed_string(text: str) -> np.ndarray:
    """``text`` as a scalar of an HDF5 fixed-length string type (ASCII, or UTF-8 if needed).

    Parameters
    ----------
    text : str

    Returns
    -------
    ndarray, shape ()
        A 0-d array whose dtype maps to a fixed-length, null-padded HDF5 string.
    """
    raw = text.encode("utf-8")
    encoding = "ascii" if raw.isascii() else "utf-8"
    dtype = h5py.string_dtype(encoding, length=max(1, len(raw)))
    return np.array(raw, dtype=dtype)


def set_string_attr(obj: h5py.HLObject, name: str, text: str) -> None:
    """Write the attribute ``name`` of ``obj`` as a fixed-length string (:func:`fixed_string`)."""
    value = fixed_string(text)
    obj.attrs.create(name, value, dtype=value.dtype)


def resolve_author(name: str | None = None) -> str:
    """The author written into ``/h5md/author``: the case's ``[run] author``, else the
    environment variable ``GRANFLOW_AUTHOR``, else the login name, else "unknown".

    Parameters
    ----------
    name : str or None
        ``[run] author`` of the case (None when it names nobody).
    """
    for candidate in (name, os.environ.get(AUTHOR_ENV)):
        if candidate and candidate.strip():
            return candidate.strip()
    try:
        login = getpass.getuser()
    except (OSError, KeyError):  # no LOGNAME/USER and no passwd entry for the uid
        login = ""
    return login or "unknown"


def box_boundary(walls: bool) -> list[str]:
    """H5MD ``box/boundary`` of a granflow box: z is "none" between walls."""
    return ["periodic", "periodic", "none" if walls else "periodic"]


def triclinic_edges(L, offset: float) -> np.ndarray:
    """Box vectors of a Lees–Edwards box as rows, (3, 3) [m]: a = (Lx, 0, 0), b = (0, Ly, 0),
    c = (Δx, 0, Lz), the image one box above being shifted by Δx along x.

    Parameters
    ----------
    L : array_like, (3,)
        Edges (Lx, Ly, Lz) [m].
    offset : float
        Image offset Δx [m].
    """
    Lx, Ly, Lz = (float(x) for x in L)
    return np.array([[Lx, 0.0, 0.0], [0.0, Ly, 0.0], [float(offset), 0.0, Lz]])


def _element(group: h5py.Group, name: str, shape: tuple, clock: h5py.Group | None,
             unit: str | None, dtype="f8") -> h5py.Group:
    """A new time-dependent element ``name`` with ``value`` (0,) + shape; ``step`` and ``time``
    are hard links to those of ``clock`` (or new datasets when ``clock`` is None).
    """
    g = group.create_group(name)
    if clock is None:
        g.create_dataset("step", shape=(0,), maxshape=(None,), dtype="i8", chunks=(1024,))
        g.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(1024,))
        set_string_attr(g["time"], "unit", "s")
    else:
        g["step"] = clock["step"]
        g["time"] = clock["time"]
    rows = 1 if int(np.prod(shape)) >= 1024 else 256
    value = g.create_dataset("value", shape=(0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                             chunks=(rows,) + shape)
    if unit:
        set_string_attr(value, "unit", unit)
    return g


def _append(g: h5py.Group, n: int, step: int, time: float, value) -> None:
    """Write row n of an element; datasets shared with an element written before are skipped."""
    for key, data in (("step", step), ("time", time), ("value", value)):
        ds = g[key]
        if ds.shape[0] == n:
            ds.resize(n + 1, axis=0)
            ds[n] = data


class H5MDWriter:
    """Writes frames and observables of one run to ``run.h5`` (H5MD 1.1, see the module).

    Parameters
    ----------
    path : path
        The file.
    N : int
        Particles per frame.
    L : array_like, (3,)
        Box edges (Lx, Ly, Lz) [m]; between walls Lz is the gap (a placeholder in H5MD terms).
    case_toml : str
        The resolved case, stored in ``/parameters``.
    shear_rate : float
        γ [1/s] of a Lees–Edwards box (an attribute of the box group).
    lees_edwards : bool
        A sheared periodic box: the edges are the triclinic cell of the images.
    resume_frames : int or None
        On resume, the frames written up to the checkpoint (later ones are dropped).
    mode : str or None
        How the file is opened: None (the default) keeps the old behaviour, ``"a"`` on resume
        and ``"w"`` for a new run. ``"w"`` truncates whatever is there, including the file of
        another run still writing where HDF5 file locking is off (NFS, Lustre); a caller holding
        the run-folder lock should pass ``"x"`` for a new run (fails if ``run.h5`` exists: move
        the old run aside first, :func:`granflow.io.manifest.move_aside`) and ``"r+"`` on
        resume (fails if it is missing, never creates).
    run_id : str or None
        Written into the root attributes (:data:`granflow.io.manifest.H5_RUN_ID_ATTR`) of a new
        file, so a resume can check that ``run.h5`` belongs to its checkpoint.
    walls : bool
        z bounded by walls (boundary "none" along z).
    mass : float or array_like (N,) or None
        Particle masses [kg] (``particles/all/mass``; left out when None).
    diameter : float or array_like (N,) or None
        Particle diameters [m] (``particles/all/diameter``; left out when None).
    species : array_like (N,) of int or None
        Species index of each particle (``particles/all/species``; None: 0 for all).
    author : str or None
        The person responsible for the run (:func:`resolve_author` when None).
    """

    def __init__(self, path, N: int, L, case_toml: str, shear_rate: float = 0.0,
                 lees_edwards: bool = False, resume_frames: int | None = None,
                 mode: str | None = None, run_id: str | None = None, *, walls: bool = False,
                 mass=None, diameter=None, author: str | None = None, species=None):
        self.path = Path(path)
        self.L = np.asarray(L, dtype=float)
        self.shear_rate = float(shear_rate)
        self.lees_edwards = bool(lees_edwards)
        if mode is None:
            mode = "a" if resume_frames is not None else "w"
        if resume_frames is None and mode not in ("w", "x", "w-"):
            raise ValueError(f"a new run.h5 is opened with mode 'w' or 'x', not {mode!r}")
        if resume_frames is not None and mode not in ("a", "r+"):
            raise ValueError(f"a resumed run.h5 is opened with mode 'a' or 'r+', not {mode!r}")
        if mode in ("x", "w-") and self.path.exists():
            raise FileExistsError(f"{self.path} exists: it belongs to an earlier run (move it "
                                  f"aside with --force) and is not overwritten")
        if lees_edwards and walls:
            raise ValueError("walls and Lees–Edwards images exclude each other")
        self.f = h5py.File(self.path, mode)
        if resume_frames is None:
            self._create(N, case_toml, run_id, walls, mass, diameter, author, species)
        parts = self.f["particles/all"]
        self.frames = {name: parts[name] for name in FRAME_UNITS}
        # the box edges are a time-dependent element (files of older versions held a dataset)
        edges = parts["box"].get("edges")
        self.edges = edges if isinstance(edges, h5py.Group) else None
        if resume_frames is not None:
            self.truncate_frames(resume_frames)

    def _create(self, N: int, case_toml: str, run_id, walls: bool, mass, diameter, author,
                species=None) -> None:
        f = self.f
        if run_id is not None:
            set_string_attr(f, "granflow_run_id", run_id)
        h5md = f.create_group("h5md")
        h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
        set_string_attr(h5md.create_group("author"), "name", resolve_author(author))
        creator = h5md.create_group("creator")
        set_string_attr(creator, "name", "granflow")
        set_string_attr(creator, "version", __version__)
        units = h5md.create_group("modules/units")
        units.attrs["version"] = np.array(UNITS_MODULE_VERSION, dtype=np.int32)
        set_string_attr(units, "system", "SI")

        parts = f.create_group("particles/all")
        box = parts.create_group("box")
        box.attrs["dimension"] = np.int32(3)
        box.attrs["boundary"] = np.array([b.encode() for b in box_boundary(walls)], dtype="S8")
        box.attrs["lees_edwards"] = int(self.lees_edwards)
        box.attrs["shear_rate"] = self.shear_rate
        position = _element(parts, "position", (N, 3), None, FRAME_UNITS["position"])
        for name in ("velocity", "angular_velocity"):
            _element(parts, name, (N, 3), position, FRAME_UNITS[name])
        _element(box, "edges", (3, 3) if self.lees_edwards else (3,), position, "m")
        parts.create_dataset("species", data=np.zeros(N, dtype=np.int32) if species is None
                             else np.asarray(species, dtype=np.int32))
        for name, data, unit in (("mass", mass, "kg"), ("diameter", diameter, "m")):
            if data is not None:
                ds = parts.create_dataset(name, data=np.broadcast_to(
                    np.asarray(data, dtype=float), (N,)))
                set_string_attr(ds, "unit", unit)

        params = f.create_group("parameters")
        if len(case_toml.encode("utf-8")) <= MAX_ATTR_BYTES:
            set_string_attr(params, "case_toml", case_toml)
        else:
            params.create_dataset("case_toml", data=fixed_string(case_toml))
        f.create_group("observables")

    @property
    def n_frames(self) -> int:
        """Frames written so far."""
        return self.frames["position"]["time"].shape[0]

    def truncate_frames(self, n: int) -> None:
        """Drop frames written after a checkpoint (they are written again on resume)."""
        groups = list(self.frames.values()) + ([self.edges] if self.edges is not None else [])
        for g in groups:
            for key in ("step", "time", "value"):
                g[key].resize(n, axis=0)

    def edges_at(self, time: float, offset: float | None = None) -> np.ndarray:
        """Box edges at ``time``: (3,), or for Lees–Edwards the (3, 3) box vectors [m].

        Parameters
        ----------
        time : float
            Simulated time [s].
        offset : float or None
            Lees–Edwards image offset Δx [m] (from γ, L and ``time`` when None).
        """
        if not self.lees_edwards:
            return self.L.copy()
        if offset is None:
            offset = lees_edwards_offset(self.shear_rate, self.L, time)
        return triclinic_edges(self.L, offset)

    def write_frame(self, step: int, time: float, r, v, omega, le_offset: float | None = None) -> None:
        """Append one frame: positions, velocities, angular velocities (N, 3) at ``time``.

        Parameters
        ----------
        step : int
            Events executed so far.
        time : float
            Simulated time [s].
        r, v, omega : array_like, (N, 3)
            Positions [m], velocities [m/s], angular velocities [rad/s].
        le_offset : float or None
            Lees–Edwards image offset Δx(time) [m] used by the engine (computed when None).
        """
        n = self.n_frames
        for name, data in (("position", r), ("velocity", v), ("angular_velocity", omega)):
            _append(self.frames[name], n, step, time, data)
        if self.edges is not None:
            _append(self.edges, n, step, time, self.edges_at(time, le_offset))

    def write_observables(self, series: dict[str, list]) -> None:
        """Rewrite every observable time series (``time`` and ``step`` lists included)."""
        obs = self.f["observables"]
        time = np.asarray(series["time"], dtype=float)
        step = np.asarray(series["step"], dtype=np.int64)
        for name, values in series.items():
            if name in ("time", "step"):
                continue
            if name in obs:
                del obs[name]
            g = obs.create_group(name)
            g.create_dataset("step", data=step)
            set_string_attr(g.create_dataset("time", data=time), "unit", "s")
            value = g.create_dataset("value", data=np.asarray(values, dtype=float))
            if name in OBSERVABLE_UNITS:
                set_string_attr(value, "unit", OBSERVABLE_UNITS[name])

    def append_records(self, name: str, rec: np.ndarray) -> None:
        """Append a structured array of event records to the group ``/name``, one extendable
        dataset per field (e.g. ``/wall_impulses``: time, wall, impulse (n, 3), x, y).
        """
        fields = rec.dtype.names or ()
        if not fields:
            raise ValueError("event records must be a structured array")
        if name not in self.f:
            g = self.f.create_group(name)
            for field in fields:
                sub = rec.dtype[field]
                shape = (0,) + sub.shape
                g.create_dataset(field, shape=shape, maxshape=(None,) + sub.shape,
                                 dtype=sub.base, chunks=True)
        g = self.f[name]
        n = g[fields[0]].shape[0]
        for field in fields:
            g[field].resize(n + len(rec), axis=0)
            g[field][n:] = rec[field]

    def n_records(self, name: str) -> int:
        """Records in ``/name`` (0 if none were written)."""
        if name not in self.f:
            return 0
        g = self.f[name]
        return next(iter(g.values())).shape[0]

    def truncate_records(self, name: str, n: int) -> None:
        """Drop the records of ``/name`` written after a checkpoint (keep the first n)."""
        if name in self.f:
            for ds in self.f[name].values():
                ds.resize(n, axis=0)

    def flush(self) -> None:
        """Push buffered data to the file."""
        self.f.flush()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self.f:
            self.f.close()
            self.f = None
