"""A damaged ``run.h5`` found on resume: keep what can be read, set the rest aside.

A run killed without warning (``kill -9``, an out-of-memory kill, a node lost under a batch
scheduler) cannot flush HDF5's metadata cache, and the file it was writing can be left with
chunk indices that point nowhere ("wrong B-tree signature"). The checkpoint beside it is intact:
it is written to a temporary file and renamed into place. So on resume the trajectory is read
back up to the checkpoint's frame and record counts (:func:`damage`); when that fails the file
is moved aside to ``run.h5.damaged`` (never deleted) and a new ``run.h5`` is rebuilt from the
readable prefix of every dataset (:func:`rebuild`), truncated to a common length per element.
The run continues from its checkpoint into the rebuilt file, and ``summary.json`` says what was
lost. HDF5 has no recovery tool for this (``h5clear`` resets only the status flags of files
opened for single-writer/multiple-reader access), hence the copy by hand.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .h5md import FRAME_UNITS

#: the time-dependent elements of a frame (H5MD ``particles/all``): the writer's per-particle
#: ones, the image counts and the box
FRAME_GROUPS = (*FRAME_UNITS, "image", "box/edges")
#: rows read at a time when copying (a frame of 10^4 particles is 240 kB)
BLOCK = 64


def damage(path, n_frames: int, n_records: dict[str, int]) -> str | None:
    """Why ``path`` cannot continue a run that checkpointed after ``n_frames`` frames and
    ``n_records[name]`` rows of each record group; None when every one of them reads back.
    """
    try:
        with h5py.File(path, "r") as f:
            parts = f["particles/all"]
            for name in FRAME_GROUPS:
                if name not in parts:
                    continue
                for key in ("step", "time", "value"):
                    ds = parts[f"{name}/{key}"]
                    if ds.shape[0] < n_frames:
                        return (f"particles/all/{name}/{key} holds {ds.shape[0]} frames, the "
                                f"checkpoint counts {n_frames}")
                    _read_rows(ds, n_frames)
            for name, n in n_records.items():
                if name not in f:
                    return f"the record group /{name} is missing"
                for key, ds in f[name].items():
                    if ds.shape[0] < n:
                        return f"/{name}/{key} holds {ds.shape[0]} rows, the checkpoint counts {n}"
                    _read_rows(ds, n)
    except (OSError, KeyError, RuntimeError, ValueError) as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


def _read_rows(ds: h5py.Dataset, n: int) -> None:
    """Read rows 0..n-1 of ``ds`` block by block (a broken chunk index raises)."""
    for start in range(0, n, BLOCK):
        ds[start:min(n, start + BLOCK)]


def _readable_prefix(ds: h5py.Dataset, n: int) -> tuple[np.ndarray, int]:
    """The first rows of ``ds`` (at most ``n``) that read back, and their count."""
    rows = []
    for start in range(0, n, BLOCK):
        stop = min(n, start + BLOCK)
        try:
            rows.append(ds[start:stop])
            continue
        except (OSError, RuntimeError, ValueError):
            pass
        for k in range(start, stop):  # the block's readable part, row by row
            try:
                rows.append(ds[k:k + 1])
            except (OSError, RuntimeError, ValueError):
                break
        break
    if not rows:
        return np.empty((0,) + ds.shape[1:], ds.dtype), 0
    data = np.concatenate(rows)
    return data, data.shape[0]


def rebuild(path, n_frames: int, n_records: dict[str, int]) -> dict:
    """Move the damaged ``path`` aside and write a new file at ``path`` holding every readable
    group, attribute and dataset of it; frame elements are cut to the frames all of them hold
    (at most ``n_frames``) and each record group to its rows that all its columns hold (at most
    ``n_records[name]``).

    Returns ``{"damaged_file", "frames_kept", "frames_lost", "records_kept", "records_lost",
    "unreadable"}``; ``frames_kept`` is None when not even the file's structure could be read
    (the caller then starts a new file).
    """
    path = Path(path)
    aside = path.with_name(path.name + ".damaged")
    k = 1
    while aside.exists():
        k += 1
        aside = path.with_name(f"{path.name}.damaged{k}")
    path.replace(aside)
    report: dict[str, Any] = {"damaged_file": aside.name, "frames_kept": None, "frames_lost": n_frames,
              "records_kept": {name: 0 for name in n_records}, "records_lost": dict(n_records),
              "unreadable": []}
    try:
        old = h5py.File(aside, "r")
    except OSError as exc:
        report["unreadable"].append(f"the whole file ({exc})")
        return report
    lengths: dict[str, int] = {}
    tmp = path.with_name(path.name + ".rebuilding")
    with old, h5py.File(tmp, "w") as new:
        _copy_attrs(old, new, report)
        _copy_group(old, new, "", n_frames, n_records, lengths, {}, report)
        frames = min(lengths.get("frames", 0), n_frames)
        parts = new.get("particles/all")
        for g in FRAME_GROUPS:
            if parts is not None and g in parts:
                for key in ("step", "time", "value"):
                    if key in parts[g]:
                        parts[f"{g}/{key}"].resize(frames, axis=0)
        for name, n in n_records.items():
            kept = min(lengths.get(name, 0), n)
            if name in new:
                for ds in new[name].values():
                    if ds.shape and ds.maxshape[0] is None:
                        ds.resize(kept, axis=0)
            report["records_kept"][name] = kept
            report["records_lost"][name] = n - kept
    tmp.replace(path)
    report["frames_kept"], report["frames_lost"] = frames, n_frames - frames
    return report


def _is_frame_dataset(name: str) -> bool:
    return any(name == f"particles/all/{g}/{key}" for g in FRAME_GROUPS
               for key in ("step", "time", "value"))


def _copy_group(src: h5py.Group, dst: h5py.Group, prefix: str, n_frames: int,
                n_records: dict[str, int], lengths: dict[str, int], seen: dict,
                report: dict) -> None:
    """Copy the readable part of ``src`` into ``dst`` depth first. An object reached again by
    another hard link (H5MD elements share their ``step`` and ``time``) becomes a hard link to
    its first copy, as in the original.
    """
    for key in src:
        name = f"{prefix}{key}"
        try:
            obj = src[key]
            addr = h5py.h5o.get_info(obj.id).addr  # one object, however many links
            if addr in seen:
                dst[key] = dst.file[seen[addr]]
                continue
            if isinstance(obj, h5py.Group):
                sub = dst.create_group(key)
                seen[addr] = sub.name
                _copy_attrs(obj, sub, report)
                _copy_group(obj, sub, name + "/", n_frames, n_records, lengths, seen, report)
                continue
            top = name.split("/")[0]
            resizable = bool(obj.shape) and obj.maxshape[0] is None
            if not resizable:  # fixed data (ids, species, the case text): copied whole
                ds = dst.create_dataset(key, data=obj[()])
            else:
                limit = n_frames if _is_frame_dataset(name) else n_records.get(top, obj.shape[0])
                data, n = _readable_prefix(obj, min(limit, obj.shape[0]))
                ds = dst.create_dataset(key, data=data, maxshape=(None,) + obj.shape[1:],
                                        chunks=obj.chunks or True)
                group = "frames" if _is_frame_dataset(name) else top
                lengths[group] = min(lengths.get(group, n), n)
            seen[addr] = ds.name
            _copy_attrs(obj, ds, report)
        except (OSError, RuntimeError, ValueError, KeyError) as exc:
            report["unreadable"].append(f"{name} ({exc})")


def _copy_attrs(src, dst, report) -> None:
    for key in src.attrs:
        try:
            dst.attrs[key] = src.attrs[key]
        except (OSError, RuntimeError, ValueError, TypeError) as exc:
            report["unreadable"].append(f"{src.name} attribute {key} ({exc})")
