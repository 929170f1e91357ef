"""The one place where Numba options are fixed.

Every kernel in beetdem is decorated with :func:`kernel`, so caching, fastmath
and error-model choices are made once.  ``fastmath`` stays off: results must be
bitwise reproducible for any thread count.
"""

import os

import numba
from numba import njit, prange  # noqa: F401  (re-exported for kernels)

if "NUMBA_THREADING_LAYER" not in os.environ:
    # On a shared 2-core host the default TBB layer collapsed 2-thread runs to a tenth
    # of the 1-thread speed while workqueue kept them level (bench/README.md, 2026-12-13).
    # The layer changes scheduling only, never results (kernels are race-free).
    numba.config.THREADING_LAYER = "workqueue"


def kernel(fn=None, *, parallel: bool = False):
    """``@njit(cache=True)`` with beetdem's fixed options; ``parallel`` opt-in."""
    deco = njit(cache=True, parallel=parallel, fastmath=False, error_model="numpy", nogil=True)
    return deco if fn is None else deco(fn)
