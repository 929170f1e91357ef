"""Validation runs and relative errors (Eq. 5): Sections 3.1-3.3, 3.4.2, 3.4.5, 3.4.6.

The paper's own procedure is tested: where it printed a rounded mean, the
error is recomputed from that printed mean.  Two errors (0.03 % and 0.86 %)
come out as printed only from the rounded mean; from the unrounded mean of
the runs they would print as 0.04 % and 0.85 % (NOTES.md).
"""

import pytest

from beetdem import stats
from beetdem.reference import load_paper_table, printed_half_unit

pytestmark = pytest.mark.paper


def summary(experiment):
    t = load_paper_table("validation_summary", ("experiment", "measured_mm", "measured_deg", "mean_mm", "mean_deg",
                                                "relative_error_pct"), raw=True).set_index("experiment")
    r = t.loc[experiment]
    unit = "mm" if r["measured_mm"] else "deg"
    return float(r[f"measured_{unit}"]), r[f"mean_{unit}"], r["relative_error_pct"], unit


def runs(experiment, unit):
    t = load_paper_table("validation_runs", ("experiment", "simulated_mm", "simulated_deg"))
    values = t[t["experiment"] == experiment][f"simulated_{unit}"].to_numpy(float)
    assert values.size > 0, experiment
    return values


def within(value, text):
    return bool(abs(value - float(text)) <= printed_half_unit(text))


def check_mean_and_error(experiment, needs_rounded_mean):
    measured, mean_text, err_text, unit = summary(experiment)
    values = runs(experiment, unit)
    assert within(values.mean(), mean_text), f"mean of runs {values.mean()} vs {mean_text}"
    assert within(stats.relative_error_pct(float(mean_text), measured), err_text)
    assert within(stats.relative_error_pct(values.mean(), measured), err_text) is (not needs_rounded_mean)


@pytest.mark.parametrize("height", [400, 450, 500])
def test_rebound_validation_errors_0_66_1_89_1_83_pct(height):
    """Simulated mean rebound 95.76/106.78/116.43 mm vs measured 96.40/108.84/118.60 mm (Section 3.1)."""
    measured, mean_text, err_text, _ = summary(f"rebound_beet_steel_{height}")
    assert within(stats.relative_error_pct(float(mean_text), measured), err_text)


def test_rebound_validation_measured_values_are_the_bench_means():
    reb = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm"))
    for _, r in reb.iterrows():
        assert summary(f"rebound_beet_steel_{int(r['drop_height_H0_mm'])}")[0] == r["rebound_mean_H1_mm"]


def test_sliding_validation_error_0_03_pct_only_from_rounded_mean_37_15():
    check_mean_and_error("sliding_beet_steel", needs_rounded_mean=True)


def test_rolling_validation_mean_648_76_and_error_1_15_pct():
    check_mean_and_error("rolling_beet_steel", needs_rounded_mean=False)


def test_optimum_repose_error_0_86_pct_only_from_rounded_mean_31_14():
    check_mean_and_error("repose_optimum_cylinder_lift", needs_rounded_mean=True)


def test_unloading_validation_mean_32_23_and_error_1_5_pct():
    check_mean_and_error("repose_unloading", needs_rounded_mean=False)


def test_table5_relative_errors_from_simulated_and_measured_angles():
    t = load_paper_table("table5_steepest_ascent", ("group", "simulated_angle_deg", "measured_angle_deg",
                                                    "relative_error_pct"), raw=True)
    assert list(t["group"]) == list("abcdefg")
    for _, r in t.iterrows():
        err = stats.relative_error_pct(float(r["simulated_angle_deg"]), float(r["measured_angle_deg"]))
        assert within(err, r["relative_error_pct"]), f"group {r['group']}: {err} vs {r['relative_error_pct']}"


def test_table5_measured_angle_is_the_bench_repose_angle_31_41():
    from beetdem.reference import quantities

    t = load_paper_table("table5_steepest_ascent", ("measured_angle_deg",))
    assert set(t["measured_angle_deg"]) == {float(quantities("measured_bench")["repose_angle_bench_deg"])}
