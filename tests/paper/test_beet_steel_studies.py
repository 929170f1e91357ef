"""Beet–steel studies (issue 5): orientation models of the drop, replicate statistics of the
validation.  The study CSVs are written by ``python3 -m beetdem.calibrate.beet_steel_studies``."""

import math

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_steel as bs
from beetdem.calibrate.beet_steel_studies import replicates_for_standard_error, standard_error
from beetdem.experiments import drop
from beetdem.experiments.common import rotate
from beetdem.reference import load_table

pytestmark = pytest.mark.paper


def test_uniform_orientations_are_uniform_over_the_rotation_group():
    """Haar measure: a rotated unit vector is uniform on the sphere, so its z component is
    uniform on [−1, 1] (Archimedes) and its azimuth uniform on [0, 2π)."""
    quats = [drop.uniform_random_quaternion(s) for s in range(2000)]
    assert np.allclose([np.linalg.norm(q) for q in quats], 1.0)
    v = np.array([rotate(q, [[0.0, 1.0, 0.0]])[0] for q in quats])
    assert stats.kstest(v[:, 2], stats.uniform(-1, 2).cdf).pvalue > 1e-3
    azimuth = np.mod(np.arctan2(v[:, 1], v[:, 0]), 2 * np.pi)
    assert stats.kstest(azimuth, stats.uniform(0, 2 * np.pi).cdf).pvalue > 1e-3


@pytest.mark.parametrize("model, tip_z", [("crown-up", -1.0), ("crown-down", 1.0), ("principal", 0.0)])
def test_orientation_models_put_the_long_axis_where_they_say(model, tip_z):
    """Template +y is the tapered tip, −y the blunt crown (reference/geometry/beet_clump14.csv)."""
    q = drop.initial_orientation(drop.DropParams(orientation=model, orientation_sigma_deg=0.0))
    tip = rotate(q, [[0.0, 1.0, 0.0]])[0]
    assert tip[2] == pytest.approx(tip_z, abs=1e-12)


def test_the_template_tip_end_is_plus_y():
    from beetdem.geometry import representative_beet_template

    t = representative_beet_template()
    far = np.argmax(t.offsets[:, 1])
    assert t.offsets[far, 1] > 0.05 and t.radii[far] == pytest.approx(t.radii.min())


def test_volume_equivalent_sphere_has_the_clumps_mass():
    from beetdem.bodies import sphere_template
    from beetdem.geometry import representative_beet_template
    from beetdem.materials import BEET

    t = representative_beet_template()
    s = sphere_template(drop.volume_equivalent_radius(t), BEET.density)
    assert s.mass == pytest.approx(t.mass, rel=1e-12)


def test_unknown_orientation_model_is_refused():
    with pytest.raises(ValueError, match="orientation"):
        drop.DropParams(orientation="sideways")


def test_standard_error_is_std_over_root_n_and_the_count_for_one_percent():
    v = [1.0, 2.0, 3.0, 4.0]
    assert standard_error(v) == pytest.approx(np.std(v, ddof=1) / 2)
    assert replicates_for_standard_error(10.0, 100.0, 0.01) == 100
    assert replicates_for_standard_error(11.0, 100.0, 0.01) == 121
    with pytest.raises(ValueError):
        standard_error([1.0])


def test_validation_replicate_counts_are_a_parameter_and_need_two_runs():
    assert bs.PAPER_VALIDATION_RUNS == bs.ValidationRuns(drop=3, slide=3, roll=5)
    with pytest.raises(ValueError, match="roll"):
        bs.ValidationRuns(roll=1)


def test_validation_frame_reports_the_standard_error_of_every_mean():
    row = bs.ValidationRow("rolling_beet_steel", "rolling_friction", 0.05, None, 656.3, "mm",
                           (600.0, 700.0, 650.0, 660.0), 652.5, float(np.std([600, 700, 650, 660], ddof=1)),
                           float(np.std([600, 700, 650, 660], ddof=1)) / 2, 0.58)
    cal = bs.BeetSteelCalibration({}, 0.5, 0.75, 0.05, (row,))
    f = bs.validation_frame(cal).iloc[0]
    assert f.n_runs == 4
    assert f.standard_error == pytest.approx(row.std / 2, abs=1e-4)
    assert f.standard_error_pct == pytest.approx(100 * row.std / 2 / 656.3, abs=1e-4)


# ---- the committed studies ------------------------------------------------------------------
def orientation_study():
    return load_table("regenerated", "drop_study_orientation",
                      ("model", "restitution_x1", "n_runs", "rebound_height_mean_mm", "cv_pct",
                       "mean_over_e2H0", "com_speed_ratio_mean"))


def test_orientation_study_has_table2s_design_with_at_least_five_seeds_per_model():
    f = orientation_study()
    for model in drop.ORIENTATIONS:
        rows = f[f.model == model]
        assert sorted(rows.restitution_x1) == pytest.approx(sorted(bs.SWEEPS["table2"].design))
        assert (rows.n_runs >= 5).all()


def test_a_volume_equivalent_sphere_rebounds_to_nearly_e_squared_h0():
    """A sphere's centre-of-mass speed ratio is the input e (single Hertz–Tsuji contact),
    so its lowest point rises to about e²·H0 (less the lift during the contact)."""
    s = orientation_study()
    s = s[s.model == "sphere"]
    assert np.allclose(s.com_speed_ratio_mean, s.restitution_x1, rtol=0.03)
    assert ((s.mean_over_e2H0 > (1 - 0.03) ** 2) & (s.mean_over_e2H0 <= 1.0)).all()


def test_the_bench_spread_lies_between_the_default_and_the_uniform_orientation_model():
    """Bench at 450 mm: 108.84 ± 33.08 mm, CV 30.4 % (Section 2.2.1, 30 drops).  With 20
    seeds the default (principal frame + 10°) spreads less at every e, uniform SO(3) more."""
    bench_cv = 100 * 33.08 / 108.84
    f = orientation_study()
    assert (f[f.model == "principal"].cv_pct < bench_cv).all()
    assert (f[f.model == "uniform"].cv_pct > bench_cv).all()


def roll_study():
    return load_table("regenerated", "roll_study_replicates",
                      ("rolling_friction", "seed", "seed_block", "rolling_distance_mm", "joint_y_mm"))


def test_rolling_spread_is_the_same_for_both_seed_blocks_and_both_rolling_frictions():
    """The validation's 120 mm (seeds 1000–1004) and the sweep's 29 mm (seeds 0–4) are
    5-run estimates of one spread: over 40 seeds per group the variances do not differ
    (Levene's test, 5 % level)."""
    f = roll_study()
    groups = [g.rolling_distance_mm.to_numpy() for _, g in f.groupby(["rolling_friction", "seed_block"])]
    assert len(groups) == 4 and all(len(g) >= 20 for g in groups)
    assert stats.levene(*groups).pvalue > 0.05


def test_rolling_distance_is_set_by_where_the_root_crosses_the_joint():
    """A root that veers on the slope crosses the joint further to the side and stops at a
    smaller x: L and the lateral crossing point are strongly anti-correlated."""
    f = roll_study()
    for _, g in f.groupby("rolling_friction"):
        assert np.corrcoef(g.rolling_distance_mm, g.joint_y_mm)[0, 1] < -0.8
