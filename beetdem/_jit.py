"""The one place where Numba options are fixed.

Every kernel in beetdem is decorated with :func:`kernel`, so caching, fastmath
and error-model choices are made once.  ``fastmath`` stays off: results must be
bitwise reproducible for any thread count.
"""

from numba import njit, prange  # noqa: F401  (re-exported for kernels)


def kernel(fn=None, *, parallel: bool = False):
    """``@njit(cache=True)`` with beetdem's fixed options; ``parallel`` opt-in."""
    deco = njit(cache=True, parallel=parallel, fastmath=False, error_model="numpy", nogil=True)
    return deco if fn is None else deco(fn)
