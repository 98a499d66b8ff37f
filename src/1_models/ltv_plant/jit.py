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
first run on a machine pays the compilation (seconds); later runs load it.  numba keys a cached
kernel on its own file; the model's kernels are keyed on every file of their package and of
``ltv_plant`` as well (:func:`package_stamp`), since a kernel inlines and calls kernels of other
files: change any of them and the kernels compile again (once).

``error_model="numpy"``: a division by zero gives inf/nan as numpy does (the batch engine's
members that diverge report non-finite commands) instead of raising.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import os
import sys
import threading

_FLAGS = dict(cache=True, error_model="numpy", nogil=True)
_PENDING: list["_Deferred"] = []  # kernels defined before the first call, in definition order
_KERNEL_FILES: set[str] = set()  # the source files that define kernels (their cache is keyed on their package)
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
    that call kernels see compiled functions.
    """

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
    would otherwise pay numba's ~1 s and ~140 MB.  Once the kernels are compiled they are used.
    """
    _INTERPRETING.append(True)
    try:
        yield
    finally:
        _INTERPRETING.pop()


def _compile_pending() -> None:
    global _numba
    import numba

    _numba = numba
    _compile_borrowed(numba)
    _install_cache_locators(numba)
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


def package_stamp(py_file: str) -> bytes:
    """The SHA-256 of the sources a kernel of ``py_file`` may compile in: every ``.py`` file of its
    folder and of this one (``ltv_plant``, whose kernels the other model packages' kernels call and
    inline), names and contents, in a fixed order.

    numba keys a kernel's disk cache on its own file only, so a kernel that inlines a function of
    another file (the atmosphere into the loads, a load evaluation into the trim) kept the old
    compiled code after that other file changed.  The model's kernels are cached under this stamp
    as well (:func:`_install_cache_locators`): a change to any file they may use recompiles them.

    Parameters
    ----------
    py_file : str
        The source file of a kernel.

    Returns
    -------
    bytes
        The 32-byte digest.
    """
    folders = sorted({os.path.dirname(os.path.abspath(py_file)), os.path.dirname(os.path.abspath(__file__))})
    listing = []
    for folder in folders:
        for name in sorted(os.listdir(folder)):
            if name.endswith(".py"):
                st = os.stat(os.path.join(folder, name))
                listing.append((os.path.join(folder, name), st.st_mtime_ns, st.st_size))
    return _hash_files(tuple(listing))


@functools.lru_cache(maxsize=64)
def _hash_files(listing: tuple) -> bytes:
    h = hashlib.sha256()
    for path, _mtime, _size in listing:  # the stat figures only key the memo: a changed file is read again
        h.update(os.path.basename(path).encode() + b"\0")
        with open(path, "rb") as f:
            h.update(f.read())
        h.update(b"\0")
    return h.digest()


def _install_cache_locators(numba) -> None:
    """Install numba's cache locators for the kernels' files, with :func:`package_stamp` in the source stamp
    (the same cache folders as numba's own: in the source tree, else the user-wide one).
    """
    from numba.core import caching

    impl = caching.CacheImpl
    if getattr(impl, "_ltv_locators", False):
        return

    class _PackageStamped:
        @classmethod
        def from_function(cls, py_func, py_file):
            if os.path.abspath(py_file) not in _KERNEL_FILES:
                return None  # not a kernel of the model: numba's own locators
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return super().get_source_stamp(), package_stamp(self._py_file)

    bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator)
    impl._locator_classes[:0] = [type(f"Package{b.__name__}", (_PackageStamped, b), {}) for b in bases]
    impl._ltv_locators = True


