"""Quadratic calibration curves (the paper's Eqs. 6, 7 and 8).

A calibration sweep varies one contact parameter x and records one simulated
response y; the paper fits y = a x² + b x + c by least squares and inverts it at
the measured y to get the calibrated x (Sections 3.1-3.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["QuadraticCurve", "fit_quadratic"]


@dataclass(frozen=True)
class QuadraticCurve:
    """y = a x² + b x + c fitted on samples spanning [x_min, x_max].

    ``r_squared`` is the coefficient of determination 1 − SS_res/SS_tot of the fit.
    """

    a: float
    b: float
    c: float
    r_squared: float
    x_min: float
    x_max: float

    def __call__(self, x):
        """Evaluate a x² + b x + c (scalar or array)."""
        x = np.asarray(x, dtype=float)
        return self.a * x * x + self.b * x + self.c

    def roots(self, y: float) -> tuple[float, ...]:
        """All real x with a x² + b x + c = y, ascending."""
        y = float(y)
        a, b, c = self.a, self.b, self.c - y
        if a == 0.0:
            return () if b == 0.0 else (-c / b,)
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return ()
        sq = math.sqrt(disc)
        # numerically stable pair of roots
        q = -0.5 * (b + math.copysign(sq, b))
        found = {q / a}
        if q != 0.0:
            found.add(c / q)
        return tuple(sorted(found))

    def inverse(self, y: float) -> float:
        """The x in the sampled range [x_min, x_max] where the curve equals y.

        Raises
        ------
        ValueError
            If no root lies inside the sampled range (the calibration target is
            outside what the sweep covered), or if two do (ambiguous).
        """
        if not math.isfinite(float(y)):
            raise ValueError(f"calibration target must be finite, got {y!r}")
        span = self.x_max - self.x_min
        tol = 1e-12 * max(span, abs(self.x_max), 1.0)
        inside = [r for r in self.roots(y) if self.x_min - tol <= r <= self.x_max + tol]
        if not inside:
            lo, hi = sorted((float(self(self.x_min)), float(self(self.x_max))))
            raise ValueError(
                f"calibration target y = {y!r} is outside the fitted curve's range over the "
                f"sampled x in [{self.x_min}, {self.x_max}] (curve spans about [{lo:.6g}, {hi:.6g}] "
                f"there); roots found: {[round(r, 6) for r in self.roots(y)]}")
        if len(inside) > 1:
            raise ValueError(
                f"calibration target y = {y!r} is reached twice in the sampled range "
                f"[{self.x_min}, {self.x_max}] (x = {inside}); the curve is not monotonic there")
        return inside[0]


def fit_quadratic(x, y) -> QuadraticCurve:
    """Least-squares fit of y = a x² + b x + c (paper Eqs. 6-8) with its R².

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Swept parameter and response, n >= 3 distinct x values.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"x and y must be 1-D of equal length, got shapes {x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("x and y must be finite")
    if np.unique(x).size < 3:
        raise ValueError(f"a quadratic needs at least 3 distinct x values, got {np.unique(x).size}")
    design = np.column_stack([x * x, x, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else 1.0
    return QuadraticCurve(float(coef[0]), float(coef[1]), float(coef[2]), r2,
                          float(x.min()), float(x.max()))
