"""How far rounding of the data can move a statistic computed from it.

A table printed to d decimals hides an error of up to ±w = ±0.5·10^-d in every
entry.  For a smooth statistic s(y) the first-order worst case is

    |Δs| <= w · Σ_i |∂s/∂y_i|,

the gradient taken by central differences.  For a sum of squares s = yᵀPy
(P a projection) the expansion is exact at second order,
Δs = 2 yᵀPΔ + ΔᵀPΔ with 0 <= ΔᵀPΔ <= n w², so
``worst_case_rounding_shift`` adds n·w² when ``quadratic_form=True``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["worst_case_rounding_shift"]


def worst_case_rounding_shift(statistic, y, half_width: float = 0.005, *,
                              quadratic_form: bool = False, step: float | None = None):
    """Worst-case change of ``statistic(y)`` when each y_i moves by up to ±half_width.

    Parameters
    ----------
    statistic : callable (n,) -> float or array of statistics (m,).
    y : array_like (n,) the rounded data.
    half_width : half a unit of the data's last printed digit (0.005 for 2 decimals).
    quadratic_form : add the exact second-order term n·w² of a projection quadratic form.
    step : finite-difference step (default half_width / 10).

    Returns
    -------
    float, or ndarray (m,) for an array-valued statistic.
    """
    y = np.asarray(y, dtype=float)
    if not half_width > 0 or not np.isfinite(half_width):
        raise ValueError(f"half_width must be > 0, got {half_width!r}")
    h = half_width / 10.0 if step is None else float(step)
    bound = 0.0
    for i in range(y.size):
        up = y.copy()
        dn = y.copy()
        up[i] += h
        dn[i] -= h
        slope = (np.asarray(statistic(up), dtype=float) - np.asarray(statistic(dn), dtype=float)) / (2.0 * h)
        bound = bound + half_width * np.abs(slope)
    if quadratic_form:
        bound = bound + y.size * half_width ** 2
    return float(bound) if np.ndim(bound) == 0 else bound
