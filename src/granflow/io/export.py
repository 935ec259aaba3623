"""Export of run frames for OVITO, ASE, HOOMD and LAMMPS tools: extended XYZ, GSD and LAMMPS
text dump.

Every format carries, per particle, the position, velocity, radius (or diameter) and species, so
that a viewer draws a mixture with the right sizes. Wall hemispheres are not exported (run.h5
holds the mobile particles only). Which frames: :func:`select_frames` (``"all"``, ``"last"``, an
index, or a slice ``START:STOP[:STEP]``), then every ``stride``-th of them.

Extended XYZ (one file, frames concatenated): each frame is ``N``, then a comment line with
``Lattice="a1 a2 a3"`` (the three cell vectors, row by row), ``Origin="0 0 0"``,
``Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:species_name:S:1``, ``Time=t`` and
``pbc="T T T"`` (``"T T F"`` without z periodicity), then one line per particle. ``species`` is
the neutral symbol ``X`` (ASE maps species to chemical elements); ``species_name`` is the
species of ``[particles] species`` (``A`` with one species). Under Lees–Edwards the cell is the
triclinic one with a3 = (Δx, 0, H), Δx in [0, Lx) as in run.h5, and positions are wrapped into
it.

GSD (HOOMD schema): box ``[Lx, Ly, Lz, xy, xz, yz]`` with xz = Δx/H for Δx reduced to
[-Lx/2, Lx/2), positions centred on the origin as HOOMD expects, per-particle ``diameter`` [m],
``typeid`` and ``types`` (species names), ``mass`` [kg], velocities, and the frame's step.

LAMMPS text dump (``dump custom`` layout, SI values, one file): per frame ``ITEM: TIME``
(the simulated time [s], as ``dump_modify time yes`` writes it), ``ITEM: TIMESTEP`` (the frame
index), ``ITEM: NUMBER OF ATOMS``, ``ITEM: BOX BOUNDS xy xz yz pp pp pp`` (``pp pp ff`` between
walls: z bounded by the plates) with the bounding box of the triclinic cell, and
``ITEM: ATOMS id type x y z vx vy vz radius mass omegax omegay omegaz`` (``type`` = species
index + 1). Under Lees–Edwards the sheared cell is LAMMPS's restricted triclinic box with tilt
xz = Δx reduced to [-Lx/2, Lx/2) (LAMMPS refuses tilts beyond half the edge) and xy = yz = 0;
the bounds are written the LAMMPS way, ``xlo_bound = xlo + min(0, xy, xz, xy + xz)`` and
``xhi_bound = xhi + max(0, xy, xz, xy + xz)`` (y bounds likewise with yz), and positions are
wrapped into the tilted cell. Velocities are those of the particles, not of the images.
"""
from __future__ import annotations

import re
import shlex
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..frame import Frame
from .run_folder import RunFolder

#: the formats of :func:`export`, with their default file names in the run folder
FORMATS = {"xyz": "trajectory.xyz", "gsd": "trajectory.gsd", "lammps-dump": "trajectory.dump"}

#: the species name of a one-species run
SINGLE_TYPE_NAME = "A"

_SLICE = re.compile(r"^\s*(-?\d+)?\s*:\s*(-?\d+)?\s*(?::\s*(-?\d+)?\s*)?$")


