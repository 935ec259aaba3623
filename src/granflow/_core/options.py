"""The one place where numba compilation options are set.

``fastmath`` stays off: the kernels use ``inf`` as "no event" and rely on IEEE comparisons with it.
``cache=True`` writes compiled code next to the sources so that a second process starts fast.
"""
import numba

JIT_OPTIONS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy", boundscheck=False)


def njit(func):
    """Compile ``func`` with the project's numba options."""
    return numba.njit(**JIT_OPTIONS)(func)
