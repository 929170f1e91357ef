"""Steepest-ascent (here: descent of the error) path analysis — Table 5 → Table 6.

The paper moves all factors together in equal steps along a path (Table 5),
keeps the group with the smallest relative error as the centre (coded 0) and
its two neighbours as the −1 and +1 levels of the following central composite
design (Section 3.4.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FactorLevels", "levels_from_path"]


@dataclass(frozen=True)
class FactorLevels:
    """Coded −1/0/+1 levels of each factor in natural units.

    ``centre`` and ``half_range`` are arrays of shape (k,); a coded value z maps
    to the natural value centre + z · half_range.  ``best_index`` is the row of
    the path chosen as centre.
    """

    names: tuple[str, ...]
    lower: np.ndarray
    centre: np.ndarray
    upper: np.ndarray
    best_index: int

    @property
    def half_range(self) -> np.ndarray:
        """(upper − lower) / 2 per factor (the natural-unit size of one coded unit)."""
        return (self.upper - self.lower) / 2.0

    def natural(self, coded) -> np.ndarray:
        """Natural values for coded values z (shape (..., k)): centre + z · half_range."""
        return self.centre + np.asarray(coded, dtype=float) * self.half_range

    def coded(self, natural) -> np.ndarray:
        """Coded values for natural values x (shape (..., k)): (x − centre) / half_range."""
        return (np.asarray(natural, dtype=float) - self.centre) / self.half_range


def levels_from_path(levels, response, names=None, *, symmetry_tol: float = 1e-9) -> FactorLevels:
    """Best group of a steepest-ascent path and the −1/0/+1 levels from its neighbours.

    Parameters
    ----------
    levels : array_like, shape (n, k)
        Factor values of the n groups, in path order.
    response : array_like, shape (n,)
        The quantity minimised (the paper: relative error of the angle of repose, %).
    names : sequence of k str, optional
        Factor names.
    symmetry_tol : float
        The centre must lie midway between its neighbours within this absolute
        tolerance (otherwise the coded scale would not be linear).

    Raises
    ------
    ValueError
        If the best group is the first or last of the path (the optimum may lie
        beyond it: extend the path), or the response has ties for the minimum,
        or the neighbours are not symmetric about the best group.
    """
    lv = np.asarray(levels, dtype=float)
    resp = np.asarray(response, dtype=float)
    if lv.ndim != 2 or resp.shape != (lv.shape[0],):
        raise ValueError(f"levels must be (n, k) and response (n,), got {lv.shape} and {resp.shape}")
    if not (np.all(np.isfinite(lv)) and np.all(np.isfinite(resp))):
        raise ValueError("levels and response must be finite")
    n, k = lv.shape
    names = tuple(names) if names is not None else tuple(f"x{i + 1}" for i in range(k))
    if len(names) != k:
        raise ValueError(f"{len(names)} names for {k} factors")
    best = int(np.argmin(resp))
    if np.count_nonzero(resp == resp[best]) > 1:
        raise ValueError(f"the minimum response {resp[best]} occurs in more than one group")
    if best == 0 or best == n - 1:
        raise ValueError(
            f"the best group (index {best}, response {resp[best]}) is at the end of the path "
            f"of {n} groups; extend the path beyond it before choosing levels")
    lower, centre, upper = lv[best - 1], lv[best], lv[best + 1]
    asym = np.abs((lower + upper) / 2.0 - centre)
    if np.any(asym > symmetry_tol):
        raise ValueError(f"neighbours are not symmetric about the best group: "
                         f"lower {lower}, centre {centre}, upper {upper}")
    if np.any(upper == lower):
        raise ValueError(f"a factor does not change along the path near the best group: {names}")
    return FactorLevels(names, lower.copy(), centre.copy(), upper.copy(), best)