def borrowed(array):
    """``array`` itself, without its reference count, inside a compiled kernel.

    numba counts the references to an array's memory (an atomic add and subtract on a shared
    counter) at each view (``xs[j]``) and at each call that passes it, and where a function
    branches it cannot prune those pairs: sampled, these atomics were a quarter to a third of the
    plant's batch kernel.  A borrowed array is the same data, shape and strides with no owner,
    so its views and the calls that pass it count nothing (numba skips the count of an array
    without an owner); anything else is returned as it is.  Only for an array that outlives every
    use of the borrowed one (a kernel's own arguments, owned by its caller; an array the kernel
    owns is kept alive with :func:`keep_alive`), and never returned or stored.  Interpreted:
    ``array`` itself.  The bits do not change: the same operations on the same memory.

    Parameters
    ----------
    array : numpy.ndarray or object
        An array argument of the calling kernel (anything else passes through).

    Returns
    -------
    numpy.ndarray or object
        The array without an owner (compiled), or ``array`` itself.
    """
    return array


def _compile_borrowed(numba) -> None:
    """The compiled :func:`borrowed`: a copy of the array's descriptor with no meminfo and no parent."""
    from numba.core import types
    from numba.extending import intrinsic, overload
    from numba.np.arrayobj import make_array, populate_array

    @intrinsic
    def _without_owner(typingctx, array):
        if not isinstance(array, types.Array):
            return None

        def codegen(context, builder, signature, args):
            src = make_array(array)(context, builder, value=args[0])
            dst = make_array(array)(context, builder)
            populate_array(dst, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize,
                           meminfo=None, parent=None)
            return dst._getvalue()

        return array(array), codegen

    @overload(borrowed, inline="always")
    def _borrowed(array):
        if isinstance(array, types.Array):
            return lambda array: _without_owner(array)
        return lambda array: array  # not an array (a tuple, a number): itself


def kernel(fn=None, *, inline: bool = False):
    """Compile ``fn`` (scalar code on floats and float64 arrays) unless compilation is disabled.

    ``@kernel(inline=True)``: the small functions of the hot paths (a load evaluation, a
    quaternion rotation, a clip) are inlined into the kernels that call them (numba's
    ``inline="always"``, on numba's IR: the same operations in the same order, so the same bits),
    so that a call passes no array descriptors and no reference counts.  Inlining a large
    function into many callers costs compilation time (paid once per machine, the cache keeps
    it), so only leaves are marked.

    The interpreted function stays reachable as ``py_func`` either way.

    Parameters
    ----------
    fn : callable or None
        The function; None when used as ``@kernel(inline=...)``.
    inline : bool
        Inline the kernel into its compiled callers.

    Returns
    -------
    callable
        The compiled kernel (compiled at its first call), ``fn`` itself when compilation is
        disabled, or a decorator when ``fn`` is None.
    """
    if fn is None:
        return functools.partial(kernel, inline=inline)
    flags = dict(_FLAGS, inline="always") if inline else _FLAGS
    _KERNEL_FILES.add(os.path.abspath(fn.__code__.co_filename))
    if not ENABLED:
        fn.py_func = fn
        return fn
    if _numba is not None:  # a module imported after the first kernel call
        return _numba.njit(**flags)(fn)
    d = _Deferred(fn, flags)
    _PENDING.append(d)
    return d


# ----------------------------------------------------------------------------- members on threads

MEMBER_THREADS_ENV = "LTV_MEMBER_THREADS"
MIN_MEMBERS_PER_THREAD = 64
"""Below this many members per thread a batch kernel runs on the calling thread alone: handing a
chunk to another thread has a fixed cost that a smaller chunk does not repay."""

_member_threads: list[int] = []  # set by set_member_threads(); else the environment or the CPU count
_member_threads_here = threading.local()  # .stack: using_member_threads() in this thread
_pool: list = []  # [(pid, ThreadPoolExecutor)]: a pool is this process's only (a forked child makes its own)


def member_threads() -> int:
    """How many threads a batch kernel spreads its members over: the innermost
    :func:`using_member_threads` of the calling thread, else :func:`set_member_threads`'s number,
    else ``LTV_MEMBER_THREADS``, else the CPUs this process may run on.
    """
    here = getattr(_member_threads_here, "stack", None)
    if here:
        return here[-1]
    if _member_threads:
        return _member_threads[-1]
    env = os.environ.get(MEMBER_THREADS_ENV)
    if env is not None:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"{MEMBER_THREADS_ENV}={env!r}: expected a whole number >= 1")
        return n
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _check_threads(n) -> int:
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"member threads: {n!r}; expected a whole number >= 1")
    return n


