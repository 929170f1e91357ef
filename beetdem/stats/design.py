"""Rotatable central composite designs (the paper's Tables 6 and 7).

A CCD for k factors in coded units: the 2^k factorial points (±1), 2k axial
points at ±α on each axis, and n0 centre points.  It is rotatable (prediction
variance depends only on the distance from the centre) for
α = (2^k)^(1/4) (Box & Hunter 1957; Montgomery, *Design and Analysis of
Experiments*, §11.4.2), 1.682 for k = 3.

Run order: factorial points in standard (Yates) order with the first factor
changing fastest, then the axial points (−α, +α) for factor 1, 2, …, then the
centre points — the order of the paper's Table 7.
"""

from __future__ import annotations

import itertools

import numpy as np

from beetdem.stats.steepest import FactorLevels

__all__ = ["rotatable_alpha", "central_composite", "coded_to_natural", "natural_to_coded",
           "quadratic_term_count"]


def rotatable_alpha(k: int) -> float:
    """α = (2^k)^(1/4) for a full-factorial rotatable CCD in k factors."""
    if int(k) != k or k < 1:
        raise ValueError(f"number of factors must be a positive integer, got {k!r}")
    return float(2.0 ** (k / 4.0))


def quadratic_term_count(k: int) -> int:
    """Parameters of the full quadratic model in k factors: 1 + 2k + k(k−1)/2."""
    return 1 + 2 * k + k * (k - 1) // 2


def central_composite(k: int, n_center: int, alpha: float | None = None) -> np.ndarray:
    """Coded design matrix (2^k + 2k + n_center, k) of a CCD in Table 7's run order.

    ``alpha`` defaults to the rotatable :func:`rotatable_alpha` (k).

    A CCD always has at least as many runs as the full quadratic model has terms
    (2^k + 2k >= 1 + 2k + k(k−1)/2); fitting a smaller design is refused by
    :func:`beetdem.stats.rsm.fit_quadratic_surface`.

    Raises
    ------
    ValueError
        If its arguments are invalid.
    """
    if int(k) != k or k < 1:
        raise ValueError(f"number of factors must be a positive integer, got {k!r}")
    if int(n_center) != n_center or n_center < 0:
        raise ValueError(f"number of centre points must be an integer >= 0, got {n_center!r}")
    a = rotatable_alpha(k) if alpha is None else float(alpha)
    if not np.isfinite(a) or a <= 0:
        raise ValueError(f"axial distance alpha must be > 0, got {alpha!r}")
    # standard order: first factor fastest -> reverse itertools' last-fastest order
    factorial = np.array([p[::-1] for p in itertools.product((-1.0, 1.0), repeat=k)])
    axial = np.zeros((2 * k, k))
    for i in range(k):
        axial[2 * i, i] = -a
        axial[2 * i + 1, i] = a
    return np.vstack([factorial, axial, np.zeros((n_center, k))])


def coded_to_natural(coded, levels: FactorLevels) -> np.ndarray:
    """Natural units from coded units via the −1/0/+1 levels: x = centre + z·half_range."""
    return levels.natural(coded)


def natural_to_coded(natural, levels: FactorLevels) -> np.ndarray:
    """Coded units from natural units: z = (x − centre) / half_range."""
    return levels.coded(natural)
