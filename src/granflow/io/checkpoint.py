"""Checkpoints: every array of the engine state plus the run's bookkeeping, in one HDF5 file.

A checkpoint is written to a temporary file and renamed into place, so an interruption while
writing leaves the previous checkpoint intact. Restoring gives back the exact arrays, so a resumed
run executes the same events bit for bit.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..box import slab_layout
from ..state import (
    Box,
    Calendar,
    Cells,
    Control,
    MixedParticles,
    Neighbours,
    Particles,
    SlidingCells,
    WalledNeighbours,
    calendar_ring,
    new_particles,
)

GROUPS = {"particles": Particles, "calendar": Calendar, "cells": Cells, "control": Control,
          "neighbours": Neighbours, "box": Box}


def save(path, engine, meta: dict, arrays: dict[str, np.ndarray] | None = None) -> None:
    """Write every state array of ``engine`` and the run's ``meta`` (JSON) to ``path``,
    through a temporary file renamed into place (an interrupted write keeps the old one).
    ``arrays``: more arrays of the run's bookkeeping (group ``/arrays``; e.g. the image
    tracker's, too large for the JSON attribute), given back by :func:`load` as
    ``meta["arrays"]``.
    """
    path = Path(path)
    tmp = path.with_suffix(".tmp")
    with h5py.File(tmp, "w") as f:
        for name, tup in (("particles", engine.p), ("calendar", engine.cal),
                          ("cells", engine.cells), ("control", engine.ctl),
                          ("neighbours", engine.nb), ("box", engine.box)):
            g = f.create_group(name)
            for key, val in tup._asdict().items():
                if isinstance(val, np.ndarray):
                    g.create_dataset(key, data=val)
                else:
                    g.attrs[key] = val
        f.create_dataset("ids", data=engine.ids)
        extra = f.create_group("arrays")
        for key, val in (arrays or {}).items():
            extra.create_dataset(key, data=val)
        f.attrs["meta"] = json.dumps(_arrays_to_datasets(meta, f.create_group("meta_arrays")))
    os.replace(tmp, path)


#: the JSON stand-in for an array kept as a dataset of the checkpoint's ``meta_arrays`` group
ARRAY_REF = "__dataset__"


def _arrays_to_datasets(obj, group: h5py.Group, path: str = ""):
    """``obj`` with every numpy array replaced by ``{ARRAY_REF: name}`` and written to ``group``
    as a dataset of that name: an observer's record (the positions an MSD keeps, say) is
    megabytes, which JSON would write as text slowly and restore only approximately.
    """
    if isinstance(obj, np.ndarray):
        name = path.strip("/").replace("/", ".") or "root"
        group.create_dataset(name, data=obj)
        return {ARRAY_REF: name}
    if isinstance(obj, dict):
        return {k: _arrays_to_datasets(v, group, f"{path}/{k}") for k, v in obj.items()}
    return obj


def _with_ring(cal: Calendar, t: float) -> Calendar:
    """A calendar written before the ring of time blocks (no ``filed``, ``ring``, ``tally``,
    ``span``) gets them, every event filed from its time (``queue.build``); events at exactly
    the same time may then come in another order than the run that wrote it would have taken.
    Left as it is when its arrays do not have one length (``io.validate`` reports that).
    """
    if cal.tally is not None:
        return cal
    N = len(cal.time)
    arrays = (cal.time, cal.heap, cal.heap_key, cal.heap_pos)
    if any(a.ndim != 1 or len(a) != N for a in arrays) or cal.time.dtype.kind != "f":
        return cal
    from .._core import queue

    cal = cal._replace(**calendar_ring(N))
    queue.build(cal, t)
    return cal


def _datasets_to_arrays(obj, group: h5py.Group | None):
    """The inverse of :func:`_arrays_to_datasets`."""
    if isinstance(obj, dict):
        if set(obj) == {ARRAY_REF} and group is not None:
            return np.array(group[obj[ARRAY_REF]])
        return {k: _datasets_to_arrays(v, group) for k, v in obj.items()}
    return obj


def load(path):
    """Return (dict of state tuples, meta dict); ``meta["arrays"]`` holds the arrays given to
    :func:`save` ({} for checkpoints written without).
    """
    with h5py.File(path, "r") as f:
        tuples = {}
        cls: Any
        for name, cls in GROUPS.items():
            g = f[name]
            if name == "particles" and "radius" in g:
                cls = MixedParticles  # a mixture's radii
            defaults = cls._field_defaults  # fields added since (Cells.slabs: 1 before)
            tuples[name] = cls(**{key: (np.array(g[key]) if key in g else g.attrs[key].item())
                                  for key in cls._fields
                                  if key in g or key in g.attrs or key not in defaults})
        cells = tuples["cells"]
        if cells.layer_u is None:  # written before sliding slabs: a grid at rest
            cells = cells._replace(**slab_layout(int(cells.n[2]), 1, 0.0, 1.0))
        kind = SlidingCells if cells.slabs > 1 else Cells
        tuples["cells"] = kind(**cells._asdict())
        nb_kind = WalledNeighbours if tuples["box"].walls else Neighbours
        tuples["neighbours"] = nb_kind(**tuples["neighbours"]._asdict())
        # counters added since the checkpoint was written start at zero
        from .._core import codes

        ints = tuples["control"].ints
        if len(ints) < codes.C_SIZE:
            tuples["control"] = tuples["control"]._replace(
                ints=np.r_[ints, np.zeros(codes.C_SIZE - len(ints), np.int64)])
        floats = tuples["control"].floats
        if len(floats) < codes.F_SIZE:
            tuples["control"] = tuples["control"]._replace(
                floats=np.r_[floats, np.zeros(codes.F_SIZE - len(floats))])
        t_now = float(tuples["control"].floats[codes.F_TIME])
        tuples["calendar"] = _with_ring(tuples["calendar"], t_now)
        # rebuild the packed per-particle record (see state.new_particles)
        tuples["particles"] = new_particles(**tuples["particles"]._asdict())
        tuples["ids"] = np.array(f["ids"])
        meta = _datasets_to_arrays(json.loads(f.attrs["meta"]), f.get("meta_arrays"))
        meta["arrays"] = {key: np.array(ds) for key, ds in f.get("arrays", {}).items()}
    return tuples, meta
