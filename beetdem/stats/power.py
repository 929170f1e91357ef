"""How many replicates a response-surface model test needs: power of the ANOVA's model F test.

The model F statistic of a fitted surface, F = MS_model / MS_residual, follows a
noncentral F(df_model, df_residual, λ) distribution with noncentrality
λ = SS_signal / σ², where SS_signal is the sum of squares of the true surface's
terms over the design and σ² the variance of one run (Montgomery, *Design and
Analysis of Experiments*, §§3.7, 13.2).  From a finished design both are estimated
by moments: E[SS_model] = SS_signal + df_model·σ², so

    SS_signal ≈ max(0, SS_model − df_model · MS_pure_error),     σ² ≈ MS_pure_error.

When every run is the mean of ``n`` independent replicates (piles), σ² = σ₁²/n with
σ₁² the variance of one replicate, so λ(n) = n · SS_signal / σ₁²; power(n) =
P(F > F_crit(α; df_model, df_residual)) under that noncentral F.  This is an
estimate from one noisy design (SS_signal is itself uncertain), for planning, not a
test.  It assumes the response of a run is linear in its replicates' responses (a
mean angle); for an absolute error |angle − target| it is only indicative.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy import stats

__all__ = ["ModelPower", "signal_sum_of_squares", "model_test_power", "replicates_for_power"]


def signal_sum_of_squares(ss_model: float, df_model: int, ms_pure_error: float) -> float:
    """Method-of-moments estimate of the true surface's sum of squares (floored at 0)."""
    _check_positive(ms_pure_error=ms_pure_error, df_model=df_model)
    return max(0.0, float(ss_model) - df_model * float(ms_pure_error))


def model_test_power(noncentrality: float, df_model: int, df_residual: int, alpha: float = 0.01) -> float:
    """P(model F > F_crit(alpha)) for a noncentral F(df_model, df_residual, noncentrality)."""
    _check_positive(df_model=df_model, df_residual=df_residual)
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha!r}")
    if noncentrality < 0:
        raise ValueError(f"noncentrality must be >= 0, got {noncentrality!r}")
    f_crit = stats.f.isf(alpha, df_model, df_residual)
    if noncentrality == 0.0:
        return float(alpha)
    return float(stats.ncf.sf(f_crit, df_model, df_residual, noncentrality))


@dataclass(frozen=True)
class ModelPower:
    """Planning figures for one response: the estimated signal and one-replicate variance,
    the power with the replicates used, and the replicates needed for ``target_power``
    (None if more than ``max_replicates``)."""

    ss_signal: float
    replicate_variance: float
    replicates_used: int
    power_used: float
    target_power: float
    alpha: float
    replicates_needed: int | None


def replicates_for_power(ss_model: float, df_model: int, df_residual: int, ms_pure_error: float,
                         replicates_used: int, alpha: float = 0.01, target_power: float = 0.8,
                         max_replicates: int = 1000) -> ModelPower:
    """Power of the model test with ``replicates_used`` replicates per run, and the smallest
    number of replicates per run for ``target_power`` at level ``alpha`` (module docstring)."""
    _check_positive(replicates_used=replicates_used)
    ss_signal = signal_sum_of_squares(ss_model, df_model, ms_pure_error)
    var_one = float(ms_pure_error) * replicates_used

    def power(n):
        return model_test_power(n * ss_signal / var_one, df_model, df_residual, alpha)

    needed = next((n for n in range(1, max_replicates + 1) if power(n) >= target_power), None) \
        if ss_signal > 0 else None
    return ModelPower(ss_signal, var_one, int(replicates_used), power(replicates_used),
                      float(target_power), float(alpha), needed)


def _check_positive(**values):
    for name, v in values.items():
        if not v > 0:
            raise ValueError(f"{name} must be > 0, got {v!r}")
