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
        image                  step, time, value (F, N, 3) int (the periodic image counts)
        species                (N,) int, the index into its attribute ``names``
        mass                   (N,) float                                           [kg]
        diameter               (N,) float                                           [m]
    /observables/<name>        step (S,), time (S,) [s], value (S,)
    /wall_impulses             time (n,) [s], wall (n,), impulse (n, 3) [kg m s-1], x, y [m]
    /parameters                attribute case_toml (the resolved case)

``step`` and ``time`` of the box edges, velocities and angular velocities are hard links to
those of ``position``: the frames share one time axis, as H5MD requires of the box. The
``unit`` attributes follow the H5MD ``units`` module (SI symbols, powers written ``s-1``), and
every string attribute is a fixed-length string, as H5MD asks. ``angular_velocity`` and
``diameter`` are granflow's own elements (H5MD allows elements it does not name). ``species``
is the index of each particle's species in ``[particles] species`` (0 throughout with one
species), the species names are its attribute ``names``, and ``mass`` and ``diameter`` are
those of each particle (a mixture's differ). The wall hemispheres of a walled cell are not
written: the particle group holds the mobile spheres only.

Boundaries: a periodic or Lees–Edwards box is periodic along all three axes; between walls z
is ``none`` and its edge (the gap H) is a placeholder. A Lees–Edwards box is stored as the
triclinic cell of its images, the rows of ``edges/value[k]`` being the box vectors
a = (Lx, 0, 0), b = (0, Ly, 0), c = (Δx, 0, Lz) with Δx(t_k) the image offset in [0, Lx) at
frame k; the offset is also the observable ``lees_edwards_offset`` and the shear rate an
attribute of the box group. Positions are wrapped into [0, Lx) × [0, Ly) × [0, Lz), which is
one periodic image of the triclinic cell. ``image`` holds, per frame and particle, the integers
(n_a, n_b, n_c) of the image followed continuously since the start: the unwrapped position is
position + n_a a + n_b b + n_c c with the box vectors of that frame (under Lees–Edwards c
carries Δx(t_k), so the image of a particle that stayed put gains n_a as the offset wraps);
along z between walls n_c is 0. The counts are followed from sample to sample
(:class:`ImageTracker`).

The per-collision records ``/wall_impulses`` (:class:`granflow.observers.walls.WallObserver`)
are a group of one dataset per field, each with its unit (:data:`RECORD_UNITS`).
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

#: units of the fields of the event-record groups (fields without a unit are counts or labels)
RECORD_UNITS = {"wall_impulses": {"time": "s", "impulse": "kg m s-1", "x": "m", "y": "m"}}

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


class ImageTracker:
    """Periodic image counts of wrapped positions, followed from one sample to the next.

    Between two samples a particle moves far less than half a box edge, so the image it is
    followed in is the one nearest its previous unwrapped position. With the box vectors
    a = (Lx, 0, 0), b = (0, Ly, 0), c = (Δx(t), 0, Lz) (c = (0, 0, Lz) without Lees–Edwards),
    the unwrapped position is u = r + n_a a + n_b b + n_c c, and from the previous u′ at t′:

        n_c = round((u′_z - r_z)/Lz),   n_b = round((u′_y - r_y)/Ly),
        n_a = round((u′_x + γ (z̄ - Lz/2)(t - t′) - r_x - n_c Δx(t))/Lx)

    where z̄ is the mean unwrapped height of the step: under Lees–Edwards the image n_c boxes up
    streams γ n_c Lz faster (docs/physics.md §3.5), so the mean-flow displacement is taken out
    before the nearest image is chosen (as :func:`granflow.analysis.diffusion.unwrap` does).
    Between walls z has no images (n_c = 0). A step longer than ``max_jump`` of an edge after
    the mean flow is taken out is ambiguous; such steps are counted in :attr:`ambiguous`.

    Parameters
    ----------
    L : array_like, (3,)
        Box edges (Lx, Ly, Lz) [m].
    periodic_z : bool
        z periodic (False between walls).
    shear_rate : float
        γ [1/s] of a Lees–Edwards box (0 otherwise).
    max_jump : float
        Largest accepted peculiar step, as a fraction of the edge.
    """

    def __init__(self, L, periodic_z: bool = True, shear_rate: float = 0.0,
                 max_jump: float = 0.4):
        self.L = np.asarray(L, dtype=float)
        self.periodic_z = bool(periodic_z)
        self.shear_rate = float(shear_rate)
        self.max_jump = float(max_jump)
        #: (N, 3) int32 image counts at the last sample (None before the first)
        self.image: np.ndarray | None = None
        #: (N, 3) wrapped positions at the last sample [m]
        self.r: np.ndarray | None = None
        self.t = 0.0
        self.offset = 0.0
        #: particle steps found ambiguous so far
        self.ambiguous = 0

    def unwrapped(self) -> np.ndarray:
        """u = r + n_a a + n_b b + n_c c at the last sample, (N, 3) [m]."""
        assert self.image is not None and self.r is not None
        n = self.image.astype(float)
        u = self.r + n * self.L
        u[:, 0] += n[:, 2] * self.offset
        return u

    def update(self, r, t: float, offset: float = 0.0) -> np.ndarray:
        """The image counts of the wrapped positions ``r`` (N, 3) [m] at time ``t`` [s] with
        Lees–Edwards offset Δx(t) [m]; returns them, (N, 3) int32 (a copy).
        """
        r = np.array(r, dtype=float, copy=True)
        if self.image is None:
            img = np.zeros(r.shape, np.int32)
        else:
            up = self.unwrapped()
            Lx, Ly, Lz = self.L
            nc = np.round((up[:, 2] - r[:, 2]) / Lz) if self.periodic_z else np.zeros(len(r))
            nb = np.round((up[:, 1] - r[:, 1]) / Ly)
            flow = np.zeros(len(r))
            if self.shear_rate:
                zbar = 0.5 * (up[:, 2] + r[:, 2] + nc * Lz)
                flow = self.shear_rate * (zbar - 0.5 * Lz) * (t - self.t)
            na = np.round((up[:, 0] + flow - r[:, 0] - nc * offset) / Lx)
            img = np.stack([na, nb, nc], axis=1).astype(np.int32)
            u = r + img * self.L
            u[:, 0] += nc * offset
            step = u - up
            step[:, 0] -= flow
            self.ambiguous += int(np.count_nonzero(np.any(
                np.abs(step) > self.max_jump * self.L, axis=1)))
        self.image, self.r, self.t, self.offset = img, r, float(t), float(offset)
        return img.copy()

    def state_dict(self) -> dict:
        """Scalars of the tracker (JSON); the arrays are :meth:`arrays`."""
        return {"t": self.t, "offset": self.offset, "ambiguous": self.ambiguous,
                "started": self.image is not None}

    def arrays(self) -> dict[str, np.ndarray]:
        """The tracker's arrays: ``image`` (N, 3) int32 and ``r`` (N, 3) [m] ({} before the
        first sample).
        """
        if self.image is None or self.r is None:
            return {}
        return {"image": self.image, "r": self.r}

    def load_state(self, state: dict, arrays: dict[str, np.ndarray]) -> None:
        """Restore from :meth:`state_dict` and :meth:`arrays`."""
        self.t = float(state["t"])
        self.offset = float(state["offset"])
        self.ambiguous = int(state.get("ambiguous", 0))
        if state.get("started") and "image" in arrays:
            self.image = np.asarray(arrays["image"], np.int32)
            self.r = np.asarray(arrays["r"], float)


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
    species : array_like (N,) int or None
        Species index of each particle (None: 0 for all).
    species_names : sequence of str or None
        Names of the species, indexed by ``species`` (None: one species named ``A``).
    image : bool
        Write the ``image`` element (:meth:`write_frame` then takes the image counts).
    author : str or None
        The person responsible for the run (:func:`resolve_author` when None).
    """

    def __init__(self, path, N: int, L, case_toml: str, shear_rate: float = 0.0,
                 lees_edwards: bool = False, resume_frames: int | None = None,
                 mode: str | None = None, run_id: str | None = None, *, walls: bool = False,
                 mass=None, diameter=None, species=None, species_names=None,
                 image: bool = False, author: str | None = None):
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
            self._create(N, case_toml, run_id, walls, mass, diameter, author,
                         species, species_names, image)
        parts = self.f["particles/all"]
        self.frames = {name: parts[name] for name in FRAME_UNITS}
        #: the image element (None in files without one)
        self.image = parts.get("image")
        # the box edges are a time-dependent element (files of older versions held a dataset)
        edges = parts["box"].get("edges")
        self.edges = edges if isinstance(edges, h5py.Group) else None
        if resume_frames is not None:
            self.truncate_frames(resume_frames)

    def _create(self, N: int, case_toml: str, run_id, walls: bool, mass, diameter, author,
                species, species_names, image: bool) -> None:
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
        if image:
            _element(parts, "image", (N, 3), position, None, dtype="i4")
        sp = np.zeros(N, np.int32) if species is None else np.asarray(species, np.int32)
        if sp.shape != (N,) or (len(sp) and sp.min() < 0):
            raise ValueError(f"species: expected ({N},) indices ≥ 0, got shape {sp.shape}")
        names = list(species_names) if species_names is not None else ["A"]
        if len(sp) and sp.max() >= len(names):
            raise ValueError(f"species index {int(sp.max())} has no name among {names}")
        ds = parts.create_dataset("species", data=sp)
        width = max(1, max(len(n.encode("utf-8")) for n in names))
        ds.attrs.create("names", np.array([n.encode("utf-8") for n in names], dtype=f"S{width}"))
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
        groups = list(self.frames.values()) + [g for g in (self.edges, self.image) if g is not None]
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

    def write_frame(self, step: int, time: float, r, v, omega, le_offset: float | None = None,
                    image=None) -> None:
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
        image : array_like (N, 3) int or None
            Image counts (:class:`ImageTracker`); needed when the file has an image element.
        """
        n = self.n_frames
        if self.image is not None and image is None:
            raise ValueError("this run.h5 has an image element: write_frame needs image=")
        for name, data in (("position", r), ("velocity", v), ("angular_velocity", omega)):
            _append(self.frames[name], n, step, time, data)
        if self.image is not None:
            _append(self.image, n, step, time, image)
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
            units = RECORD_UNITS.get(name, {})
            for field in fields:
                sub = rec.dtype[field]
                shape = (0,) + sub.shape
                ds = g.create_dataset(field, shape=shape, maxshape=(None,) + sub.shape,
                                      dtype=sub.base, chunks=True)
                if field in units:
                    set_string_attr(ds, "unit", units[field])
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
