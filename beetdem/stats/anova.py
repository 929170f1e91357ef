"""ANOVA of a fitted quadratic response surface, laid out as Design-Expert prints it.

Rows: Model, each term, Residual, Lack of fit, Pure error, Total, each with sum
of squares (SS), degrees of freedom (df), mean square, F and p (Montgomery,
*Design and Analysis of Experiments*, §§10.3, 11.2; the paper's Table 8).
F of a term = (SS_term/df) / MS_residual; F of lack of fit = MS_lof / MS_pe.
Pure error comes from replicated design points (identical coded rows).

Sums of squares of the terms (``ss_type``):

1 — sequential: each term adjusted for the terms listed before it;
2 — hierarchical: adjusted for every term that does not contain it (A² and AB contain A);
3 — partial: adjusted for all other terms (Design-Expert's default, "Type III - Partial").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from beetdem.stats.rsm import QuadraticSurface, model_matrix

__all__ = ["AnovaRow", "anova", "anova_frame", "pure_error"]


@dataclass(frozen=True)
class AnovaRow:
    """One ANOVA line; ``f_value``/``p_value`` are None where the table leaves them blank."""

    source: str
    sum_of_squares: float
    df: int
    mean_square: float | None
    f_value: float | None
    p_value: float | None


def _sse(design: np.ndarray, y: np.ndarray) -> float:
    if design.shape[1] == 0:
        return float(y @ y)
    from statsmodels.regression.linear_model import OLS  # 1.4 s to import: only when fitting
    return float(OLS(y, design).fit().ssr)


def pure_error(coded, response, decimals: int = 9) -> tuple[float, int]:
    """(SS_pe, df_pe) from groups of identical design points (coded rows rounded to ``decimals``)."""
    x = np.round(np.asarray(coded, dtype=float), decimals)
    y = np.asarray(response, dtype=float)
    _, group = np.unique(x, axis=0, return_inverse=True)
    group = group.ravel()
    ss, df = 0.0, 0
    for g in np.unique(group):
        yg = y[group == g]
        ss += float(np.sum((yg - yg.mean()) ** 2))
        df += yg.size - 1
    return ss, df


def _contains(big, small) -> bool:
    big, small = np.asarray(big), np.asarray(small)
    return bool(np.all(big >= small) and np.any(big > small) and np.all(big[small > 0] > 0))


def _term_ss(surface: QuadraticSurface, ss_type: int) -> list[tuple[str, float]]:
    mm = model_matrix(surface.coded, surface.names)
    cols = list(mm.columns)
    x = mm.to_numpy()
    y = surface.response
    exps = surface.exponents
    out = []
    sse_full = _sse(x, y)
    for j in range(1, len(cols)):
        if ss_type == 1:
            ss = _sse(x[:, :j], y) - _sse(x[:, :j + 1], y)
        elif ss_type == 2:
            keep = [i for i in range(len(cols)) if i != j and not _contains(exps[i], exps[j])]
            ss = _sse(x[:, keep], y) - _sse(x[:, sorted(keep + [j])], y)
        elif ss_type == 3:
            keep = [i for i in range(len(cols)) if i != j]
            ss = _sse(x[:, keep], y) - sse_full
        else:
            raise ValueError(f"ss_type must be 1, 2 or 3, got {ss_type!r}")
        out.append((cols[j], ss))
    return out


def anova(surface: QuadraticSurface, ss_type: int = 3) -> tuple[AnovaRow, ...]:
    """Design-Expert style ANOVA of ``surface`` (see the module docstring).

    Lack of fit and Pure error rows appear only when the design has replicated
    points and residual degrees of freedom beyond them.

    Raises
    ------
    ValueError
        If the model leaves no residual degrees of freedom, or ``ss_type`` is invalid.
    """
    if ss_type not in (1, 2, 3):
        raise ValueError(f"ss_type must be 1, 2 or 3, got {ss_type!r}")
    y = surface.response
    n = y.size
    p = len(surface.coefficients)
    df_res = n - p
    if df_res < 1:
        raise ValueError(f"{n} runs for {p} terms leave no residual degrees of freedom for an ANOVA")
    ss_res = float(surface.result.ssr)
    ms_res = ss_res / df_res
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    ss_model = ss_tot - ss_res

    def f_row(source, ss, df, ms_den, df_den):
        ms = ss / df
        f = ms / ms_den if ms_den > 0 else None
        pv = float(stats.f.sf(f, df, df_den)) if f is not None else None
        return AnovaRow(source, ss, df, ms, f, pv)

    rows = [f_row("Model", ss_model, p - 1, ms_res, df_res)]
    rows += [f_row(name, ss, 1, ms_res, df_res) for name, ss in _term_ss(surface, ss_type)]
    rows.append(AnovaRow("Residual", ss_res, df_res, ms_res, None, None))
    ss_pe, df_pe = pure_error(surface.coded, y)
    df_lof = df_res - df_pe
    if df_pe > 0 and df_lof > 0:
        rows.append(f_row("Lack of fit", ss_res - ss_pe, df_lof, ss_pe / df_pe, df_pe))
        rows.append(AnovaRow("Pure error", ss_pe, df_pe, ss_pe / df_pe, None, None))
    rows.append(AnovaRow("Total", ss_tot, n - 1, None, None, None))
    return tuple(rows)


def anova_frame(rows):
    """The ANOVA rows as a pandas DataFrame indexed by source."""
    import pandas as pd

    return pd.DataFrame([r.__dict__ for r in rows]).set_index("source")