def select_frames(spec, n_frames: int, stride: int = 1) -> np.ndarray:
    """Indices of the frames chosen by ``spec``, then every ``stride``-th of them.

    Parameters
    ----------
    spec : str or int or sequence of int
        ``"all"``; ``"last"``; an index k (negative counts from the end, as in Python);
        a slice ``"START:STOP[:STEP]"`` with Python's meaning (either end may be left out,
        STEP ≥ 1); or explicit indices.
    n_frames : int
        Frames in the run.
    stride : int
        ≥ 1; applied to the chosen frames (``"all"`` with stride 5 is ``"::5"``).

    Returns
    -------
    ndarray of int
        Frame indices in increasing order (in the given order for explicit indices).

    Raises
    ------
    ConfigError
        A value that names no frame, with what is allowed.
    """
    if isinstance(stride, bool) or not isinstance(stride, (int, np.integer)) or stride < 1:
        raise ConfigError(f"stride = {stride!r}: expected an integer ≥ 1")
    allowed = ("expected 'all', 'last', a frame index or START:STOP[:STEP] "
               f"(the run has {n_frames} frames, indices 0..{n_frames - 1})")
    if n_frames < 1:
        raise ConfigError("the run has no frames to export (run.h5 holds none yet)")
    idx: np.ndarray
    if isinstance(spec, (int, np.integer)) and not isinstance(spec, bool):
        spec = str(int(spec))
    if isinstance(spec, str):
        text = spec.strip()
        m = _SLICE.match(text)
        if text == "all":
            idx = np.arange(n_frames)
        elif text == "last":
            idx = np.array([n_frames - 1])
        elif re.fullmatch(r"-?\d+", text):
            k = int(text)
            if not -n_frames <= k < n_frames:
                raise ConfigError(f"frames = {spec!r}: frame {k} does not exist; {allowed}")
            idx = np.array([k % n_frames])
        elif m:
            start, stop, step = (None if g is None else int(g) for g in m.groups())
            if step is not None and step < 1:
                raise ConfigError(f"frames = {spec!r}: STEP {step} must be ≥ 1; {allowed}")
            idx = np.arange(n_frames)[start:stop:step]
            if not len(idx):
                raise ConfigError(f"frames = {spec!r} selects no frame; {allowed}")
        else:
            raise ConfigError(f"frames = {spec!r}: {allowed}")
    else:
        idx = np.asarray(list(spec) if isinstance(spec, Iterable) else spec, dtype=int).ravel()
        bad = idx[(idx < 0) | (idx >= n_frames)]
        if len(bad) or not len(idx):
            raise ConfigError(f"frames = {list(map(int, idx))}: indices must lie in "
                              f"0..{n_frames - 1} and name at least one frame")
    return idx[::stride]


@dataclass(frozen=True)
class ParticleTypes:
    """Per-particle constants of a run, in particle-id order (the order of the frames).

    Attributes
    ----------
    diameter : ndarray, (N,)
        σ_i [m].
    mass : ndarray, (N,)
        m_i [kg].
    typeid : ndarray, (N,) int
        Species index (the order of ``[particles] species``).
    names : tuple of str
        Species names, indexed by ``typeid``.
    """

    diameter: np.ndarray
    mass: np.ndarray
    typeid: np.ndarray
    names: tuple[str, ...]

    @classmethod
    def of_case(cls, case) -> ParticleTypes:
        """From a :class:`granflow.config.Case` (one species: the name ``A``)."""
        species = case.particles.species
        names = tuple(str(s["name"]) for s in species) if species else (SINGLE_TYPE_NAME,)
        return cls(np.asarray(case.diameters(), float), np.asarray(case.masses(), float),
                   np.asarray(case.species_of_particles(), np.int64), names)

    @property
    def radius(self) -> np.ndarray:
        """σ_i / 2 [m], (N,)."""
        return 0.5 * self.diameter

    @property
    def species_names(self) -> np.ndarray:
        """The species name of each particle, (N,) str."""
        return np.asarray(self.names)[self.typeid]


def reduced_offset(offset: float, Lx: float) -> float:
    """Δx reduced to [-Lx/2, Lx/2) [m] (the least tilted Lees–Edwards cell)."""
    return float((offset + 0.5 * Lx) % Lx - 0.5 * Lx)


def wrap_triclinic(r, L, offset: float):
    """Positions wrapped into the Lees–Edwards cell spanned by (Lx,0,0), (0,Ly,0), (Δx,0,H),
    origin 0: fractional coordinates in [0, 1) (any Δx, also negative).
    """
    r = np.array(r, dtype=float, copy=True)
    Lx, Ly, H = map(float, L)
    r[:, 2] = np.mod(r[:, 2], H)
    r[:, 1] = np.mod(r[:, 1], Ly)
    s = r[:, 0] - offset * r[:, 2] / H
    r[:, 0] -= np.floor(s / Lx) * Lx
    return r


