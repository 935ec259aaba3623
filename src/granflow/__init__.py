"""granflow: event-driven simulation of granular shear flows.

The public entry points: :class:`granflow.config.Case` (``load_case``) describes a run,
:class:`granflow.simulation.Simulation` runs it, :mod:`granflow.analysis` measures it,
:mod:`granflow.theory` predicts it and :mod:`granflow.masstransfer` solves the mass-transfer
problems. ``granflow --help`` lists the commands.

numba keeps the compiled kernels in ``NUMBA_CACHE_DIR`` when the user sets it, else in
``granflow/numba`` under the user's cache folder (``~/.cache/granflow/numba`` on Linux).
"""
from ._cache import set_numba_cache_dir
from ._version import __version__

set_numba_cache_dir()

__all__ = ["__version__"]
