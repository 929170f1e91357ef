"""Constrained minima of a fitted quadratic response surface (the paper's Eq. 10).

min Y(X1, …, Xk)  subject to  lower_i <= Xi <= upper_i  (natural units).

Solved in coded units, where Y(z) = b0 + g·z + ½ zᵀHz.  Every local minimum of
a quadratic on a box lies in the relative interior of one face of the box
(each coordinate at its lower bound, free, or at its upper bound), where it is
the stationary point of the quadratic restricted to the free coordinates.  The
default method ``"faces"`` visits all 3^k faces, solves that linear system and
keeps the points satisfying the Karush–Kuhn–Tucker conditions with a positive
definite reduced Hessian (Nocedal & Wright, *Numerical Optimization*, §§12.3,
16.6) — every strict local minimum, exactly.  ``"multistart"`` runs L-BFGS-B
(scipy) from the 2^k corners, the centre and seeded random points, as a
cross-check.  Minima are returned best first; a convex surface has exactly one.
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


def constrained_minima(surface: QuadraticSurface, levels: FactorLevels, bounds, *, method: str = "faces",
                       n_random: int = 16, seed: int = 0, tol: float = 1e-6) -> tuple[LocalMinimum, ...]:
    """All distinct strict local minima of ``surface`` inside natural-unit ``bounds`` (k, 2).

    Parameters
    ----------
    surface : fitted quadratic model in coded units.
    levels : the −1/0/+1 levels used to code the factors (natural = centre + z·half_range).
    bounds : array_like (k, 2) of (lower, upper) in natural units.
    method : ``"faces"`` (exact, default) or ``"multistart"`` (L-BFGS-B from many starts).
    n_random, seed : extra random starts of ``"multistart"`` (reproducible).
    tol : coded distance below which two minima are the same.

    Raises
    ------
    ValueError
        If bounds are not (k, 2) with lower < upper, or the method is unknown.
    """
    b = np.asarray(bounds, dtype=float)
    k = len(surface.names)
    if b.shape != (k, 2) or not np.all(np.isfinite(b)) or np.any(b[:, 0] >= b[:, 1]):
        raise ValueError(f"bounds must be ({k}, 2) finite (lower, upper) pairs with lower < upper, got {bounds!r}")
    zb = np.sort(np.column_stack([levels.coded(b[:, 0]), levels.coded(b[:, 1])]), axis=1)
    b0, g, h = surface.gradient_hessian()
    if method == "faces":
        candidates = _face_stationary_points(g, h, zb)
    elif method == "multistart":
        candidates = _multistart(g, h, zb, n_random, seed)
    else:
        raise ValueError(f"method must be 'faces' or 'multistart', got {method!r}")
    found: list[np.ndarray] = []
    for z in candidates:
        if _is_local_minimum(z, g, h, zb) and all(np.linalg.norm(z - f) > tol for f in found):
            found.append(z)
    span = zb[:, 1] - zb[:, 0]
    minima = []
    for z in found:
        active = tuple(int(-1 if zi - lo <= 1e-9 * s else (1 if hi - zi <= 1e-9 * s else 0))
                       for zi, (lo, hi), s in zip(z, zb, span))
        minima.append(LocalMinimum(levels.natural(z), z, float(b0 + g @ z + 0.5 * z @ h @ z), active))
    return tuple(sorted(minima, key=lambda m: m.predicted))


def _face_stationary_points(g, h, zb):
    k = g.size
    for face in itertools.product((-1, 0, 1), repeat=k):
        face = np.array(face)
        z = np.where(face < 0, zb[:, 0], np.where(face > 0, zb[:, 1], 0.0))
        free = face == 0
        if free.any():
            hff = h[np.ix_(free, free)]
            rhs = -(g[free] + h[np.ix_(free, ~free)] @ z[~free])
            try:
                z[free] = np.linalg.solve(hff, rhs)
            except np.linalg.LinAlgError:
                continue  # flat direction: no strict minimum on this face
            if np.any(z[free] < zb[free, 0]) or np.any(z[free] > zb[free, 1]):
                continue
        yield z


def _multistart(g, h, zb, n_random, seed):
    def fun(z):
        return g @ z + 0.5 * z @ h @ z, g + h @ z

    rng = np.random.default_rng(seed)
    k = g.size
    starts = [np.array(c) for c in itertools.product(*zb)] + [zb.mean(axis=1)]
    starts += list(zb[:, 0] + rng.random((n_random, k)) * (zb[:, 1] - zb[:, 0]))
    for z0 in starts:
        res = optimize.minimize(fun, z0, jac=True, method="L-BFGS-B", bounds=zb,
                                options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 1000})
        z = np.clip(res.x, zb[:, 0], zb[:, 1])
        # snap to the exact stationary point of the face L-BFGS-B ended on
        span = zb[:, 1] - zb[:, 0]
        face = np.where(z - zb[:, 0] <= 1e-7 * span, -1, np.where(zb[:, 1] - z <= 1e-7 * span, 1, 0))
        free = face == 0
        z = np.where(face < 0, zb[:, 0], np.where(face > 0, zb[:, 1], z))
        if free.any():
            try:
                z[free] = np.linalg.solve(h[np.ix_(free, free)], -(g[free] + h[np.ix_(free, ~free)] @ z[~free]))
            except np.linalg.LinAlgError:
                continue
        yield z


def _is_local_minimum(z, g, h, zb, eps: float = 1e-9) -> bool:
    """Second-order sufficient conditions for a box-constrained quadratic: zero gradient on
    free coordinates, multipliers of the right sign on active ones, and the Hessian positive
    definite on the free and the degenerate (zero-multiplier) active coordinates."""
    if np.any(z < zb[:, 0] - 1e-12) or np.any(z > zb[:, 1] + 1e-12):
        return False
    grad = g + h @ z
    span = zb[:, 1] - zb[:, 0]
    at_lo = z - zb[:, 0] <= 1e-9 * span
    at_hi = zb[:, 1] - z <= 1e-9 * span
    free = ~(at_lo | at_hi)
    scale = max(1.0, float(np.max(np.abs(g))), float(np.max(np.abs(h))))
    if np.any(np.abs(grad[free]) > eps * scale * 1e3):
        return False
    if np.any(grad[at_lo] < -eps * scale) or np.any(grad[at_hi] > eps * scale):
        return False
    check = free | ((at_lo | at_hi) & (np.abs(grad) <= eps * scale))
    if check.any() and np.min(np.linalg.eigvalsh(h[np.ix_(check, check)])) <= 1e-12 * scale:
        return False
    return True
