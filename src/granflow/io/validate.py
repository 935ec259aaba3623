"""Checks on what a run is given before the kernels see it: finite states, sound checkpoints,
and enough memory.

The compiled kernels index arrays without bounds checks and trust every number they are given:
a NaN velocity makes every contact time NaN (no event ever fires, or the clock never moves), a
heap entry out of range reads or writes outside an array (a segfault, or silent corruption).
These checks run once, in Python, where a clear message is cheap:

* :func:`check_state_finite` before building an engine from an initial ``.npz`` or a state
  edited in Python;
* :func:`check_checkpoint` instead of :func:`granflow.io.checkpoint.load` on resume: the same
  result, or :class:`~granflow.errors.StateError` naming what is damaged;
* :func:`check_memory` before allocating a large engine.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, StateError

# --- finite states ------------------------------------------------------------------------------


def first_nonfinite(a: np.ndarray) -> tuple[tuple[int, ...], float] | None:
    """Index and value of the first NaN or ±inf entry of ``a`` (C order), or None."""
    a = np.asarray(a)
    bad = ~np.isfinite(a)
    if not bad.any():
        return None
    flat = int(np.argmax(bad.ravel()))
    idx = tuple(int(k) for k in np.unravel_index(flat, a.shape))
    return idx, float(a.ravel()[flat])


def check_state_finite(r: np.ndarray | None, v: np.ndarray | None,
                       omega: np.ndarray | None, where: str) -> None:
    """Raise :class:`StateError` if a position, velocity or spin is NaN or infinite.

    Parameters
    ----------
    r, v, omega : (N, 3) float or None
        Positions [m], velocities [m/s], angular velocities [1/s] (None: not checked).
    where : str
        Where the state comes from (a file name, "checkpoint.h5", "initial state"), for the
        message.

    Raises
    ------
    StateError
        Naming ``where``, the array, the first bad particle and component, its value, and how
        many entries are bad.
    """
    names = {"r": "position", "v": "velocity", "omega": "angular velocity"}
    for key, a in (("r", r), ("v", v), ("omega", omega)):
        if a is None:
            continue
        a = np.asarray(a, dtype=np.float64)
        found = first_nonfinite(a)
        if found is None:
            continue
        idx, val = found
        count = int(np.count_nonzero(~np.isfinite(a)))
        comp = f", component {'xyz'[idx[1]]}" if len(idx) == 2 and idx[1] < 3 else ""
        raise StateError(
            f"{where}: {names[key]} array '{key}' has {count} non-finite "
            f"entr{'y' if count == 1 else 'ies'}; the first is particle {idx[0]}{comp} = {val!r}."
            f" The kernels cannot move a particle with a non-finite state; fix or regenerate "
            f"the state")


# --- checkpoints --------------------------------------------------------------------------------


def _damaged(path: Path, what: str) -> StateError:
    return StateError(f"checkpoint {path} is damaged: {what}. Resume from an intact copy, or "
                      f"start the run again with --force")


def _need(path: Path, name: str, a: Any, shape: tuple[int | None, ...],
          kinds: str) -> np.ndarray:
    """``a`` as an array of the given shape (None = any length) and dtype kinds ('f', 'i')."""
    if not isinstance(a, np.ndarray):
        raise _damaged(path, f"{name} is not an array ({type(a).__name__})")
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape, strict=True)):
        raise _damaged(path, f"{name} has shape {a.shape}, expected "
                             f"{tuple('any' if s is None else s for s in shape)}")
    if a.dtype.kind not in kinds:
        raise _damaged(path, f"{name} has dtype {a.dtype}, expected "
                             f"{'float' if kinds == 'f' else 'integer'}")
    return a


def _in_range(path: Path, name: str, a: np.ndarray, lo: int, hi: int) -> None:
    """Every entry of integer array ``a`` in [lo, hi)."""
    if a.size == 0:
        return
    bad = (a < lo) | (a >= hi)
    if bad.any():
        k = int(np.argmax(bad.ravel()))
        idx = tuple(int(x) for x in np.unravel_index(k, a.shape))
        raise _damaged(path, f"{name}{list(idx)} = {int(a.ravel()[k])} is outside [{lo}, {hi})")


def _finite(path: Path, name: str, a: np.ndarray, allow_inf: bool = False) -> None:
    bad = np.isnan(a) if allow_inf else ~np.isfinite(a)
    if bad.any():
        k = int(np.argmax(bad.ravel()))
        idx = tuple(int(x) for x in np.unravel_index(k, a.shape))
        raise _damaged(path, f"{name}{list(idx)} = {float(a.ravel()[k])!r} is not "
                             f"{'a number' if allow_inf else 'finite'}")


def _permutation(path: Path, name: str, a: np.ndarray, N: int) -> None:
    _in_range(path, name, a, 0, N)
    if N and np.bincount(a, minlength=N).max() != 1:
        raise _damaged(path, f"{name} is not a permutation of 0..{N - 1} (an entry repeats)")


def _check_calendar(path: Path, cal: Any, N: int, t_now: float) -> None:
    """The calendar (:mod:`granflow._core.queue`): a heap of the near events over lists of
    later ones; every index in range before a kernel walks the lists.
    """
    from .._core import codes, queue

    one = (N,)
    for name, kinds in (("time", "f"), ("kind", "i"), ("pair_time", "f"), ("partner", "i"),
                        ("partner_counter", "i"), ("face", "i"), ("heap", "i"),
                        ("heap_key", "f"), ("heap_pos", "i")):
        _need(path, f"calendar/{name}", getattr(cal, name), one, kinds)
    ring = _need(path, "calendar/ring", cal.ring, (None,), "i")
    filed = _need(path, "calendar/filed", cal.filed, (N, 3), "i")
    tally = _need(path, "calendar/tally", cal.tally, (queue.Q_SIZE,), "i")
    span = _need(path, "calendar/span", cal.span, (queue.S_SIZE,), "f")
    B = ring.shape[0] - 1
    if B < 1:
        raise _damaged(path, f"calendar/ring has {B + 1} entries, at least 2 are needed")
    _in_range(path, "calendar/heap", cal.heap, 0, N)
    _in_range(path, "calendar/heap_pos", cal.heap_pos, 0, N)
    _in_range(path, "calendar/ring", ring, -1, N)
    _in_range(path, "calendar/filed (links)", filed[:, :2], -1, N)
    _in_range(path, "calendar/filed (lists)", filed[:, 2], -1, B + 1)
    _in_range(path, "calendar/partner", cal.partner, -1, N)
    _in_range(path, "calendar/kind", cal.kind, codes.EVENT_NONE, codes.EVENT_PLATE + 1)
    _in_range(path, "calendar/face", cal.face, 0, 8)
    for name in ("time", "pair_time", "heap_key"):
        _finite(path, f"calendar/{name}", getattr(cal, name), allow_inf=True)
    _finite(path, "calendar/span", span, allow_inf=False)
    if not span[queue.S_WIDTH] > 0:
        raise _damaged(path, f"calendar/span: block width {float(span[1])!r} is not > 0")
    n = int(tally[queue.Q_HEAP])
    if not 0 <= n <= N:
        raise _damaged(path, f"calendar/tally: heap size {n} is outside [0, {N}]")
    tol = 1e-9 * max(1.0, abs(t_now))
    early = cal.time < t_now - tol
    if early.any():
        k = int(np.argmax(early))
        raise _damaged(path, f"calendar/time[{k}] = {float(cal.time[k])!r} is before the "
                             f"checkpoint's time {t_now!r}")
    heap = cal.heap[:n]
    in_heap = filed[:, 2] == queue.NEAR
    if int(in_heap.sum()) != n or (n and (np.bincount(heap, minlength=N).max() != 1
                                          or not in_heap[heap].all())):
        raise _damaged(path, "calendar/heap: its first tally[0] entries are not a permutation "
                             "of the particles calendar/filed marks as in the heap")
    if not np.array_equal(cal.heap_pos[heap], np.arange(n)):
        raise _damaged(path, "calendar/heap_pos is not the inverse of calendar/heap")
    if not np.array_equal(cal.heap_key[:n], cal.time[heap]):
        raise _damaged(path, "calendar/heap_key does not match calendar/time")
    if n > 1:
        pos = np.arange(1, n)
        if (cal.heap_key[(pos - 1) // queue.ARITY] > cal.heap_key[pos]).any():
            raise _damaged(path, "calendar/heap is not in heap order")
    code, where = queue.audit(cal)
    if code:
        what = {1: f"a broken link at particle {where}", 2: f"list {where} loops",
                3: "list lengths that do not match calendar/tally",
                4: f"particle {where} filed outside the list of its event's time block"}[code]
        raise _damaged(path, f"calendar lists: {what}")


def check_loaded_state(path: str | os.PathLike[str], tuples: dict[str, Any]) -> None:
    """Validate the state tuples of a checkpoint (as returned by
    :func:`granflow.io.checkpoint.load`): shapes, dtypes, index ranges and finite numbers of
    every array a kernel indexes, so that no garbage reaches compiled code.

    Raises
    ------
    StateError
        ``"checkpoint ... is damaged: <array>[index] = value is outside [lo, hi)"`` and the like.
    """
    from .._core import codes

    path = Path(path)
    p, cal, cells, ctl = (tuples["particles"], tuples["calendar"], tuples["cells"],
                          tuples["control"])
    nb, box = tuples["neighbours"], tuples["box"]
    r = _need(path, "particles/r", p.r, (None, 3), "f")
    N = r.shape[0]
    vec = (N, 3)
    one = (N,)
    for name, shape, kinds in (("v", vec, "f"), ("omega", vec, "f"), ("t_last", one, "f"),
                               ("inv_mass", one, "f"), ("counter", one, "i"),
                               ("t_coll", one, "f"), ("cell", one, "i")):
        _need(path, f"particles/{name}", getattr(p, name), shape, kinds)
    try:
        check_state_finite(p.r, p.v, p.omega, f"checkpoint {path}")
    except StateError as err:
        raise _damaged(path, str(err).split(": ", 1)[1].split(". The kernels")[0]) from None
    _finite(path, "particles/t_last", p.t_last)
    _finite(path, "particles/inv_mass", p.inv_mass)
    if (p.inv_mass < 0).any():
        raise _damaged(path, "particles/inv_mass has negative entries")
    _finite(path, "particles/t_coll", p.t_coll, allow_inf=True)
    radius = np.asarray(getattr(p, "radius", ()))
    if radius.size:  # a mixture's radii
        _need(path, "particles/radius", radius, one, "f")
        _finite(path, "particles/radius", radius)
        if (radius <= 0).any():
            raise _damaged(path, "particles/radius has entries ≤ 0")

    # control: the clock everything else is checked against
    ints = _need(path, "control/ints", ctl.ints, (None,), "i")
    floats = _need(path, "control/floats", ctl.floats, (None,), "f")
    if ints.shape[0] < codes.C_SIZE or floats.shape[0] < codes.F_SIZE:
        raise _damaged(path, f"control arrays too short ({ints.shape[0]}, {floats.shape[0]})")
    _finite(path, "control/floats", floats[:codes.F_SIZE])
    t_now = float(floats[codes.F_TIME])
    _need(path, "control/stencil_cell", ctl.stencil_cell, (None,), "i")
    _need(path, "control/stencil_shift", ctl.stencil_shift, (ctl.stencil_cell.shape[0], 4), "f")
    if ints[codes.C_ERROR] != 0:
        raise _damaged(path, f"it was written with kernel error bits {int(ints[codes.C_ERROR])} "
                             f"set")

    # cells
    n = _need(path, "cells/n", cells.n, (3,), "i")
    if (n < 1).any() or float(np.prod(n.astype(float))) > 1e10:
        raise _damaged(path, f"cells/n = {n.tolist()} is not a grid")
    n_cells = int(np.prod(n))
    _need(path, "cells/width", cells.width, (3,), "f")
    _finite(path, "cells/width", cells.width)
    head = _need(path, "cells/head", cells.head, (n_cells,), "i")
    _need(path, "cells/coords", cells.coords, (n_cells, 3), "i")
    _in_range(path, "cells/head", head, -1, N)
    for name in ("next", "prev"):
        _in_range(path, f"cells/{name}",
                  _need(path, f"cells/{name}", getattr(cells, name), one, "i"), -1, N)
    _in_range(path, "particles/cell", p.cell, 0, n_cells)
    if cells.layer_u is not None:
        _need(path, "cells/layer_u", cells.layer_u, (int(n[2]),), "f")
        _need(path, "cells/layer_edge", cells.layer_edge, (int(n[2]),), "i")

    # calendar: the heap and the lists are read by index on every event
    _check_calendar(path, cal, N, t_now)
    pair = (cal.kind == codes.EVENT_PAIR) & np.isfinite(cal.time)
    if (cal.partner[pair] < 0).any():
        k = int(np.flatnonzero(pair & (cal.partner < 0))[0])
        raise _damaged(path, f"calendar/partner[{k}] = -1 for a pair event")
    plate = (cal.kind == codes.EVENT_PLATE) & np.isfinite(cal.time)
    _in_range(path, "calendar/face (plate events)", cal.face[plate], 0, 2)

    # box
    L = _need(path, "box/L", box.L, (3,), "f")
    _finite(path, "box/L", L)
    if (L <= 0).any():
        raise _damaged(path, f"box/L = {L.tolist()} is not a box")
    wf = _need(path, "box/wall_first", box.wall_first, (3,), "i")
    _in_range(path, "box/wall_first", wf, 0, N + 1)
    if box.walls and not (wf[0] <= wf[1] <= wf[2]):
        raise _damaged(path, f"box/wall_first = {wf.tolist()} is not ordered")
    _need(path, "box/wall", box.wall, (2, 5), "f")
    _finite(path, "box/wall", box.wall)
    _need(path, "box/load", box.load, (3,), "f")
    _finite(path, "box/load", box.load)
    for name in ("shear_rate", "gravity"):
        if not np.isfinite(float(getattr(box, name))):
            raise _damaged(path, f"box/{name} = {getattr(box, name)!r} is not finite")

    # neighbour lists
    if int(nb.enabled):
        _need(path, "neighbours/centre", nb.centre, vec, "f")
        _finite(path, "neighbours/centre", nb.centre)
        lst = _need(path, "neighbours/list", nb.list, (N, None), "i")
        count = _need(path, "neighbours/count", nb.count, one, "i")
        _in_range(path, "neighbours/list", lst, -1, N)
        _in_range(path, "neighbours/count", count, 0, lst.shape[1] + 1)

    ids = _need(path, "ids", np.asarray(tuples["ids"]), one, "i")
    _permutation(path, "ids", ids, N)


def _check_layout(path: Path) -> None:
    """Every group, dataset and attribute :func:`granflow.io.checkpoint.load` reads is present
    (so that a missing one is named as such, not as h5py's KeyError about an attribute).
    """
    import h5py

    from . import checkpoint as ckpt

    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise _damaged(path, f"not a readable HDF5 file ({err})") from err
    try:
        with f:
            groups: dict[str, Any] = ckpt.GROUPS  # NamedTuple classes
            for name, cls in groups.items():
                if name not in f or not isinstance(f[name], h5py.Group):
                    raise _damaged(path, f"the group /{name} is missing")
                g = f[name]
                for key in cls._fields:
                    if key not in g and key not in g.attrs and key not in cls._field_defaults:
                        raise _damaged(path, f"{name}/{key} is missing")
            if "ids" not in f:
                raise _damaged(path, "the dataset /ids is missing")
            if "meta" not in f.attrs:
                raise _damaged(path, "the attribute meta (run bookkeeping) is missing")
    except (OSError, KeyError, RuntimeError) as err:  # damage inside the file's structure
        raise _damaged(path, f"{type(err).__name__}: {err}") from err


def check_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Load a checkpoint and check it thoroughly; the same result as
    :func:`granflow.io.checkpoint.load`, ``(state tuples, meta)``.

    Raises
    ------
    StateError
        ``"checkpoint <path> is damaged: ..."`` for a missing or truncated file, a file that is
        not HDF5, a missing group, dataset or attribute, unreadable metadata, or any array a
        kernel would index out of range (see :func:`check_loaded_state`) — never an
        ``OSError`` or ``KeyError`` traceback.
    """
    from . import checkpoint as ckpt

    path = Path(path)
    if not path.exists():
        raise StateError(f"checkpoint {path} does not exist")
    _check_layout(path)
    try:
        tuples, meta = ckpt.load(path)
    except StateError:
        raise
    except (OSError, KeyError, ValueError, TypeError, AttributeError, IndexError) as err:
        # h5py raises OSError for a truncated or non-HDF5 file and KeyError for a missing
        # object; a NamedTuple missing a field raises TypeError; bad JSON raises ValueError
        raise _damaged(path, f"{type(err).__name__}: {err}") from err
    if not isinstance(meta, dict):
        raise _damaged(path, f"its metadata is a {type(meta).__name__}, not a table")
    check_loaded_state(path, tuples)
    return tuples, meta


# --- memory -------------------------------------------------------------------------------------

#: bytes per slot of the engine's arrays (granflow.state): Particles.hot (8 float64) + omega (3)
#: + counter, t_coll, cell (1 each); Calendar: nine (N,) arrays and ``filed`` (N, 3); Cells.next,
#: prev; ids (the calendar's ring of N / 32 lists comes on top, in estimate_memory_bytes)
BYTES_PER_SLOT = 8 * (8 + 3 + 3) + 8 * (9 + 3) + 8 * 2 + 8
#: bytes per cell: Cells.head (int64) + coords (3 int32)
BYTES_PER_CELL = 8 + 3 * 4
#: bytes per event-buffer record: time, i, j, kind, e, vn, dE + impulse, normal, position (3 each)
BYTES_PER_RECORD = 8 * (7 + 9)


def estimate_memory_bytes(N: int, n_walls: int = 0, buffer_size: int = 65536,
                          neighbour_lists: bool = False, n_cells: int | None = None,
                          list_capacity: int = 64) -> int:
    """Bytes the engine's arrays take (:mod:`granflow.state`), from their sizes.

    Parameters
    ----------
    N : int
        Mobile particles.
    n_walls : int
        Wall hemispheres (they are slots too).
    buffer_size : int
        Event-buffer capacity (records).
    neighbour_lists : bool
        Neighbour lists are allocated (centre (N, 3), list (N, M) int32, count).
    n_cells : int, optional
        Cells of the grid; default the most :func:`granflow.box.make_cells` makes, 4 per slot
        (a dense packing has about one).
    list_capacity : int
        M, room per neighbour list (:func:`granflow.engine.list_capacity`; ≈ 20–30 for a skin
        of a few tenths of σ at moderate density).

    Returns
    -------
    int
        Bytes; the interpreter, numba's compiled code and the copies made while sampling come on
        top (see :func:`check_memory`).
    """
    slots = int(N) + int(n_walls)
    cells = max(27, 4 * slots) if n_cells is None else int(n_cells)
    from .._core.queue import ring_size

    total = (slots * BYTES_PER_SLOT + cells * BYTES_PER_CELL + int(buffer_size) * BYTES_PER_RECORD
             + 8 * (ring_size(slots) + 1))
    if neighbour_lists:
        total += slots * (8 * 3 + 8 + 4 * int(list_capacity))
    return total


def available_memory_bytes() -> int | None:
    """Memory this process can still use [bytes]: the least of MemAvailable (/proc/meminfo),
    the free physical pages (``os.sysconf``), and a cgroup v2 / v1 limit minus its usage.
    None if nothing can be read.
    """
    found: list[int] = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    if not found:
        try:
            found.append(int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE")))
        except (OSError, ValueError, AttributeError):
            pass
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            limit = Path(limit_file).read_text().strip()
            usage = Path(usage_file).read_text().strip()
        except OSError:
            continue
        if limit.isdigit() and usage.isdigit() and int(limit) < 1 << 60:
            found.append(max(0, int(limit) - int(usage)))
        break
    return min(found) if found else None


def _gib(b: float) -> str:
    return f"{b / 2**30:.2f} GiB"


def check_memory(N: int, n_walls: int = 0, buffer_size: int = 65536,
                 neighbour_lists: bool = False, n_cells: int | None = None,
                 list_capacity: int = 64, limit: int | None = None,
                 overhead: float = 1.5, baseline: int = 300 * 2**20) -> int:
    """Raise :class:`ConfigError` if a run of this size will not fit in memory.

    The need is ``overhead`` × :func:`estimate_memory_bytes` (sampling copies positions,
    velocities and spins; analyses hold a frame) plus ``baseline`` bytes (interpreter, numpy,
    numba's compiled kernels).

    Parameters
    ----------
    limit : int, optional
        Bytes available; default :func:`available_memory_bytes` (no check if unknown).

    Returns
    -------
    int
        The bytes needed.
    """
    need = int(overhead * estimate_memory_bytes(N, n_walls, buffer_size, neighbour_lists,
                                                n_cells, list_capacity)) + int(baseline)
    have = available_memory_bytes() if limit is None else int(limit)
    if have is not None and need > have:
        raise ConfigError(
            f"particles.N = {N} (+ {n_walls} wall spheres) needs about {_gib(need)} of memory "
            f"({need} bytes) but only {_gib(have)} ({have} bytes) is available; use fewer "
            f"particles or a machine with more memory")
    return need


# --- output size --------------------------------------------------------------------------------

#: bytes of one trajectory frame per particle: position, velocity and angular velocity (3
#: float64 each) and the image counts (3 int32), see granflow.io.h5md
FRAME_BYTES_PER_PARTICLE = 3 * 3 * 8 + 3 * 4
#: bytes of one sample of one observable series: step, time, value (kept in memory as Python
#: floats during the run, ~3 × 32 bytes, and written as 3 × 8 bytes)
SAMPLE_BYTES_PER_SERIES = 3 * 32
#: at most this many samples per run: each one streams every particle (O(N) work) and is kept
#: in memory until the run ends
MAX_SAMPLES = 10_000_000


def check_output_plan(folder: str | os.PathLike[str] | None, N: int, t_start: float,
                      t_end: float, sample_interval: float, frame_interval: float,
                      n_series: int = 8, max_samples: int = MAX_SAMPLES,
                      disk_free: int | None = None) -> dict[str, int]:
    """Raise :class:`ConfigError` if the sampling plan cannot finish or will not fit on disk.

    Three ways a valid-looking interval ruins a run: an interval below the float resolution of
    the clock (t + Δt == t: the run samples the same instant forever), too many samples (each
    is O(N) work and is kept in memory), and frames that fill the disk.

    Parameters
    ----------
    folder : path-like or None
        Run folder (its file system's free space is checked); None: no disk check.
    N : int
        Particles in a frame.
    t_start, t_end : float
        Simulated time at which sampling starts and the run ends [s].
    sample_interval, frame_interval : float
        Seconds of simulated time between samples and between trajectory frames.
    n_series : int
        Observable series per sample.
    max_samples : int
        Refuse plans with more samples than this.
    disk_free : int, optional
        Bytes free for the run folder (default: ``shutil.disk_usage``).

    Returns
    -------
    dict
        ``samples``, ``frames``, ``bytes`` (estimated size of run.h5).
    """
    import shutil

    for name, dt in (("sample_interval", sample_interval), ("frame_interval", frame_interval)):
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError(f"[run] {name} = {dt!r}: must be a finite time > 0 [s]")
        # the clock advances by dt only if dt is well above the spacing of floats near t_end;
        # frames are written at samples, so only the sampling interval can stall the clock
        resolution = 1e-9 * max(abs(t_end), abs(t_start))
        if name == "sample_interval" and dt <= resolution:
            raise ConfigError(
                f"[run] {name} = {dt!r} s is below the resolution of the clock near t = "
                f"{t_end!r} s (needs > {resolution:.3g} s, 1e-9 of the run's end time): the run "
                f"would sample the same instant forever")
    span = max(0.0, float(t_end) - float(t_start))
    samples = int(span / sample_interval) + 1
    frames = int(span / max(frame_interval, sample_interval)) + 1
    if samples > max_samples:
        raise ConfigError(
            f"[run] sample_interval = {sample_interval!r} s gives {samples} samples over "
            f"{span:.6g} s (at most {max_samples}); choose a longer interval")
    need = frames * N * FRAME_BYTES_PER_PARTICLE + samples * n_series * 3 * 8
    if folder is not None:
        if disk_free is None:
            probe = Path(folder)
            while not probe.exists() and probe != probe.parent:
                probe = probe.parent
            usage = shutil.disk_usage(probe)
            # a file in the way, or a pseudo file system (/proc, /sys: no blocks at all) is
            # not a disk that is too small: the folder check names it (it said "0 bytes free,
            # choose a longer frame_interval" for --out /proc/x)
            if probe.is_dir() and usage.total > 0:
                disk_free = usage.free
        if disk_free is not None and need > disk_free:
            raise ConfigError(
                f"[run] frame_interval = {frame_interval!r} s writes {frames} frames of {N} "
                f"particles, about {_gib(need)} ({need} bytes), but only {_gib(disk_free)} "
                f"({disk_free} bytes) is free for {folder}; choose a longer frame_interval")
    return {"samples": samples, "frames": frames, "bytes": int(need)}