def centred_in_cell(r, Lx, Ly, Lz, xz, z_centre=None):
    """Positions mapped into the origin-centred cell of box vectors (Lx,0,0), (0,Ly,0),
    (xz Lz, 0, Lz) (HOOMD/freud convention), through the fractional coordinates.
    """
    p = np.asarray(r, float) - 0.5 * np.array([Lx, Ly, 0.0])
    p[:, 2] -= 0.5 * Lz if z_centre is None else z_centre
    s3 = p[:, 2] / Lz
    s3 -= np.round(s3)
    s1 = (p[:, 0] - xz * p[:, 2]) / Lx
    s1 -= np.round(s1)
    s2 = p[:, 1] / Ly
    s2 -= np.round(s2)
    out = np.empty_like(p)
    out[:, 2] = s3 * Lz
    out[:, 1] = s2 * Ly
    out[:, 0] = s1 * Lx + xz * Lz * s3
    return out


# --- extended XYZ ------------------------------------------------------------------------------

def write_xyz(path, frame: Frame, sigma, mode: str = "w", species=None) -> Path:
    """Write (``mode="w"``) or append (``mode="a"``) one frame of extended XYZ.

    Parameters
    ----------
    path : path
    frame : Frame
        Positions, velocities (zeros when None), time and box (Lees–Edwards offset, periodic
        axes).
    sigma : float or array_like (N,)
        Diameters [m] (the radius column is σ_i/2).
    mode : "w" | "a"
    species : array_like (N,) of str, optional
        Species name of each particle (default ``A``); no spaces.

    Returns
    -------
    Path
    """
    path = Path(path)
    r = frame.positions
    N = len(r)
    v = np.zeros_like(r) if frame.velocities is None else frame.velocities
    L = frame.box.L
    le_offset = frame.box.le_offset
    Lx, Ly, H = map(float, L)
    if le_offset:
        r = wrap_triclinic(r, L, le_offset)
    radius = 0.5 * np.broadcast_to(np.asarray(sigma, dtype=float), (N,))
    names = np.broadcast_to(np.asarray(SINGLE_TYPE_NAME if species is None else species, str), (N,))
    lattice = f"{Lx:.16g} 0 0 0 {Ly:.16g} 0 {le_offset:.16g} 0 {H:.16g}"
    pbc = "T T T" if frame.box.periodic_z else "T T F"
    header = (f'Lattice="{lattice}" Origin="0 0 0" '
              "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:species_name:S:1 "
              f'Time={frame.time:.10g} pbc="{pbc}"')
    # "X": a neutral chemical symbol, so ASE (which maps species to elements) reads it
    rows = [f"X {a:.12g} {b:.12g} {c:.12g} {d:.9g} {e:.9g} {f:.9g} {g:.12g} {n}"
            for (a, b, c), (d, e, f), g, n in zip(r, v, radius, names, strict=True)]
    with path.open(mode) as fh:
        fh.write(f"{N}\n{header}\n")
        fh.write("\n".join(rows) + "\n")
    return path


def _xyz_columns(properties: str) -> list[tuple[str, str, int]]:
    parts = properties.split(":")
    return [(parts[k], parts[k + 1], int(parts[k + 2])) for k in range(0, len(parts), 3)]


def read_xyz(path):
    """Frames of an extended XYZ file written by :func:`write_xyz`: list of dicts with
    ``lattice`` (3, 3) [m], ``time`` [s], ``pbc``, ``positions`` (N, 3) [m], ``velocities``
    (N, 3) [m/s], ``radius`` (N,) [m] and ``species_name`` (N,) str (``A`` for files of older
    versions).
    """
    out = []
    lines = Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        n = int(lines[k])
        info = dict(tok.split("=", 1) for tok in shlex.split(lines[k + 1]))
        rows = [row.split() for row in lines[k + 2:k + 2 + n]]
        cols, c = {}, 0
        for name, _, width in _xyz_columns(info["Properties"]):
            cols[name] = [row[c:c + width] for row in rows]
            c += width
        fr = {"lattice": np.array(re.split(r"\s+", info["Lattice"].strip()), float).reshape(3, 3),
              "time": float(info["Time"]), "pbc": info["pbc"],
              "positions": np.array(cols["pos"], float),
              "velocities": np.array(cols["velo"], float),
              "radius": np.array(cols["radius"], float)[:, 0],
              "species_name": (np.array(cols["species_name"])[:, 0] if "species_name" in cols
                               else np.full(n, SINGLE_TYPE_NAME))}
        out.append(fr)
        k += 2 + n
    return out


