"""Constrained minimum of a fitted response surface (the paper's Eq. 10).

min Y(X1, …, Xk)  subject to  lower_i <= Xi <= upper_i  (natural units),

solved in coded units by L-BFGS-B (scipy) from several starts: the 2^k corners
of the box, its centre and ``n_random`` seeded random points.  Every distinct
local minimum found is returned with its predicted response, best first; a
convex surface has exactly one.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from beetdem.stats.rsm import QuadraticSurface
from beetdem.stats.steepest import FactorLevels

__all__ = ["LocalMinimum", "constrained_minima"]


@dataclass(frozen=True)
class LocalMinimum:
    """A local minimum: ``natural`` and ``coded`` points (k,), ``predicted`` response,
    ``active`` — per factor −1/0/+1 when it sits on the lower bound / inside / upper bound."""

    natural: np.ndarray
    coded: np.ndarray
    predicted: float
    active: tuple[int, ...]


def constrained_minima(surface: QuadraticSurface, levels: FactorLevels, bounds, *,
                       n_random: int = 32, seed: int = 0, tol: float = 1e-6) -> tuple[LocalMinimum, ...]:
    """All distinct local minima of ``surface`` inside natural-unit ``bounds`` (k, 2).

    Parameters
    ----------
    surface : fitted quadratic model in coded units.
    levels : the −1/0/+1 levels used to code the factors (natural = centre + z·half_range).
    bounds : array_like (k, 2) of (lower, upper) in natural units.
    n_random, seed : extra random starts (reproducible).
    tol : coded distance below which two minima are the same.

    Raises
    ------
    ValueError
        If bounds are not (k, 2) with lower < upper.
    """
    b = np.asarray(bounds, dtype=float)
    k = len(surface.names)
    if b.shape != (k, 2) or not np.all(np.isfinite(b)) or np.any(b[:, 0] >= b[:, 1]):
        raise ValueError(f"bounds must be ({k}, 2) finite (lower, upper) pairs with lower < upper, got {bounds!r}")
    zb = np.sort(np.column_stack([levels.coded(b[:, 0]), levels.coded(b[:, 1])]), axis=1)
    b0, g, h = surface.gradient_hessian()

    def fun(z):
        return b0 + g @ z + 0.5 * z @ h @ z, g + h @ z

    rng = np.random.default_rng(seed)
    starts = [np.array(c) for c in itertools.product(*zb)]
    starts.append(zb.mean(axis=1))
    starts += list(zb[:, 0] + rng.random((n_random, k)) * (zb[:, 1] - zb[:, 0]))
    found: list[np.ndarray] = []
    for z0 in starts:
        res = optimize.minimize(fun, z0, jac=True, method="L-BFGS-B", bounds=zb,
                                options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 1000})
        z = np.clip(res.x, zb[:, 0], zb[:, 1])
        if not _is_local_minimum(z, g, h, zb):
            continue
        if all(np.linalg.norm(z - f) > tol for f in found):
            found.append(z)
    minima = []
    span = zb[:, 1] - zb[:, 0]
    for z in found:
        active = tuple(int(-1 if zi - lo < 1e-9 * s else (1 if hi - zi < 1e-9 * s else 0))
                       for zi, (lo, hi), s in zip(z, zb, span))
        minima.append(LocalMinimum(levels.natural(z), z, float(fun(z)[0]), active))
    return tuple(sorted(minima, key=lambda m: m.predicted))


def _is_local_minimum(z, g, h, zb, eps: float = 1e-7) -> bool:
    """KKT check for a box-constrained quadratic: projected gradient ~ 0 and the
    Hessian restricted to the free coordinates positive semi-definite."""
    grad = g + h @ z
    span = zb[:, 1] - zb[:, 0]
    at_lo = z - zb[:, 0] <= 1e-9 * span
    at_hi = zb[:, 1] - z <= 1e-9 * span
    free = ~(at_lo | at_hi)
    scale = max(1.0, float(np.max(np.abs(g))), float(np.max(np.abs(h))))
    if np.any(np.abs(grad[free]) > eps * scale):
        return False
    if np.any(grad[at_lo] < -eps * scale) or np.any(grad[at_hi] > eps * scale):
        return False
    if free.any():
        sub = h[np.ix_(free, free)]
        if np.min(np.linalg.eigvalsh(sub)) < -1e-10 * scale:
            return False
    return True
