"""Array-generic elementary functions.

Each equation of the model is written once, with these functions and the
arithmetic operators, so that the same code evaluates on plain Python floats
(the single-run engines) and on numpy arrays with a member axis (the batch
engine).  ``ops_for(value)`` picks the namespace: the wind, the sensors and the PWPF
modulator.  (The plant's equations, the trim, the guidance and the navigation are not
written with it: they are compiled scalar kernels, :mod:`ltv_plant.jit`, which the batch
engine runs member by member.)

Bit-identity between the two namespaces
---------------------------------------
The batch engine must give, member by member, the very same bits as a
single run.  +, -, *, / and sqrt are correctly rounded by IEEE 754 in Python
and in numpy alike, so the same expression written in the same order gives the
same result on floats and on arrays.  The transcendental functions are not:
numpy's vectorised ``np.exp``, ``np.log``, ``np.arctan2``, ``np.hypot`` and
``np.power`` differ from their ``math`` counterparts in the last bit for some
arguments, how many depending on the CPU and the numpy build
(docs/performance.md gives the proportions measured).  numpy's own ufunc
gives the same bits for an argument whether it is a Python float, a 0-d
array, or any element of a contiguous or strided array
(``tests/test_batch.py`` checks the two namespaces against each other), so
both namespaces use the numpy ufunc for exp, log, sin, cos and atan2; the
scalar namespace converts the result back to a Python ``float`` so that the
rest of a scalar step keeps the fast float arithmetic (the ufunc call costs the
scalar path a few per cent of a flight).  ``sqrt`` stays ``math.sqrt`` in the
scalar namespace (correctly rounded, like ``np.sqrt``).  The alternative --
``math`` in the scalar path and a per-member loop of ``math`` calls in the batch
path -- would make the batch pay a Python call per member and function.

Control flow is written with :func:`where` (both branches evaluated) or, where a
branch is expensive and rarely taken, as ``if ops.any(mask): ...`` followed by
``where(mask, branch, value)``: on floats ``any`` is ``bool``, so the scalar path
still skips the branch.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from .jit import kernel

_np_exp, _np_log, _np_sin, _np_cos, _np_atan2 = np.exp, np.log, np.sin, np.cos, np.arctan2


def _where_scalar(cond, a, b):
    return a if cond else b


def _clip_scalar(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


def _exp(x):
    return float(_np_exp(x))


def _log(x):
    return float(_np_log(x))


def _sin(x):
    return float(_np_sin(x))


def _cos(x):
    return float(_np_cos(x))


def _atan2(y, x):
    return float(_np_atan2(y, x))


clip_kernel = kernel(_clip_scalar, inline=True)
"""The scalar clip, compiled, for the kernels of :mod:`ltv_plant.jit` (aerodynamics, dynamics)."""


def _clip_array(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)  # np.clip's Python wrapper costs more than the two ufuncs


def _select_scalar(conds, values, default):
    for c, v in zip(conds, values):
        if c:
            return v
    return default


SCALAR = SimpleNamespace(
    sqrt=math.sqrt,
    sin=_sin,
    cos=_cos,
    exp=_exp,
    log=_log,
    atan2=_atan2,
    fabs=abs,
    minimum=min,
    maximum=max,
    clip=_clip_scalar,
    where=_where_scalar,
    select=_select_scalar,
    any=bool,
    all=bool,
    isnan=math.isnan,
    nextafter=math.nextafter,
    land=lambda a, b: a and b,
    lor=lambda a, b: a or b,
    lnot=lambda a: not a,
    is_batch=False,
)

ARRAY = SimpleNamespace(
    sqrt=np.sqrt,
    sin=np.sin,
    cos=np.cos,
    exp=np.exp,
    log=np.log,
    atan2=np.arctan2,
    fabs=np.abs,
    minimum=np.minimum,
    maximum=np.maximum,
    clip=_clip_array,
    where=np.where,
    select=lambda conds, values, default: np.select(conds, values, default),
    any=np.any,
    all=np.all,
    isnan=np.isnan,
    nextafter=np.nextafter,
    land=np.logical_and,
    lor=np.logical_or,
    lnot=np.logical_not,
    is_batch=True,
)


def ops_for(value) -> SimpleNamespace:
    """The namespace of elementary functions for ``value``: scalar or array.

    Parameters
    ----------
    value : float or ndarray
        A value of the computation: a Python or numpy scalar, a 0-d array, or an array with a
        member axis.

    Returns
    -------
    SimpleNamespace
        :data:`SCALAR` for scalars and 0-d arrays, :data:`ARRAY` otherwise.
    """
    return ARRAY if isinstance(value, np.ndarray) and value.ndim > 0 else SCALAR
