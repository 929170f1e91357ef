"""The one place where Numba options are fixed.

Every kernel in beetdem is decorated with :func:`kernel`, so caching, fastmath
and error-model choices are made once.  ``fastmath`` stays off: results must be
bitwise reproducible for any thread count.

:func:`serial` gives the one-thread twin of a kernel: the same Python source
compiled without ``parallel=True``, calling the twins of its parallel callees.
A ``prange`` loop then is a plain loop — the same iterations in the same order,
each writing only its own outputs, so the twin's results are bitwise those of
the parallel kernel — without the thread-pool launch every parallel region pays
(≈ 0.9 µs; a one-body drop step costs 2.4 µs serial against 7.9 µs through six
parallel regions on one thread, bench/README.md).  Twins are cached like any
kernel, under the name ``<kernel>_serial``.  They pay off on scenes of few bodies only
(``engine.simulation.step_kernels``): Numba compiles a parallel loop's body with the
``noalias`` flag, which plain loops do not get, and the twins' per-body loops run 2–3×
slower at 10,000 bodies.

The threading layer: OpenMP first, then TBB, then Numba's workqueue
(:data:`THREADING_LAYER_PRIORITY`; Numba's own order puts TBB first), unless the user
chose with ``NUMBA_THREADING_LAYER`` or ``NUMBA_THREADING_LAYER_PRIORITY``.  The layer
changes no result (every parallel loop writes only its own iterations' outputs), only
speed: on the 2-core AMD machine of session 21, with Debian's oneTBB 2021.8 (installed
with yade), the quick repose scene (200 clumps) on two threads took 3611 µs a step under TBB —
its worker thread kept spinning, and every parallel region came to cost about 0.8 ms more as
the run went on — against 191 µs under OpenMP and 326 µs on one thread (the serial twins); the
10,000-sphere pile ran two threads at 2.04× one thread under OpenMP against 1.32× under TBB
(bench/README.md, "Threading layer").
"""

import os
import types

import numba
from numba import njit, prange  # noqa: F401  (re-exported for kernels)
from numba.core.dispatcher import Dispatcher

THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]
if not (os.environ.get("NUMBA_THREADING_LAYER", "default").lower() != "default"
        or os.environ.get("NUMBA_THREADING_LAYER_PRIORITY")):
    # Through the environment, so that Numba's re-reading of it before each compilation keeps
    # the choice (and worker processes inherit it), then re-read now.
    os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = " ".join(THREADING_LAYER_PRIORITY)
    numba.config.reload_config()

_OPTIONS = dict(cache=True, fastmath=False, error_model="numpy", nogil=True)
_parallel_kernels: set = set()
_borrowing: set = set()
_twins: dict = {}


def kernel(fn=None, *, parallel: bool = False, inline: bool = False, borrow: bool = False):
    """``@njit(cache=True)`` with beetdem's fixed options; ``parallel`` opt-in.

    ``inline=True`` inlines the function into its callers at the Numba-IR level
    (``inline="always"``): no call, and no NRT incref/decref of the arrays passed to
    it per call; no floating-point operation changes (no fastmath).

    ``borrow=True`` compiles the function without Numba's reference-counting runtime
    (Numba's ``_nrt=False``, the flag Numba's own string helpers use): it only borrows
    the arrays its caller passes, so a call costs no atomic incref/decref per array
    argument (a non-inlined kernel otherwise increfs every array argument on entry and
    decrefs it on return; the refcount pruner cannot remove them across its calls).  For
    helpers that index and write arrays but allocate none — an allocation then fails to
    compile, it cannot go wrong silently.  No floating-point operation changes.  A
    ``parallel`` kernel keeps the runtime (a parallel loop with a reduction allocates its
    per-thread partial results) and only its serial twin borrows.

    A kernel calls a parallel kernel by its global name (``from m import k``, not
    ``m.k``), so that :func:`serial` can substitute the callee's twin."""
    def build(f):
        opts = dict(_OPTIONS, _nrt=False) if borrow and not parallel else _OPTIONS
        d = njit(parallel=parallel, inline="always" if inline else "never", **opts)(f)
        if parallel:
            _parallel_kernels.add(d)
        if borrow:
            _borrowing.add(d)
        return d
    return build if fn is None else build(fn)


def _jitted_globals(d: Dispatcher):
    """(name, dispatcher) for each jitted global the kernel's code names."""
    g = d.py_func.__globals__
    for name in d.py_func.__code__.co_names:
        value = g.get(name)
        if isinstance(value, Dispatcher):
            yield name, value
        elif isinstance(value, types.ModuleType):
            for attr in d.py_func.__code__.co_names:
                sub = getattr(value, attr, None)
                if isinstance(sub, Dispatcher) and _needs_twin(sub):
                    raise TypeError(f"{d.py_func.__qualname__} calls the parallel kernel "
                                    f"{value.__name__}.{attr} as a module attribute; import it "
                                    "by name so that serial() can substitute its twin")


def _needs_twin(d: Dispatcher) -> bool:
    return d in _parallel_kernels or any(_needs_twin(c) for _, c in _jitted_globals(d))


def serial(d: Dispatcher) -> Dispatcher:
    """The kernel ``d`` compiled without parallel loops (itself if it has none, directly
    or through its callees); memoised, so a twin is built once per process."""
    if d in _twins:
        return _twins[d]
    if not _needs_twin(d):
        _twins[d] = d
        return d
    py = d.py_func
    g = dict(py.__globals__)
    for name, callee in _jitted_globals(d):
        g[name] = serial(callee)
    f = types.FunctionType(py.__code__, g, py.__name__, py.__defaults__, py.__closure__)
    f.__qualname__ = py.__qualname__ + "_serial"
    f.__module__, f.__doc__ = py.__module__, py.__doc__
    inline = d.targetoptions.get("inline", "never")
    opts = dict(_OPTIONS, _nrt=False) if d in _borrowing else _OPTIONS
    twin = njit(parallel=False, inline=inline, **opts)(f)
    _twins[d] = twin
    return twin
