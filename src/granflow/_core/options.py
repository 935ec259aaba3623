"""The one place where numba compilation options are set.

``fastmath`` stays off: the kernels use ``inf`` as "no event" and rely on IEEE comparisons with it.
``cache=True`` writes compiled code next to the sources so that a second process starts fast.
numba keys that cache on each kernel's own source file, not on this one: after changing an
option here, delete the ``__pycache__`` folders of ``granflow/_core`` (an installed release
is rebuilt anyway, its files being new).

No reference counting: numba increments and decrements an array's reference count (atomically)
whenever it is taken out of a tuple or passed to a call; with the state passed as NamedTuples of
~30 arrays, perf showed 44 % of the event loop's time in ``NRT_incref``/``NRT_decref``. The
kernels therefore run with ``_nrt=False`` and allocate nothing; the arrays belong to Python.
"""
import numba

JIT_OPTIONS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy", boundscheck=False,
                   forceinline=False)


def njit(func=None, *, allocates: bool = False, hot: bool = False):
    """Compile ``func`` with the project's numba options.

    Kernels run without numba's reference counting (``_nrt=False``): they only index arrays
    they are given. A kernel that allocates arrays must say ``allocates=True`` and must not be
    called from the event loop.

    ``hot=True`` marks the function ``alwaysinline`` for LLVM (numba's ``forceinline``): it is
    inlined into every caller after numba's own compilation. Why: numba passes every array of a
    NamedTuple argument as its flattened struct (data, shape, strides, ...), ~290 machine words
    for the state tuples, so a call of a kernel helper copies them through the stack; LLVM's
    inliner judges these functions too large and keeps the calls. Only for the helpers on the
    path of every event (contact search, event times, heap update, cell crossing): every other
    kernel sets ``forceinline=False`` explicitly, so that it is not inherited by the callees a
    hot function compiles.
    """
    def wrap(f):
        opts = dict(JIT_OPTIONS)
        if not allocates:
            opts["_nrt"] = False
        if hot:
            opts["forceinline"] = True
        return numba.njit(**opts)(f)

    if func is None:
        return wrap
    return wrap(func)