def set_member_threads(n: int) -> None:
    """Spread the batch kernels' members over ``n`` threads in this process from now on (the
    campaign's forked workers: the CPUs divided among them).

    Parameters
    ----------
    n : int
        The number of threads, >= 1.
    """
    _member_threads[:] = [_check_threads(n)]


@contextlib.contextmanager
def using_member_threads(n: int | None):
    """:func:`member_threads` is ``n`` inside the block, in the calling thread only (None: unchanged;
    the batch engine's groups of members each fly on a thread of their own with 1).

    Parameters
    ----------
    n : int or None
        The number of threads, >= 1; None leaves it unchanged.

    Yields
    ------
    None
    """
    if n is None:
        yield
        return
    stack = getattr(_member_threads_here, "stack", None)
    if stack is None:
        stack = _member_threads_here.stack = []
    stack.append(_check_threads(n))
    try:
        yield
    finally:
        stack.pop()


def over_member_chunks(call, n: int, threads: int | None = None) -> None:
    """``call(lo, hi)`` for consecutive chunks [lo, hi) of the members 0..n-1, on ``threads`` threads
    (default :func:`member_threads`); the calling thread flies the first chunk.  Returns once every
    chunk is done and re-raises the first error.

    ``call`` runs a compiled kernel (``nogil``: it releases the GIL) on the members' rows lo..hi-1.
    Members never interact and a kernel's scratch arrays are its own per call, so every member
    gets the same bits however the members are chunked (tests/test_batch.py).

    Parameters
    ----------
    call : callable
        ``call(lo, hi)``: fly the members lo..hi-1.
    n : int
        The number of members.
    threads : int or None
        The number of threads (default :func:`member_threads`); fewer when a chunk would hold
        less than :data:`MIN_MEMBERS_PER_THREAD` members.
    """
    k = member_threads() if threads is None else threads
    k = max(1, min(k, n // MIN_MEMBERS_PER_THREAD))
    if k == 1:
        call(0, n)
        return
    bounds = chunk_bounds(n, k)
    run_on_threads([functools.partial(call, bounds[i], bounds[i + 1]) for i in range(k)])


def chunk_bounds(n: int, k: int) -> list[int]:
    """The bounds of ``k`` consecutive chunks of ``n`` members, as even as can be: chunk i is
    [bounds[i], bounds[i + 1]).

    Parameters
    ----------
    n : int
        The number of members.
    k : int
        The number of chunks.

    Returns
    -------
    list of int
        k + 1 bounds, from 0 to n.
    """
    return [n * i // k for i in range(k + 1)]


def run_on_threads(calls) -> None:
    """Each of ``calls`` (no arguments) on a thread of its own, the first on the calling thread;
    returns once every one is done and re-raises the first error (this process's thread pool).

    Parameters
    ----------
    calls : iterable of callable
        The calls, each without arguments.
    """
    calls = list(calls)
    if len(calls) <= 1:
        for c in calls:
            c()
        return
    pool = _thread_pool(len(calls) - 1)
    futures = [pool.submit(c) for c in calls[1:]]
    try:
        calls[0]()
    finally:
        for f in futures:
            f.result()


def _thread_pool(workers: int):
    from concurrent.futures import ThreadPoolExecutor

    pid = os.getpid()
    if _pool and (_pool[0][0] != pid or _pool[0][1]._max_workers < workers):
        if _pool[0][0] == pid:
            _pool[0][1].shutdown(wait=False)
        _pool.clear()
    if not _pool:
        _pool.append((pid, ThreadPoolExecutor(max_workers=workers, thread_name_prefix="ltv-members")))
    return _pool[0][1]


@kernel
def keep_alive(*arrays) -> None:
    """Nothing: a use of ``arrays`` where it is called, so that a kernel keeps the arrays it
    owns (and has :func:`borrowed`) alive until there (numba frees an array after its last use).

    Parameters
    ----------
    *arrays : numpy.ndarray
        The arrays to keep alive.
    """
