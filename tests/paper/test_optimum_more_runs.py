"""More verification piles at the two-pile set's Eq. 10 optimum
(reference/regenerated/large_ccd2/optimum_more_runs.csv; NOTES.md, "More verification runs at
the two-pile set's Eq. 10 optimum", declared 2026-12-22 01:55 UTC before any of its runs):
the declared design, and the declared readings (a) and (b)."""

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_beet as bb
from beetdem.experiments.repose import repose_params, with_beet_beet
from beetdem.materials import Interaction
from beetdem.reference import load_table, reference_dir
from tests.paper.committed_sets import set_meta

CCD2 = "regenerated/large_ccd2"
MEASURED = 31.41
pytestmark = [pytest.mark.paper, pytest.mark.skipif(
    not (reference_dir(CCD2) / "optimum_more_runs.csv").is_file(),
    reason="the study's piles are not committed yet (NOTES.md, \"More verification runs\")")]


def _meta(name):
    return set_meta(CCD2, name)


def _committed():
    opt = load_table(CCD2, "beet_beet_optimum")
    return opt[opt["set"] == "eq10_optimum"]


def _all_angles() -> np.ndarray:
    new = load_table(CCD2, "optimum_more_runs")
    return np.concatenate([_committed().simulated_angle_deg.to_numpy(), new.simulated_angle_deg.to_numpy()])


def _interval(angles, level=0.95):
    n = len(angles)
    se = angles.std(ddof=1) / np.sqrt(n)
    half = stats.t.ppf(0.5 + level / 2, n - 1) * se
    return angles.mean() - half, angles.mean() + half


def test_the_study_is_the_declared_design():
    meta, new, committed = _meta("optimum_more_runs"), load_table(CCD2, "optimum_more_runs"), _committed()
    point = committed[["restitution", "static_friction", "rolling_friction"]].to_numpy(float)[0]
    assert np.allclose(meta["point"], point) and np.allclose(
        new[["restitution", "static_friction", "rolling_friction"]].to_numpy(float), point)
    assert meta["seeds"] == list(range(2004, 2016)) and meta["committed_runs_seeds"] == [2001, 2002, 2003]
    assert list(new.seed) == meta["finished_seeds"] == meta["seeds"][:len(new)]
    assert set(meta["not_run_seeds"]) == set(meta["seeds"]) - set(new.seed)
    assert len(new) >= 2, "fewer than two new piles: no reading"
    t7 = _meta("table7")
    assert meta["code_version"] == t7["code_version"] and meta["fidelity"] == t7["fidelity"] == "large"
    assert meta["beet_steel"] == {k: t7["beet_steel"][k] for k in meta["beet_steel"]}


def test_the_calibrated_point_is_consistent_with_the_measured_angle():
    """Reading (a): the 95 % t-interval of every pile at the optimum contains 31.41 deg."""
    lo, hi = _interval(_all_angles())
    assert lo < MEASURED < hi, (lo, hi)


@pytest.mark.xfail(strict=True, reason="15 piles at (0.266, 0.634, 0.023): 30.80 deg, sd 1.13, SE 0.29 (0.92 %); "
                   "95 % interval 30.18-31.43 deg, i.e. -3.9 % to +0.05 % of 31.41: consistent with the measured "
                   "angle, but not shown within 1 % (the three committed runs alone read 31.18 deg, 0.75 %)")
def test_the_calibrated_point_reproduces_the_measured_angle_within_one_percent():
    """Reading (a), the claim: the whole 95 % interval lies within 1 % of 31.41 deg."""
    lo, hi = _interval(_all_angles())
    assert 0.99 * MEASURED < lo and hi < 1.01 * MEASURED, (lo, hi)


def test_the_three_committed_runs_are_not_an_unusual_draw():
    """Reading (b): Welch's t test, committed three against the new piles, two-sided 5 %."""
    new = load_table(CCD2, "optimum_more_runs").simulated_angle_deg.to_numpy()
    p = stats.ttest_ind(_committed().simulated_angle_deg.to_numpy(), new, equal_var=False).pvalue
    assert p > 0.05, p


@pytest.mark.slow
def test_the_first_new_pile_is_reproduced_by_the_current_code():
    new = load_table(CCD2, "optimum_more_runs").iloc[0]
    s = _meta("table7")["beet_steel"]
    base = repose_params("large", beet_steel=Interaction(s["restitution"], s["static_friction"],
                                                         s["rolling_friction"]))
    p = with_beet_beet(base, new.restitution, new.static_friction, new.rolling_friction, seed=int(new.seed))
    run = bb.repose_run(p)
    assert run.dt_fraction == pytest.approx(new.dt_fraction)
    assert run.angle_deg == pytest.approx(new.simulated_angle_deg, abs=2e-3)
