"""The one place where Numba options are fixed.

Every kernel in beetdem is decorated with :func:`kernel`, so caching, fastmath
and error-model choices are made once.  ``fastmath`` stays off: results must be
bitwise reproducible for any thread count.
"""

from numba import njit, prange  # noqa: F401  (re-exported for kernels)


def kernel(fn=None, *, parallel: bool = False, inline: bool = False):
    """``@njit(cache=True)`` with beetdem's fixed options; ``parallel`` opt-in.

    ``inline=True`` inlines the function into its callers at the Numba-IR level
    (``inline="always"``): no call, and no NRT incref/decref of the arrays passed to
    it per call; no floating-point operation changes (no fastmath)."""
    deco = njit(cache=True, parallel=parallel, fastmath=False, error_model="numpy", nogil=True,
                inline="always" if inline else "never")
    return deco if fn is None else deco(fn)
