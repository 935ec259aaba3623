"""Where numba keeps granflow's compiled kernels: a user cache folder, not the installed sources.

Imported by ``granflow/__init__.py`` before any module that imports numba. Unless the user has
set ``NUMBA_CACHE_DIR``, it is set to ``granflow/numba`` in the platform's user cache folder
(``$XDG_CACHE_HOME`` or ``~/.cache`` on Linux, ``~/Library/Caches`` on macOS, ``%LOCALAPPDATA%``
on Windows), so that an installed wheel never writes into ``site-packages`` and a read-only
installation still caches. numba mirrors each source file's absolute folder below that
directory, so two checkouts or environments do not share entries. The variable is set for the
whole process (and the processes it starts), so other numba code in it caches there too.
"""
import os
import sys
from pathlib import Path
from typing import Any


def user_cache_dir() -> Path:
    """``granflow/numba`` in the platform's user cache folder."""
    home = Path.home()
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = home / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache")
    return base / "granflow" / "numba"


def set_numba_cache_dir() -> None:
    """Point ``NUMBA_CACHE_DIR`` at :func:`user_cache_dir` unless the user has set it."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        where = str(user_cache_dir())
    except RuntimeError:  # no home folder: numba's own default
        return
    os.environ["NUMBA_CACHE_DIR"] = where
    config: Any = sys.modules.get("numba.core.config")
    if config is not None and not getattr(config, "CACHE_DIR", ""):
        config.CACHE_DIR = where  # numba was imported first and read the environment already
