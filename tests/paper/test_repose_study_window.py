"""The lift-speed and radius comparisons repeated in the window the runs now measure in
(reference/paper/NOTES.md, "Lift speed and radius in the window in root diameters"): beetdem's
CCD centre of session 9 (0.80, 1.00, 0.13), 10 seeds per point, rows in
reference/regenerated/repose_study_lift_s10.csv.  With 10 seeds the rule's 2·SE_Δ is a few
degrees: a pass says no difference was detected, not that the angle is converged to 0.5°."""

import numpy as np
import pandas as pd
import pytest

from beetdem.experiments.repose import repose_params
from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper

REGEN = reference_dir("regenerated")


@pytest.fixture(scope="module")
def study():
    return pd.read_csv(REGEN / "repose_study_lift_s10.csv")


def _angles(study, speed_mm_s, radius_mm=450.0):
    g = study[(study.lift_speed_mm_s == speed_mm_s) & (study.cylinder_radius_mm == radius_mm)
              & (study.n_beets == 250)]
    assert len(g) == 10, f"{len(g)} seeds at {speed_mm_s} mm/s, {radius_mm} mm"
    return g.sort_values("seed").angle_deg.to_numpy(float)


def insensitive(a, b) -> bool:
    """|Δ| < max(0.5°, 2·SE_Δ) (the lift study's rule)."""
    se = np.hypot(a.std(ddof=1) / np.sqrt(len(a)), b.std(ddof=1) / np.sqrt(len(b)))
    return abs(b.mean() - a.mean()) < max(0.5, 2.0 * se)


def test_the_50_mm_s_runs_repeat_the_pile_profile_studys_reading(study):
    prof = pd.read_csv(REGEN / "pile_profile_study.csv")
    prof = prof[prof.n_beets == 250].sort_values("seed")
    np.testing.assert_allclose(_angles(study, 50.0), prof.absolute_deg.to_numpy(float), atol=1e-3)


@pytest.mark.xfail(strict=True, reason=(
    "in the window in root diameters 100 -> 50 mm/s reads +0.68 deg (2·SE_Δ 3.78 deg; paired "
    "+0.68 ± 2.35) and 50 -> 25 mm/s +0.43 deg (3.91; paired +0.43 ± 1.08): the rule now picks "
    "100 mm/s, the default stays 50 mm/s as declared (a change means another full regeneration); "
    "NOTES.md, 'Lift speed and radius in the window in root diameters'"))
def test_default_lift_speed_is_the_fastest_whose_halving_is_insensitive(study):
    chosen = None
    for v in (100.0, 50.0):
        if insensitive(_angles(study, v), _angles(study, v / 2)):
            chosen = v
            break
    assert chosen == pytest.approx(repose_params("full").lift_speed * 1e3)


def test_a_wider_cylinder_leaves_the_angle_unchanged(study):
    """By the declared (unpaired) rule: +3.22° against 2·SE_Δ = 3.59°.  Paired by seed the
    difference is +3.22 ± 0.99°, so a wider cylinder probably reads steeper; NOTES.md says so."""
    assert insensitive(_angles(study, 50.0), _angles(study, 50.0, radius_mm=550.0))


def test_quick_fidelity_reads_as_full_by_the_rule(study):
    """Quick (200 beets, 0.40 m) against full: −2.98° against 2·SE_Δ = 3.76° (paired −2.98 ±
    1.92°): no difference detected at 10 seeds, not a shown absence of one (NOTES.md)."""
    quick = study[study.fidelity == "quick"]
    assert len(quick) == 10 and set(quick.n_beets) == {repose_params("quick").n_beets}
    assert insensitive(_angles(study, 50.0), quick.sort_values("seed").angle_deg.to_numpy(float))
