"""Numba kernels only: module-level ``@njit(cache=True)`` functions on flat arrays.

Nothing here validates input or raises Python exceptions for physics problems; kernels report
through status codes and error bits (:mod:`granflow._core.codes`) that :mod:`granflow.simulation`
turns into exceptions with context.
"""
