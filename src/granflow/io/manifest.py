"""Which files of a run folder belong to which run: ``manifest.json``, ``--force``, safe HDF5 files.

A run folder holds one run. ``manifest.json`` names it (a uuid, the case's ``config_id``, the
creation time) and lists every file the run wrote with its purpose. With it:

* ``granflow run --force`` moves the previous run aside with :func:`move_aside` into
  ``previous-<timestamp>/`` (the files the manifest lists plus the known run outputs, so that a
  run from before manifests existed is moved too), so old ``summary.json``, ``report.html`` or
  figures never sit beside a new run;
* ``granflow run`` can refuse a folder holding a user's own files (:func:`foreign_files`);
* :func:`atomic_h5_create` writes a new HDF5 file under a temporary name and renames it into
  place only if no other run's file took the name meanwhile, so it can never truncate a file
  another process is writing (h5py mode ``"w"`` does, wherever HDF5 file locking is off).

Wiring into a run (in this order, inside :class:`granflow.io.run_lock.RunFolderLock`)::

    with RunFolderLock(out, "run"):
        if existing run outputs or foreign_files(out):   # refuse unless --force
            ...
        manifest = RunManifest.new(out, case.config_id())
        clear_previous_run(out, manifest)      # --force: old run -> previous-<ts>/, then save
        (out / "case.toml").write_text(...); manifest.add("case.toml", "resolved case")
        H5MDWriter(out / "run.h5", ..., mode="x", run_id=manifest.run_id)
        manifest.add("run.h5", "trajectory"); manifest.save()
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import shutil
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py

from ..errors import StateError
from .run_lock import LOCK_NAME

#: the manifest's file name inside a run folder
MANIFEST_NAME = "manifest.json"
#: files and folders a granflow run, analysis or report writes into its folder, also when no
#: manifest lists them (runs from before manifests)
KNOWN_OUTPUTS = ("case.toml", "run.h5", "checkpoint.h5", "checkpoint.tmp", "summary.json",
                 "report.html", "analysis.json", "diffusion.json", "figures",
                 "collision_profiles.json", "pair_collisions.json", "diffusion_curves.npz",
                 "trajectory.xyz",
                 "trajectory.gsd", MANIFEST_NAME)
#: prefix of the folders previous runs are moved into
PREVIOUS_PREFIX = "previous-"
#: attribute of an HDF5 file's root group naming the run that wrote it
H5_RUN_ID_ATTR = "granflow_run_id"


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).astimezone().isoformat(timespec="seconds")


@dataclass
class RunManifest:
    """The record of one run in its folder.

    Attributes
    ----------
    folder : Path
        The run folder (not stored in the file: a folder may be moved or copied).
    run_id : str
        uuid4 hex of the run; also written into its HDF5 files (:data:`H5_RUN_ID_ATTR`).
    config_id : str
        :meth:`granflow.config.Case.config_id` of the resolved case.
    created : str
        ISO 8601 time the run started.
    files : dict of str to str
        Path relative to the folder (``/`` separated) → purpose ("trajectory", "checkpoint",
        "summary", ...).
    """

    folder: Path
    run_id: str
    config_id: str
    created: str
    files: dict[str, str] = field(default_factory=dict)

    @classmethod
    def new(cls, folder: str | os.PathLike[str], config_id: str) -> RunManifest:
        """A manifest for a new run (nothing saved yet)."""
        return cls(Path(folder), uuid.uuid4().hex, str(config_id), _now())

    @property
    def path(self) -> Path:
        """``manifest.json`` in the run folder."""
        return self.folder / MANIFEST_NAME

    def add(self, file: str | os.PathLike[str], purpose: str = "") -> None:
        """List ``file`` (absolute, or relative to the folder) as written by this run."""
        p = Path(file)
        rel = p.relative_to(self.folder) if p.is_absolute() else p
        if rel.parts and rel.parts[0] == "..":
            raise ValueError(f"{file} is outside the run folder {self.folder}")
        self.files[rel.as_posix()] = str(purpose)

    def to_dict(self) -> dict[str, Any]:
        """The manifest as JSON: format, run and config ids, creation time, files → purpose."""
        return {"format": 1, "run_id": self.run_id, "config_id": self.config_id,
                "created": self.created, "files": dict(self.files)}

    def save(self) -> None:
        """Write ``manifest.json`` atomically (temporary file, then rename)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        tmp = self.folder / f"{MANIFEST_NAME}.tmp-{os.getpid()}"
        tmp.write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")
        os.replace(tmp, self.path)

    @classmethod
    def load(cls, folder: str | os.PathLike[str]) -> RunManifest | None:
        """The folder's manifest, or None if it has none.

        Raises
        ------
        StateError
            If ``manifest.json`` exists but is not a manifest.
        """
        folder = Path(folder)
        path = folder / MANIFEST_NAME
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None
        try:
            d = json.loads(text)
            files = d["files"]
            if not isinstance(files, dict):
                raise TypeError("files is not a table")
            return cls(folder, str(d["run_id"]), str(d["config_id"]), str(d["created"]),
                       {str(k): str(v) for k, v in files.items()})
        except (ValueError, KeyError, TypeError) as err:
            raise StateError(f"{path} is damaged: {err!r}; move it away to treat the folder "
                             f"as holding no run") from err


def _is_temporary(name: str) -> bool:
    """Names of the half-written files granflow leaves behind if killed while writing."""
    return ".tmp-" in name or name.endswith(".tmp")


