"""Compiled scalar kernels of the model (numba), with the same bits as the Python they compile.

The plant's equations (:mod:`ltv_plant.dynamics`: loads (22)-(28), (35), the derivatives
(4), (6), (7), (15), (16), (25), the RK4 period with pad, burnout and touchdown) and the trim
solve of eqs. (40)-(42) (:mod:`ltv_gnc.trim`) are written once, as scalar code on floats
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

import os

try:  # numba is a dependency (requirements.lock); the fallback keeps the model importable without it
    import numba
except ImportError:  # pragma: no cover - exercised with numba absent
    numba = None

ENABLED = numba is not None and os.environ.get("LTV_JIT", "1") != "0"


def kernel(fn):
    """Compile ``fn`` (scalar code on floats and float64 arrays) unless compilation is disabled.

    The interpreted function stays reachable as ``py_func`` either way."""
    if not ENABLED:
        fn.py_func = fn
        return fn
    return numba.njit(cache=True, error_model="numpy", nogil=True)(fn)
