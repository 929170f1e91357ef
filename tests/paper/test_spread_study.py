"""Where the spread between piles comes from (reference/paper/NOTES.md, "Where the spread between
piles comes from", declared before its runs): at the s10 point (0.8, 1.0, 0.13), 50 mm/s, the
window in root diameters, (1) the epsd rolling model against cdt at the same ten seeds and
(2) geometrically similar larger piles (the fill column's shape kept: beets ∝ radius³) against
the 250-beet piles of ``repose_study_lift_s10.csv``.  Rows in
``reference/regenerated/repose_study_spread_s11.csv``; the readings are the declared F tests."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper

REGEN = reference_dir("regenerated")


@pytest.fixture(scope="module")
def spread():
    return pd.read_csv(REGEN / "repose_study_spread_s11.csv")


@pytest.fixture(scope="module")
def cdt_250():
    s10 = pd.read_csv(REGEN / "repose_study_lift_s10.csv")
    g = s10[(s10.study == "lift-speed") & (s10.lift_speed_mm_s == 50) & (s10.n_beets == 250)]
    assert sorted(g.seed) == list(range(10))
    return g.sort_values("seed")


def _study(spread, name):
    g = spread[spread.study == name].sort_values("seed")
    assert len(g) > 0, name
    assert set(zip(g.restitution, g.static_friction, g.rolling_friction)) == {(0.8, 1.0, 0.13)}
    assert set(g.lift_speed_mm_s) == {50.0} and set(g.fidelity) == {"full"}
    return g


def test_the_epsd_piles_are_the_declared_ones(spread):
    g = _study(spread, "rolling-epsd")
    assert list(g.seed) == list(range(10)) and set(g.rolling_model) == {"epsd"}
    assert set(g.n_beets) == {250} and set(g.cylinder_radius_mm) == {450.0}


def test_epsd_rolling_does_not_detectably_narrow_the_spread_at_ten_seeds(spread, cdt_250):
    """Declared reading: epsd spreads less if sd_cdt² / sd_epsd² > F(0.975; 9, 9) = 4.03.
    Measured 4.58° against 2.84° (ratio 2.61): not resolved at ten seeds."""
    epsd = _study(spread, "rolling-epsd").angle_deg
    ratio = cdt_250.angle_deg.var() / epsd.var()
    assert ratio < stats.f.ppf(0.975, len(cdt_250) - 1, len(epsd) - 1)


def test_the_larger_piles_keep_the_fill_columns_shape(spread):
    for name, n, radius in (("similar-500", 500, 567.0), ("similar-1000", 1000, 714.0)):
        g = _study(spread, name)
        assert set(g.n_beets) == {n} and set(g.cylinder_radius_mm) == {radius}
        assert n / 250 == pytest.approx((radius / 450.0) ** 3, rel=0.01)


def _budget_variance(g):
    """Variance of a mean per CPU second: sd² × CPU seconds per pile [deg²·s]."""
    return g.angle_deg.var() * g.cpu_seconds.mean()


@pytest.mark.parametrize("name, seeds", [("similar-500", 10), ("similar-1000", 6)])
def test_geometrically_similar_larger_piles_spread_less(spread, cdt_250, name, seeds):
    """Declared reading: sd_250² / sd_N² above the one-sided 5 % F point.  Measured sd 4.58° (250
    beets), 2.38° (500: ratio 3.72 > 3.18) and 1.19° (1000: ratio 14.8 > 4.77)."""
    g = _study(spread, name)
    assert list(g.seed) == list(range(seeds))
    ratio = cdt_250.angle_deg.var() / g.angle_deg.var()
    assert ratio > stats.f.ppf(0.95, len(cdt_250) - 1, len(g) - 1)


@pytest.mark.parametrize("name", ["similar-500", "similar-1000"])
def test_the_size_effect_on_the_mean_is_not_resolved_at_ten_seeds_of_250(spread, cdt_250, name):
    """|Δ| < max(0.5°, 2·SE_Δ): +1.62° (2·SE_Δ 3.26°) and +0.98° (3.06°) — no difference detected,
    not a shown absence of one."""
    g = _study(spread, name).angle_deg
    se = np.hypot(cdt_250.angle_deg.std() / np.sqrt(len(cdt_250)), g.std() / np.sqrt(len(g)))
    assert abs(g.mean() - cdt_250.angle_deg.mean()) < max(0.5, 2.0 * se)


def test_the_cost_check_repeats_the_s10_piles_exactly(spread, cdt_250):
    """The three 250-beet piles re-run for a same-session CPU figure give the s10 angles."""
    g = spread[spread.study == "cdt-250-cost-check"].sort_values("seed")
    assert list(g.seed) == [0, 1, 2]
    np.testing.assert_allclose(g.angle_deg, cdt_250.angle_deg.iloc[:3], atol=1e-3)


def test_per_cpu_second_the_largest_piles_are_not_worse_than_the_smallest(spread):
    """sd² × CPU per pile, every size costed in this session (250 beets: the cost check's CPU):
    1080, 852 and 586 deg²·s.  Not resolved (a variance from six piles is known to a factor of
    about 2.5), so this asserts only the measured order of the extremes, not a ratio."""
    check = spread[spread.study == "cdt-250-cost-check"]
    s10 = pd.read_csv(REGEN / "repose_study_lift_s10.csv")
    s10 = s10[(s10.study == "lift-speed") & (s10.lift_speed_mm_s == 50)]
    small = s10.angle_deg.var() * check.cpu_seconds.mean()
    assert _budget_variance(_study(spread, "similar-1000")) < small


def test_at_1000_beets_a_100_mm_s_lift_is_not_quasi_static(spread):
    """Declared: 100 against 50 mm/s by |Δ| < max(0.5°, 2·SE_Δ), seeds 0–5.  Measured 36.50 against
    40.50° (Δ −4.01°, 2·SE_Δ 1.48°; paired −4.01 ± 0.50°): the lift speed matters there."""
    fast = _study_speed(spread, "similar-1000-lift100", 100.0)
    slow = _study(spread, "similar-1000")
    assert list(fast.seed) == list(slow.seed) == list(range(6))
    se = np.hypot(fast.angle_deg.std() / np.sqrt(6), slow.angle_deg.std() / np.sqrt(6))
    assert abs(fast.angle_deg.mean() - slow.angle_deg.mean()) > max(0.5, 2.0 * se)


def _study_speed(spread, name, speed_mm_s):
    g = spread[spread.study == name].sort_values("seed")
    assert len(g) > 0 and set(g.lift_speed_mm_s) == {speed_mm_s}, name
    assert set(g.n_beets) == {1000} and set(g.cylinder_radius_mm) == {714.0}
    return g


def test_at_1000_beets_halving_50_mm_s_changes_nothing_detectable(spread):
    """Declared: 25 against 50 mm/s, seeds 0–2, by |Δ| < max(0.5°, 2·SE_Δ).  Measured 40.88 against
    40.31° (Δ +0.56°, 2·SE_Δ 1.11°; paired +0.56 ± 0.75°): 0.5° itself is not resolved."""
    slow = _study_speed(spread, "similar-1000-lift25", 25.0)
    ref = _study(spread, "similar-1000")
    ref = ref[ref.seed.isin(slow.seed)]
    assert list(slow.seed) == list(ref.seed) == [0, 1, 2]
    se = np.hypot(slow.angle_deg.std() / np.sqrt(3), ref.angle_deg.std() / np.sqrt(3))
    assert abs(slow.angle_deg.mean() - ref.angle_deg.mean()) < max(0.5, 2.0 * se)
