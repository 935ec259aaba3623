"""Numba kernels only: module-level ``@njit(cache=True)`` functions on flat arrays.

Nothing here validates input or raises Python exceptions for physics problems; kernels report
through status codes and error bits (:mod:`granflow._core.codes`) that :mod:`granflow.engine`
turns into exceptions with context.

numba's on-disk cache is keyed by each function's own source file only: a kernel whose callee in
another file changed would load stale machine code. So the cache is stamped with a hash of all
kernel sources and cleared when any of them changes.
"""
import hashlib
from pathlib import Path


def _invalidate_stale_cache() -> None:
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for src in sorted(here.glob("*.py")):
        digest.update(src.name.encode())
        digest.update(src.read_bytes())
    stamp_dir = here / "__pycache__"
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
