"""beetdem.stats.power: the planning estimate of how many piles per run the model F test needs,
checked against Monte Carlo runs of beetdem's own ANOVA on a 23-run rotatable CCD."""

import numpy as np
import pytest

from beetdem import stats
from beetdem.stats.power import model_test_power, replicates_for_power, signal_sum_of_squares

pytestmark = pytest.mark.paper

DESIGN = stats.central_composite(3, 9)      # Table 7's 23 runs
TRUE = {"A": 0.0, "B": 0.3, "C": 1.2, "B2": -0.6}   # a surface of the size beetdem's angle model shows


def _truth(x):
    a, b, c = x.T
    return 31.0 + TRUE["A"] * a + TRUE["B"] * b + TRUE["C"] * c + TRUE["B2"] * b * b


def _model_f(y):
    rows = {r.source: r for r in stats.anova(stats.fit_quadratic_surface(DESIGN, y, names=("A", "B", "C")))}
    return rows["Model"]


def _ss_signal():
    """SS of the true surface's terms over the design: the model SS of the noise-free response."""
    return _model_f(_truth(DESIGN)).sum_of_squares


def test_a_null_surface_is_rejected_at_the_test_level():
    assert model_test_power(0.0, 9, 13, alpha=0.01) == pytest.approx(0.01)


def test_power_rises_with_the_noncentrality():
    p = [model_test_power(lam, 9, 13) for lam in (1.0, 10.0, 40.0)]
    assert p[0] < p[1] < p[2] < 1.0


def test_power_formula_matches_the_rejection_rate_of_beetdems_anova():
    rng = np.random.default_rng(7)
    sigma, n_sim = 1.0, 300
    lam = _ss_signal() / sigma**2
    rejected = sum(_model_f(_truth(DESIGN) + rng.normal(0.0, sigma, len(DESIGN))).p_value < 0.01
                   for _ in range(n_sim))
    expected = model_test_power(lam, 9, 13, alpha=0.01)
    se = np.sqrt(expected * (1 - expected) / n_sim)
    assert abs(rejected / n_sim - expected) < 4 * se + 1e-9


def test_the_signal_estimate_is_unbiased_over_repeated_designs():
    rng = np.random.default_rng(11)
    sigma, estimates = 0.8, []
    for _ in range(300):
        y = _truth(DESIGN) + rng.normal(0.0, sigma, len(DESIGN))
        rows = {r.source: r for r in stats.anova(stats.fit_quadratic_surface(DESIGN, y, names=("A", "B", "C")))}
        estimates.append(rows["Model"].sum_of_squares - 9 * rows["Pure error"].mean_square)
    truth = _ss_signal()
    se = np.std(estimates, ddof=1) / np.sqrt(len(estimates))
    assert abs(np.mean(estimates) - truth) < 4 * se


def test_more_piles_per_run_are_needed_when_one_pile_is_noisier():
    quiet = replicates_for_power(40.0, 9, 13, ms_pure_error=1.0, replicates_used=3)
    noisy = replicates_for_power(40.0, 9, 13, ms_pure_error=4.0, replicates_used=3)
    assert quiet.replicates_needed < noisy.replicates_needed
    assert noisy.power_used < quiet.power_used
    assert model_test_power(noisy.replicates_needed * noisy.ss_signal / noisy.replicate_variance,
                            9, 13) >= 0.8


def test_no_signal_means_no_replicate_count_suffices():
    assert replicates_for_power(5.0, 9, 13, ms_pure_error=1.0, replicates_used=3).replicates_needed is None
    assert signal_sum_of_squares(5.0, 9, 1.0) == 0.0


@pytest.mark.parametrize("kwargs", [dict(ms_pure_error=0.0), dict(replicates_used=0)])
def test_bad_planning_input_is_refused(kwargs):
    args = dict(ss_model=40.0, df_model=9, df_residual=13, ms_pure_error=1.0, replicates_used=3) | kwargs
    with pytest.raises(ValueError):
        replicates_for_power(**args)
