"""Full quadratic response-surface model on coded factors (the paper's Eq. 9).

Y = b0 + Σ bi Xi + Σ_{i<j} bij Xi Xj + Σ bii Xi², fitted by ordinary least squares
(statsmodels ``OLS``) on the coded factors of a design (Montgomery, *Design and
Analysis of Experiments*, ch. 11; Design-Expert's "Quadratic" model).  Terms are
named as Design-Expert prints them: ``A``, ``B``, ``AB``, ``A2`` (= A²) for
factor names ``A``, ``B``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["QuadraticSurface", "quadratic_terms", "model_matrix", "fit_quadratic_surface"]


def quadratic_terms(k: int) -> tuple[tuple[int, ...], ...]:
    """Exponent tuples of the full quadratic model in Design-Expert order.

    Intercept, linear terms, two-factor interactions (AB, AC, …, BC, …), pure
    quadratics (A², B², …); e.g. (1, 0, 0) is A, (1, 1, 0) is AB, (2, 0, 0) is A².
    """
    if int(k) != k or k < 1:
        raise ValueError(f"number of factors must be a positive integer, got {k!r}")
    eye = np.eye(k, dtype=int)
    terms = [tuple([0] * k)]
    terms += [tuple(eye[i]) for i in range(k)]
    terms += [tuple(eye[i] + eye[j]) for i in range(k) for j in range(i + 1, k)]
    terms += [tuple(2 * eye[i]) for i in range(k)]
    return tuple(terms)


def term_name(exponents, names) -> str:
    """Design-Expert style name of a monomial: 'Intercept', 'A', 'AB', 'A2'."""
    parts = []
    for name, power in zip(names, exponents):
        if power == 1:
            parts.append(name)
        elif power > 1:
            parts.append(f"{name}{power}")
    return "".join(parts) or "Intercept"


def model_matrix(coded, names) -> pd.DataFrame:
    """Columns of the full quadratic model evaluated at coded points (n, k)."""
    x = np.atleast_2d(np.asarray(coded, dtype=float))
    k = len(names)
    if x.shape[1] != k:
        raise ValueError(f"coded points have {x.shape[1]} columns, expected {k} ({list(names)})")
    cols = {}
    for exps in quadratic_terms(k):
        cols[term_name(exps, names)] = np.prod(x ** np.asarray(exps), axis=1)
    return pd.DataFrame(cols)


@dataclass(frozen=True)
class QuadraticSurface:
    """A fitted full quadratic model on coded factors.

    ``coefficients`` maps term name -> estimate (order of :func:`quadratic_terms`);
    ``coded`` (n, k) and ``response`` (n,) are the data it was fitted to;
    ``result`` is the statsmodels ``RegressionResults``.
    """

    names: tuple[str, ...]
    coefficients: dict
    coded: np.ndarray
    response: np.ndarray
    result: object

    @property
    def terms(self) -> tuple[str, ...]:
        return tuple(self.coefficients)

    @property
    def exponents(self) -> tuple[tuple[int, ...], ...]:
        return quadratic_terms(len(self.names))

    def predict(self, coded) -> np.ndarray:
        """Predicted response at coded points, shape (n, k) or (k,)."""
        x = np.asarray(coded, dtype=float)
        single = x.ndim == 1
        y = model_matrix(np.atleast_2d(x), self.names).to_numpy() @ np.array(list(self.coefficients.values()))
        return float(y[0]) if single else y

    def gradient_hessian(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(b0, g, H) with Y(z) = b0 + g·z + ½ zᵀ H z in coded units."""
        k = len(self.names)
        b0 = 0.0
        g = np.zeros(k)
        h = np.zeros((k, k))
        for exps, value in zip(self.exponents, self.coefficients.values()):
            e = np.asarray(exps)
            nz = np.flatnonzero(e)
            if e.sum() == 0:
                b0 = value
            elif e.sum() == 1:
                g[nz[0]] = value
            elif nz.size == 1:  # pure quadratic
                h[nz[0], nz[0]] = 2.0 * value
            else:
                h[nz[0], nz[1]] = h[nz[1], nz[0]] = value
        return b0, g, h

    @property
    def r_squared(self) -> float:
        return float(self.result.rsquared)

    @property
    def adj_r_squared(self) -> float:
        return float(self.result.rsquared_adj)

    @property
    def predicted_r_squared(self) -> float | None:
        """1 − PRESS/SS_total, PRESS = Σ (e_i / (1 − h_ii))²; None if some h_ii = 1."""
        hat = self.result.get_influence().hat_matrix_diag
        if np.any(hat > 1.0 - 1e-10):
            return None
        press = float(np.sum((self.result.resid / (1.0 - hat)) ** 2))
        return 1.0 - press / float(self.result.centered_tss)


def fit_quadratic_surface(coded, response, names=None) -> QuadraticSurface:
    """Fit the full quadratic model by OLS on coded factors.

    Raises
    ------
    ValueError
        If the design has fewer runs than model terms, the model columns are
        linearly dependent (terms aliased), or the data are not finite.
    """
    x = np.asarray(coded, dtype=float)
    y = np.asarray(response, dtype=float)
    if x.ndim != 2 or y.shape != (x.shape[0],):
        raise ValueError(f"coded must be (n, k) and response (n,), got {x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("coded factors and response must be finite")
    k = x.shape[1]
    names = tuple(names) if names is not None else tuple("ABCDEFGHJK"[:k])
    if len(names) != k:
        raise ValueError(f"{len(names)} factor names for {k} factors")
    mm = model_matrix(x, names)
    n, p = mm.shape
    if n < p:
        raise ValueError(f"the design has {n} runs, fewer than the {p} terms of the full "
                         f"quadratic model in {k} factors")
    rank = np.linalg.matrix_rank(mm.to_numpy())
    if rank < p:
        raise ValueError(f"the design cannot estimate all {p} quadratic terms (model matrix rank {rank}); "
                         f"add axial or centre points")
    from statsmodels.regression.linear_model import OLS  # 1.4 s to import: only when fitting
    result = OLS(y, mm).fit()
    coefs = {name: float(result.params[name]) for name in mm.columns}
    return QuadraticSurface(names, coefs, x.copy(), y.copy(), result)
