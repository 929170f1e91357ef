"""Regenerated Tables 2–4, the calibrated beet–steel set and the validation errors, read from
the committed reference/regenerated/ CSVs and compared with reference/paper/ under
reference/tolerances.toml (one test per table and claim; the reason of each limit is in the TOML).

The CSVs are written by ``scripts/regenerate_reference.py --stage beet-steel``;
tests/paper/test_beet_steel_resimulation.py shows that they come from the current code.
"""

import numpy as np
import pytest

from beetdem.reference import load_table
from beetdem.tolerance_report import evaluate_check, load_checks

pytestmark = pytest.mark.paper

CHECKS = {c["name"]: c for c in load_checks()}


CLUMP = ("beetdem's clump (parametric beet, 1.08 kg) is not the paper's scanned clump; "
         "see reference/paper/NOTES.md, 'Beet–steel experiments'")


def assert_check(name):
    rows = evaluate_check(CHECKS[name])
    assert rows, f"{name}: nothing compared"
    bad = [r for r in rows if r.status != "pass"]
    assert not bad, f"{name}: " + "; ".join(
        f"{r.item}: {r.status} (regenerated {r.regenerated:.4g}, paper/limit {r.reference} {r.difference})"
        for r in bad)


@pytest.mark.xfail(strict=True, reason="known deviation: rows 23-43 % below EDEM; " + CLUMP)
def test_table2_rebound_heights_within_20_percent_of_the_paper():
    assert_check("table2_rebound_heights")


def test_table3_sliding_angles_within_half_a_degree_of_the_paper():
    assert_check("table3_sliding_angles")


@pytest.mark.xfail(strict=True, reason="known deviation: rows 41-49 % below EDEM; " + CLUMP)
def test_table4_rolling_distances_within_20_percent_of_the_paper():
    assert_check("table4_rolling_distances")


@pytest.mark.xfail(strict=True, reason="known deviation: e = 0.586 (sweep extended to 0.59); " + CLUMP)
def test_calibrated_restitution_lies_in_the_measured_range_0_41_to_0_56():
    assert_check("calibrated_restitution_in_measured_range")


def test_calibrated_static_friction_lies_in_the_measured_range():
    assert_check("calibrated_static_friction_in_measured_range")


@pytest.mark.xfail(strict=True, reason="known deviation: mu_r = 0.054 (sweep extended to 0.048); " + CLUMP)
def test_calibrated_rolling_friction_lies_in_0_08_to_0_14():
    assert_check("calibrated_rolling_friction_in_range")


SWEEP_BIAS = ("the calibrated values invert 5-seed sweep means: Table 2's seeds 0-4 run 10-17 % above "
              "20-seed means (drop_study_orientation.csv), and Eq. 8's quadratic over the extended "
              "range 0.048-0.13 misplaces 656.3 mm (roll_study_sweep_replicates.csv); NOTES.md, "
              "'Precision of the validation'")


@pytest.mark.xfail(strict=True, reason="known deviation: 450 mm rebound 98.53 +- 1.86 mm over 40 drops "
                   "(9.5 % low), rolling 605.5 +- 6.0 mm over 150 rolls (7.7 % low); " + SWEEP_BIAS)
def test_calibration_reproduces_108_84_mm_37_14_deg_and_656_3_mm_within_2_percent():
    assert_check("calibration_reproduces_the_measured_targets")


@pytest.mark.xfail(strict=True, reason="known deviation: 400 / 500 mm rebounds 89.53 / 106.92 mm over "
                   "40 drops each (7.1 % / 9.8 % low; the first 3 of them, the paper's count, give "
                   "2.0 % / 3.0 %); " + SWEEP_BIAS)
def test_calibrated_restitution_reproduces_the_400_and_500_mm_rebounds_within_3_percent():
    assert_check("calibration_reproduces_the_400_500_mm_rebounds")


def validation_table():
    return load_table("regenerated", "beet_steel_validation",
                      ("experiment", "n_runs", "simulated_std", "standard_error", "standard_error_pct",
                       "measured"))


def test_every_validation_mean_is_reported_with_its_standard_error():
    v = validation_table()
    assert (v.n_runs >= 2).all()
    assert np.allclose(v.standard_error, v.simulated_std / np.sqrt(v.n_runs), atol=1e-3)
    assert np.allclose(v.standard_error_pct, 100 * v.standard_error / v.measured, atol=1e-3)


@pytest.mark.xfail(strict=True, reason="known limit: the 450 mm drop's standard error is 1.7 % of "
                   "108.84 mm with 40 drops (std 11.8 mm, drop_study_replicates.csv); 1 % needs ~120 "
                   "drops per height, beyond the 3-minute budget (bench/README.md)")
def test_validation_standard_errors_are_at_most_1_percent_so_2_percent_is_resolvable():
    v = validation_table()
    rows = v[v.experiment.isin(["rebound_beet_steel_450", "sliding_beet_steel", "rolling_beet_steel"])]
    assert len(rows) == 3
    assert (rows.standard_error_pct <= 1.0).all(), rows[["experiment", "n_runs", "standard_error_pct"]].to_string()