def _indices(run: RunFolder, frames, stride: int) -> np.ndarray:
    """:func:`select_frames` on a run; ``"production"`` also names the production frames."""
    if isinstance(frames, str) and frames.strip() == "production":
        frames = run.frame_indices("production")
    return select_frames(frames, run.n_frames, stride)


def export_xyz(run_dir, path=None, frames="all", stride: int = 1) -> Path:
    """Write frames of a run folder to extended XYZ (default ``DIR/trajectory.xyz``).

    ``frames`` and ``stride`` as for :func:`select_frames`.
    """
    with RunFolder(run_dir) as run:
        types = ParticleTypes.of_case(run.case)
        names = types.species_names
        path = Path(path) if path else run.dir / FORMATS["xyz"]
        for n, k in enumerate(_indices(run, frames, stride)):
            write_xyz(path, run.frame(int(k)), types.diameter, mode="w" if n == 0 else "a",
                      species=names)
    return path


# --- GSD -------------------------------------------------------------------------------------

def have_gsd() -> bool:
    """True if the ``gsd`` package is installed."""
    try:
        import gsd.hoomd  # noqa: F401
    except ImportError:
        return False
    return True


def export_gsd(run_dir, path=None, frames="all", stride: int = 1) -> Path:
    """Write frames of a run folder to a GSD file (HOOMD schema; default ``DIR/trajectory.gsd``).
    Needs the ``gsd`` package. ``frames`` and ``stride`` as for :func:`select_frames`.
    """
    import gsd.hoomd

    run = RunFolder(run_dir)
    path = Path(path) if path else run.dir / FORMATS["gsd"]
    L = run.L
    with run:
        types = ParticleTypes.of_case(run.case)
        idx = _indices(run, frames, stride)
        # the walls' room: the HOOMD box is periodic, so a bounded z gets σ of space each side
        Lz = L[2] if run.periodic_z else L[2] + 2 * float(types.diameter.max())
        with gsd.hoomd.open(str(path), "w") as traj:
            for k in idx:
                frame = run.frame(int(k))
                r, v = frame.positions, frame.velocities
                assert v is not None  # frame() reads positions and velocities by default
                xz = frame.box.reduced_offset / L[2]
                fr = gsd.hoomd.Frame()
                fr.configuration.step = frame.step
                fr.configuration.box = [L[0], L[1], Lz, 0.0, xz, 0.0]
                p = centred_in_cell(r, L[0], L[1], Lz, xz, 0.5 * L[2])
                fr.particles.N = len(p)
                fr.particles.position = p.astype(np.float32)
                fr.particles.velocity = v.astype(np.float32)
                fr.particles.diameter = types.diameter.astype(np.float32)
                fr.particles.mass = types.mass.astype(np.float32)
                fr.particles.types = list(types.names)
                fr.particles.typeid = types.typeid.astype(np.uint32)
                traj.append(fr)
    return path


# --- LAMMPS text dump ----------------------------------------------------------------------------

#: per-atom columns of the LAMMPS dump (``dump custom`` names, which OVITO and ASE map)
LAMMPS_COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass",
                  "omegax", "omegay", "omegaz")


def lammps_box(frame: Frame) -> tuple[np.ndarray, np.ndarray, str]:
    """The LAMMPS box of a frame: bounds ``[[xlo, xhi], [ylo, yhi], [zlo, zhi]]`` [m] of the
    restricted triclinic cell, its tilts (xy, xz, yz) [m] and the boundary flags.

    Under Lees–Edwards xz = Δx reduced to [-Lx/2, Lx/2); between walls z runs between the plates
    (0 and H when their heights are not known) and is ``ff``.
    """
    Lx, Ly, H = map(float, frame.box.L)
    xz = reduced_offset(frame.box.le_offset, Lx) if frame.box.le_offset else 0.0
    zlo, zhi = (0.0, H) if frame.box.periodic_z or frame.box.walls is None else frame.box.walls
    bounds = np.array([[0.0, Lx], [0.0, Ly], [zlo, zhi]])
    flags = "pp pp pp" if frame.box.periodic_z else "pp pp ff"
    return bounds, np.array([0.0, xz, 0.0]), flags


