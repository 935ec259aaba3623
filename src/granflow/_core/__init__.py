"""Numba kernels only: module-level ``@njit(cache=True)`` functions on flat arrays.

Nothing here validates input or raises Python exceptions for physics problems; kernels report
through status codes and error bits (:mod:`granflow._core.codes`) that :mod:`granflow.engine`
turns into exceptions with context.

numba's on-disk cache is keyed by each function's own source file only: a kernel whose callee in
another file changed would load stale machine code. So the cache is stamped with a hash of all
kernel sources and cleared when any of them changes, wherever numba keeps it: under
``NUMBA_CACHE_DIR``, which :mod:`granflow._cache` points at the user's cache folder
(``~/.cache/granflow/numba`` on Linux) unless the user set it; where that folder cannot be
written, numba falls back to ``__pycache__`` next to these sources or its own user-wide cache.
"""
import hashlib
from pathlib import Path


def cache_dir() -> Path:
    """The folder in which numba keeps the compiled kernels of this package, found as numba
    finds it (``__pycache__`` next to the sources if numba's own look-up fails).
    """
    here = Path(__file__).parent
    try:
        from numba.core import caching

        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # renamed in numba 0.6x
        for locator_class in impl._locator_classes:
            locator = locator_class.from_function(cache_dir, str(here / "__init__.py"))
            if locator is not None:
                return Path(locator.get_cache_path())
    except Exception:  # another numba layout: the default location
        pass
    return here / "__pycache__"


def _invalidate_stale_cache() -> None:
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for src in sorted(here.glob("*.py")):
        digest.update(src.name.encode())
        digest.update(src.read_bytes())
    stamp_dir = cache_dir()
    stamp = stamp_dir / "granflow-kernels.sha256"
    want = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == want:
            return
        stamp_dir.mkdir(exist_ok=True)
        for pattern in ("*.nbi", "*.nbc"):
            for f in stamp_dir.glob(pattern):
                f.unlink(missing_ok=True)
        stamp.write_text(want)
    except OSError:
        pass  # read-only install: numba falls back to compiling in memory


_invalidate_stale_cache()
