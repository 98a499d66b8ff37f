"""Compiled scalar kernels of the model (numba), with the same bits as the Python they compile.

The plant's equations (:mod:`ltv_plant.dynamics`: loads (22)-(28), (35), the derivatives
(4), (6), (7), (15), (16), (25), the RK4 period with pad, burnout and touchdown), the trim
solve of eqs. (40)-(42) (:mod:`ltv_gnc.trim`), the guidance (:mod:`ltv_gnc.guidance`: phase
manager, references, the law (17)-(21)) and the navigation filter (:mod:`ltv_gnc.navigation`)
are written once, as scalar code on floats
and small float64 arrays with :mod:`math`, and decorated with :func:`kernel`.  Every engine
calls the same compiled functions: the single-run engines and the ROS nodes on one state,
the batch engine through loops over the members compiled from the same source, so member i of
a batch gets the bits of a single run.

Why the bits do not depend on the compilation
    numba compiles ``math.exp``, ``log``, ``sin``, ``cos``, ``atan2`` and ``pow`` to calls of
    the C library's functions -- the very functions CPython's :mod:`math` calls -- and +, -,
    *, /, sqrt are correctly rounded; without ``fastmath`` LLVM neither reassociates nor
    fuses (no FMA contraction), so the compiled kernel and the interpreted Python give the
    same result for every argument (``tests/test_kernels.py`` compares them bit for bit).

``LTV_JIT=0`` in the environment, or numba not installed, runs the very same functions
interpreted (slowly).  The compiled code is cached on disk next to the sources (numba's
``cache=True``; where that folder is read-only numba uses its user-wide cache), so only the
first run on a machine pays the compilation (seconds); later runs load it.

``error_model="numpy"``: a division by zero gives inf/nan as numpy does (the batch engine's
members that diverge report non-finite commands) instead of raising.
"""
from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
import sys

_FLAGS = dict(cache=True, error_model="numpy", nogil=True)
_PENDING: list["_Deferred"] = []  # kernels defined before the first call, in definition order
_numba = None  # the numba module once the kernels are compiled


def enabled() -> bool:
    """True when the kernels are compiled (numba importable and ``LTV_JIT`` is not 0)."""
    return os.environ.get("LTV_JIT", "1") != "0" and importlib.util.find_spec("numba") is not None


ENABLED = enabled()


class _Deferred:
    """A kernel before the first call of any kernel: importing numba (about 0.5 s) and setting up
    its compiler (another 0.5 s) is left to the processes that fly (the recorder, the sensors and
    the RCS nodes never do).  The first call compiles (or loads from the cache) every kernel and
    puts the compiled functions in place of these stand-ins in the model's modules, so kernels
    that call kernels see compiled functions."""

    def __init__(self, fn, flags):
        self.py_func = fn
        self.flags = flags
        self.compiled = None
        functools.update_wrapper(self, fn)

    def __call__(self, *args):
        if self.compiled is None:
            if _INTERPRETING:
                return self.py_func(*args)
            _compile_pending()
        return self.compiled(*args)


_INTERPRETING: list = []  # non-empty inside interpreted_until_compiled()


@contextlib.contextmanager
def interpreted_until_compiled():
    """Inside this block, kernels that are not compiled yet run interpreted (their ``py_func``: the
    same bits) instead of importing numba: for the short computations of processes that do not fly,
    e.g. the mission planner in the CLI (``ltv plan``, the pre-flight check of ``ltv run``), which
    would otherwise pay numba's ~1 s and ~140 MB.  Once the kernels are compiled they are used."""
    _INTERPRETING.append(True)
    try:
        yield
    finally:
        _INTERPRETING.pop()


def _compile_pending() -> None:
    global _numba
    import numba

    _numba = numba
    for d in _PENDING:
        d.compiled = numba.njit(**d.flags)(d.py_func)
    swap = {id(d): d.compiled for d in _PENDING}
    _PENDING.clear()
    for mod in list(sys.modules.values()):
        names = getattr(mod, "__dict__", None)
        if names is None or not str(getattr(mod, "__name__", "")).startswith("ltv"):
            continue
        for k, v in list(names.items()):
            if isinstance(v, _Deferred) and id(v) in swap:
                names[k] = swap[id(v)]


def kernel(fn=None, *, inline: bool = False):
    """Compile ``fn`` (scalar code on floats and float64 arrays) unless compilation is disabled.

    ``@kernel(inline=True)``: the small functions of the hot paths (a load evaluation, a
    quaternion rotation, a clip) are inlined into the kernels that call them (numba's
    ``inline="always"``, on numba's IR: the same operations in the same order, so the same bits),
    so that a call passes no array descriptors and no reference counts.  Inlining a large
    function into many callers costs compilation time (paid once per machine, the cache keeps
    it), so only leaves are marked.

    The interpreted function stays reachable as ``py_func`` either way."""
    if fn is None:
        return functools.partial(kernel, inline=inline)
    flags = dict(_FLAGS, inline="always") if inline else _FLAGS
    if not ENABLED:
        fn.py_func = fn
        return fn
    if _numba is not None:  # a module imported after the first kernel call
        return _numba.njit(**flags)(fn)
    d = _Deferred(fn, flags)
    _PENDING.append(d)
    return d