def write_lammps_dump(path, frame: Frame, index: int, types: ParticleTypes,
                      mode: str = "w") -> Path:
    """Write (``mode="w"``) or append (``mode="a"``) one frame of a LAMMPS text dump.

    Parameters
    ----------
    path : path
    frame : Frame
        Positions, velocities and angular velocities (zeros when None), time, box.
    index : int
        The frame's index in the run, written as ``ITEM: TIMESTEP``.
    types : ParticleTypes
        Diameters, masses and species of the particles.
    mode : "w" | "a"

    Returns
    -------
    Path
    """
    path = Path(path)
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = lammps_box(frame)[0]
    _, (xy, xz, yz), flags = lammps_box(frame)
    r = np.array(frame.positions, dtype=float, copy=True)
    N = len(r)
    if frame.box.periodic_z:
        r = wrap_triclinic(r, frame.box.L, xz)
    else:
        r[:, :2] = np.mod(r[:, :2], frame.box.L[:2])
    v = np.zeros_like(r) if frame.velocities is None else frame.velocities
    w = np.zeros_like(r) if frame.omega is None else frame.omega
    bounds = (f"{xlo + min(0.0, xy, xz, xy + xz):.16g} {xhi + max(0.0, xy, xz, xy + xz):.16g} "
              f"{xy:.16g}\n{ylo + min(0.0, yz):.16g} {yhi + max(0.0, yz):.16g} {xz:.16g}\n"
              f"{zlo:.16g} {zhi:.16g} {yz:.16g}\n")
    header = (f"ITEM: TIME\n{frame.time:.16g}\nITEM: TIMESTEP\n{int(index)}\n"
              f"ITEM: NUMBER OF ATOMS\n{N}\nITEM: BOX BOUNDS xy xz yz {flags}\n{bounds}"
              f"ITEM: ATOMS {' '.join(LAMMPS_COLUMNS)}\n")
    ids = np.arange(1, N + 1)
    rows = [f"{i} {t} {a:.12g} {b:.12g} {c:.12g} {d:.9g} {e:.9g} {f:.9g} {g:.12g} {m:.9g} "
            f"{p:.9g} {q:.9g} {s:.9g}"
            for i, t, (a, b, c), (d, e, f), g, m, (p, q, s)
            in zip(ids, types.typeid + 1, r, v, types.radius, types.mass, w, strict=True)]
    with path.open(mode) as fh:
        fh.write(header)
        fh.write("\n".join(rows) + "\n")
    return path


def export_lammps_dump(run_dir, path=None, frames="all", stride: int = 1) -> Path:
    """Write frames of a run folder to a LAMMPS text dump (default ``DIR/trajectory.dump``).
    ``frames`` and ``stride`` as for :func:`select_frames`.
    """
    with RunFolder(run_dir) as run:
        types = ParticleTypes.of_case(run.case)
        path = Path(path) if path else run.dir / FORMATS["lammps-dump"]
        for n, k in enumerate(_indices(run, frames, stride)):
            frame = run.frame(int(k), ("position", "velocity", "angular_velocity"))
            write_lammps_dump(path, frame, int(k), types, mode="w" if n == 0 else "a")
    return path


def export(run_dir, fmt: str, path=None, frames="all", stride: int = 1) -> Path:
    """Write frames of a run folder in format ``fmt`` (a key of :data:`FORMATS`).

    Raises
    ------
    ConfigError
        An unknown format, a frame selection naming no frame, GSD without the gsd package.
    """
    writers = {"xyz": export_xyz, "gsd": export_gsd, "lammps-dump": export_lammps_dump}
    if fmt not in writers:
        raise ConfigError(f"format = {fmt!r}: expected one of {', '.join(FORMATS)}")
    if fmt == "gsd" and not have_gsd():
        raise ConfigError("format = 'gsd' needs the gsd package (pip install gsd)")
    return writers[fmt](run_dir, path, frames=frames, stride=stride)
