"""More verification piles at a committed set's Eq. 10 optimum (``optimum_more_runs.csv`` in the
set's folder; NOTES.md, "More verification runs at the two-pile set's Eq. 10 optimum", declared
2026-12-22 01:55 UTC, and "... at the ten-pile set's Eq. 10 optimum", declared 06:06 UTC, each before
any of its runs): the declared design, and the declared readings (a) and (b), for each set whose
study is committed."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_beet as bb
from beetdem.experiments.repose import repose_params, with_beet_beet
from beetdem.materials import Interaction
from beetdem.reference import load_table, reference_dir
from tests.paper.committed_sets import set_meta

MEASURED = 31.41
SETS = ("regenerated/large_ccd2", "regenerated/large_ccd10")
# readings that fail, with their numbers (strict xfails); a set's study runs plain until read
KNOWN_FAILURES = {
    ("regenerated/large_ccd2", "within_one_percent"):
        "15 piles at (0.266, 0.634, 0.023): 30.80 deg, sd 1.13, SE 0.29 (0.92 %); 95 % interval "
        "30.18-31.43 deg, i.e. -3.9 % to +0.05 % of 31.41: consistent with the measured angle, but not "
        "shown within 1 % (the three committed runs alone read 31.18 deg, 0.75 %)",
}
# seeds named in a declaration itself (the ten-pile one names the rule only: the committed runs' largest + 1 …)
DECLARED_SEEDS = {"regenerated/large_ccd2": list(range(2004, 2016))}
pytestmark = pytest.mark.paper


@pytest.fixture(params=SETS, ids=lambda s: s.split("/")[-1])
def study_set(request):
    """A set whose more-verification study is committed (skipped until it is)."""
    if not (reference_dir(request.param) / "optimum_more_runs.csv").is_file():
        pytest.skip(f"{request.param}: the study's piles are not committed yet (NOTES.md)")
    return request.param


def _known(request, study, reading):
    reason = KNOWN_FAILURES.get((study, reading))
    if reason is not None:
        request.applymarker(pytest.mark.xfail(strict=True, reason=reason))


def _committed(study):
    opt = load_table(study, "beet_beet_optimum")
    return opt[opt["set"] == "eq10_optimum"]


def _all_angles(study) -> np.ndarray:
    new = load_table(study, "optimum_more_runs")
    return np.concatenate([_committed(study).simulated_angle_deg.to_numpy(),
                           new.simulated_angle_deg.to_numpy()])


def _interval(angles, level=0.95):
    n = len(angles)
    se = angles.std(ddof=1) / np.sqrt(n)
    half = stats.t.ppf(0.5 + level / 2, n - 1) * se
    return angles.mean() - half, angles.mean() + half


def test_the_study_is_the_declared_design(study_set):
    meta, new = set_meta(study_set, "optimum_more_runs"), load_table(study_set, "optimum_more_runs")
    committed = _committed(study_set)
    point = committed[["restitution", "static_friction", "rolling_friction"]].to_numpy(float)[0]
    assert np.allclose(meta["point"], point) and np.allclose(
        new[["restitution", "static_friction", "rolling_friction"]].to_numpy(float), point)
    first = max(committed.seed) + 1
    assert meta["seeds"] == list(range(first, first + 12)) == DECLARED_SEEDS.get(study_set, meta["seeds"])
    assert meta["committed_runs_seeds"] == sorted(int(v) for v in committed.seed)
    assert list(new.seed) == meta["finished_seeds"] == meta["seeds"][:len(new)]
    assert set(meta["not_run_seeds"]) == set(meta["seeds"]) - set(new.seed)
    assert len(new) >= 2, "fewer than two new piles: no reading"
    t7 = set_meta(study_set, "table7")
    assert meta["code_version"] == t7["code_version"] and meta["fidelity"] == t7["fidelity"] == "large"
    assert meta["beet_steel"] == {k: t7["beet_steel"][k] for k in meta["beet_steel"]}


def test_the_ten_pile_study_reads_only_when_all_twelve_piles_are_finished():
    """The ten-pile study's declaration: all twelve piles, no clock cut (the two-pile study had
    one, declared with it)."""
    study = "regenerated/large_ccd10"
    if not (reference_dir(study) / "optimum_more_runs.csv").is_file():
        pytest.skip("the ten-pile study's piles are not committed yet")
    meta = set_meta(study, "optimum_more_runs")
    assert meta["not_run_seeds"] == [] and len(meta["finished_seeds"]) == 12
    assert meta["latest_start_utc"] is None


def test_the_calibrated_point_is_consistent_with_the_measured_angle(study_set):
    """Reading (a): the 95 % t-interval of every pile at the optimum contains 31.41 deg."""
    lo, hi = _interval(_all_angles(study_set))
    assert lo < MEASURED < hi, (lo, hi)


def test_the_calibrated_point_reproduces_the_measured_angle_within_one_percent(request, study_set):
    """Reading (a), the claim: the whole 95 % interval lies within 1 % of 31.41 deg."""
    _known(request, study_set, "within_one_percent")
    lo, hi = _interval(_all_angles(study_set))
    assert 0.99 * MEASURED < lo and hi < 1.01 * MEASURED, (lo, hi)


def test_the_three_committed_runs_are_not_an_unusual_draw(study_set):
    """Reading (b): Welch's t test, committed three against the new piles, two-sided 5 %."""
    new = load_table(study_set, "optimum_more_runs").simulated_angle_deg.to_numpy()
    p = stats.ttest_ind(_committed(study_set).simulated_angle_deg.to_numpy(), new, equal_var=False).pvalue
    assert p > 0.05, p


def test_the_script_refuses_a_set_without_a_declared_study(tmp_path):
    path = Path(__file__).resolve().parents[2] / "scripts" / "more_verification_runs.py"
    spec = importlib.util.spec_from_file_location("more_verification_runs", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    with pytest.raises(SystemExit) as stop:
        script.main([str(tmp_path / "large"), "--runs", "1"])
    assert stop.value.code == 2
    assert {Path(s).name for s in SETS} <= set(script.STUDIES)


@pytest.mark.slow
def test_the_first_new_pile_is_reproduced_by_the_current_code(study_set):
    new = load_table(study_set, "optimum_more_runs").iloc[0]
    s = set_meta(study_set, "table7")["beet_steel"]
    base = repose_params("large", beet_steel=Interaction(s["restitution"], s["static_friction"],
                                                         s["rolling_friction"]))
    p = with_beet_beet(base, new.restitution, new.static_friction, new.rolling_friction, seed=int(new.seed))
    run = bb.repose_run(p)
    assert run.dt_fraction == pytest.approx(new.dt_fraction)
    assert run.angle_deg == pytest.approx(new.simulated_angle_deg, abs=2e-3)