def run_outputs(folder: str | os.PathLike[str]) -> list[str]:
    """Names (relative, ``/`` separated) present in ``folder`` that a granflow run wrote: the
    known outputs, the files the manifest lists, and temporary files; sorted.
    """
    folder = Path(folder)
    manifest = RunManifest.load(folder)
    names = set(KNOWN_OUTPUTS) | (set(manifest.files) if manifest else set())
    found = {n for n in names if (folder / n).exists()}
    if folder.is_dir():
        found |= {p.name for p in folder.iterdir() if _is_temporary(p.name)}
    return sorted(found)


def foreign_files(folder: str | os.PathLike[str]) -> list[str]:
    """Top-level entries of ``folder`` that no granflow run wrote (a user's own files), sorted.

    Run outputs (:func:`run_outputs`), the lock file and ``previous-*`` folders are not
    foreign. A folder that does not exist has none.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    manifest = RunManifest.load(folder)
    ours = set(KNOWN_OUTPUTS) | {LOCK_NAME}
    if manifest:
        ours |= {Path(n).parts[0] for n in manifest.files if Path(n).parts}
    return sorted(p.name for p in folder.iterdir()
                  if p.name not in ours and not p.name.startswith(PREVIOUS_PREFIX)
                  and not _is_temporary(p.name))


def move_aside(folder: str | os.PathLike[str]) -> Path | None:
    """Move the previous run's files into ``folder/previous-<timestamp>/`` (``--force``).

    Moved: the files the manifest lists and the known run outputs (:data:`KNOWN_OUTPUTS`),
    with their relative paths, and temporary files. A user's own files stay where they are.
    Nothing is deleted.

    Returns
    -------
    Path or None
        The folder the previous run is now in, or None if there was nothing to move.
    """
    folder = Path(folder)
    names = run_outputs(folder) if folder.is_dir() else []
    if not names:
        return None
    stamp = _dt.datetime.now().strftime("%Y%m%dT%H%M%S")
    dest = folder / f"{PREVIOUS_PREFIX}{stamp}"
    k = 0
    while True:  # two --force runs within a second: previous-<ts>-1, -2, ...
        try:
            dest.mkdir()
            break
        except FileExistsError:
            k += 1
            dest = folder / f"{PREVIOUS_PREFIX}{stamp}-{k}"
    # shallow entries first: figures/ moves as one, and the manifest's figures/x.png after it
    # is then found gone
    for name in sorted(names, key=lambda n: len(Path(n).parts)):
        src = folder / name
        if not src.exists() and not src.is_symlink():
            continue
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(src), str(target))
    return dest


def clear_previous_run(folder: str | os.PathLike[str], manifest: RunManifest) -> Path | None:
    """Start ``manifest``'s run in ``folder``: move any previous run aside (:func:`move_aside`),
    then save the new manifest, so that old and new files are never mixed.

    Returns the ``previous-<timestamp>`` folder, or None if the folder held no run.
    """
    moved = move_aside(folder)
    manifest.folder = Path(folder)
    manifest.add(MANIFEST_NAME, "manifest")
    manifest.save()
    return moved


def h5_run_id(path: str | os.PathLike[str]) -> str | None:
    """The run id written into an HDF5 file's root attributes, or None (absent or unreadable)."""
    try:
        with h5py.File(path, "r") as f:
            val = f.attrs.get(H5_RUN_ID_ATTR)
    except OSError:
        return None
    if val is None:
        return None
    return val.decode() if isinstance(val, bytes) else str(val)


@contextlib.contextmanager
def atomic_h5_create(path: str | os.PathLike[str],
                     run_id: str | None = None) -> Iterator[h5py.File]:
    """Create an HDF5 file without ever truncating an existing one.

    The file is written as ``<path>.tmp-<pid>`` (h5py mode ``"x"``: fails if even that exists)
    and, when the block ends without an exception, moved onto ``path``: by a hard link when
    ``path`` does not exist (the link fails rather than replaces if another process created
    ``path`` meanwhile), or by rename when ``path`` is ours (its root attribute
    :data:`H5_RUN_ID_ATTR` equals ``run_id``). On an exception the temporary file is removed
    and ``path`` is untouched.

    Parameters
    ----------
    path : path-like
    run_id : str, optional
        Written into the new file's root attributes; a file at ``path`` carrying the same id may
        be replaced.

    Raises
    ------
    StateError
        If ``path`` exists and belongs to another run (or to none).
    """
    path = Path(path)
    tmp = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    f = h5py.File(tmp, "x")
    try:
        if run_id is not None:
            f.attrs[H5_RUN_ID_ATTR] = run_id
        yield f
        f.close()
        try:
            os.link(tmp, path)
        except FileExistsError:
            if run_id is None or h5_run_id(path) != run_id:
                raise StateError(
                    f"refusing to replace {path}: it exists and was not written by this run "
                    f"(run id {h5_run_id(path)!r}, ours {run_id!r}); the new file is left "
                    f"unwritten") from None
            os.replace(tmp, path)
        except OSError:
            # hard links unsupported (some network or FAT file systems): check, then rename
            if path.exists() and (run_id is None or h5_run_id(path) != run_id):
                raise StateError(f"refusing to replace {path}: it exists and was not "
                                 f"written by this run") from None
            os.replace(tmp, path)
    finally:
        if f.id.valid:
            f.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
