"""Full-fidelity regeneration of the beet–beet tables (slow: about 45 runs of a minute of
one core each) and the paper's claims on them, with the same checks as the committed tables."""

import pytest

from beetdem.calibrate.beet_beet import calibrate_beet_beet
from beetdem.calibrate.beet_beet_tables import frames
from beetdem.cli.reproduce import ROOT, beet_steel_values

pytestmark = [pytest.mark.paper, pytest.mark.slow]


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    steel, _ = beet_steel_values(ROOT / "reference" / "regenerated")
    return calibrate_beet_beet("full", store=ROOT / "runs" / "beet-beet", progress=False, beet_steel=steel)


def test_full_path_brackets_the_measured_angle_and_its_best_group_is_within_5_pct(full):
    t5 = frames(full)["table5"]
    assert t5.simulated_angle_deg.min() < 31.41 < t5.simulated_angle_deg.max()
    assert t5.relative_error_pct.min() <= 5.0


def test_full_model_is_significant_and_its_lack_of_fit_is_not(full):
    t8 = full.table8.set_index("source")
    assert t8.loc["Model", "p_value"] < 0.01
    assert t8.loc["Lack of fit", "p_value"] > 0.05


def test_full_optimum_reproduces_31_41_within_1_pct(full):
    v = full.validation.set_index("experiment")
    assert v.loc["repose_optimum_cylinder_lift", "relative_error_pct"] <= 1.0


def test_full_unloading_validation_within_2_pct(full):
    v = full.validation.set_index("experiment")
    assert v.loc["repose_unloading", "relative_error_pct"] <= 2.0
