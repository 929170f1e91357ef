"""The cylinder-lifting defaults follow from the recorded insensitivity study by the rule
declared before it ran (issue 6 item 1; reference/paper/NOTES.md, "Studies with the
analytic cylinder" for the rule, "Lift study refreshed at the current code" for the study
these tests read: 25 seeds per point at beetdem's CCD centre, rows in
reference/regenerated/repose_study_lift_s9.csv; the first, five-seed study stays in
repose_study_lift.csv).

Both studies were measured with the 15–85 % window alone, before the window in root diameters
(session 10; NOTES.md, "Why the angle grows with the pile"); their rows are the record of that
rule and are not re-measured.  The growth with the number of beets they show is mostly that
window's; under the present window see tests/paper/test_pile_profile_study.py."""

import numpy as np
import pandas as pd
import pytest

from beetdem.experiments.repose import repose_params
from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper

FULL = dict(fidelity="full", cylinder_wall="analytic")


@pytest.fixture(scope="module")
def study():
    return pd.read_csv(reference_dir("regenerated") / "repose_study_lift_s9.csv")


def _point(study, **sel):
    g = study
    for k, v in sel.items():
        g = g[g[k] == v]
    a = g.angle_deg.to_numpy(float)
    assert len(a) >= 3, f"fewer than 3 seeds at {sel}"
    return a.mean(), a.std(ddof=1) / np.sqrt(len(a))


def insensitive(p1, p2) -> bool:
    """The declared rule: |Δ| < max(0.5°, 2·SE_Δ), SE_Δ = √(SE₁² + SE₂²)."""
    (m1, s1), (m2, s2) = p1, p2
    return abs(m2 - m1) < max(0.5, 2.0 * np.hypot(s1, s2))


def test_the_rule_flags_a_difference_larger_than_its_noise():
    assert insensitive((30.0, 0.5), (31.0, 0.5))       # 1.0 < 2·0.71
    assert not insensitive((30.0, 0.2), (31.0, 0.2))   # 1.0 > 2·0.28
    assert insensitive((30.0, 0.05), (30.4, 0.05))     # 0.4 < 0.5


def test_default_lift_speed_is_the_fastest_whose_halving_is_insensitive(study):
    full = repose_params("full")
    speeds = sorted(set(study[(study.study == "lift-speed") & (study.n_beets == full.n_beets)].lift_speed_mm_s),
                    reverse=True)
    runs = study[study.study == "lift-speed"]
    sel = dict(FULL, n_beets=full.n_beets, cylinder_radius_mm=full.cylinder_radius * 1e3)
    chosen = None
    for v in speeds:
        if v / 2 in speeds and insensitive(_point(runs, **sel, lift_speed_mm_s=v),
                                           _point(runs, **sel, lift_speed_mm_s=v / 2)):
            chosen = v
            break
    assert chosen is not None, "no tried lift speed is insensitive to halving"
    assert full.lift_speed * 1e3 == pytest.approx(chosen)
    assert repose_params("quick").lift_speed == full.lift_speed


def _full_default_point(study):
    full = repose_params("full")
    return _point(study, **FULL, n_beets=full.n_beets, cylinder_radius_mm=full.cylinder_radius * 1e3,
                  lift_speed_mm_s=full.lift_speed * 1e3)


@pytest.mark.xfail(strict=True, reason=(
    "finding of the 25-seed study (NOTES.md, 'Lift study refreshed at the current code'): 400 beets "
    "read 35.86 ± 0.48° against 33.38 ± 0.72° with 250, +2.48° > 2·SE_Δ = 1.73°, so the angle still "
    "depends on the number of beets; the 250-beet default is kept this session (a larger pile "
    "means regenerating Tables 5–8, and 400-beet runs cost 55 s of CPU against 25 s)"))
def test_full_fidelity_number_of_beets_is_insensitive_at_that_speed(study):
    full = repose_params("full")
    more = study[(study.study == "n-beets") & (study.lift_speed_mm_s == full.lift_speed * 1e3)]
    assert len(more) >= 3
    assert set(more.n_beets) == {int(more.n_beets.iloc[0])} and more.n_beets.iloc[0] > full.n_beets
    assert insensitive(_full_default_point(study), _point(more, **FULL))


@pytest.mark.xfail(strict=True, reason=(
    "finding (NOTES.md, '600 beets — results'): 600 beets read 37.36 ± 0.50° against 400 beets' "
    "35.86 ± 0.48°, +1.51° > 2·SE_Δ = 1.38°: the angle keeps rising with the pile, no converged "
    "number of beets is known"))
def test_400_beets_are_insensitive_to_600(study):
    v = repose_params("full").lift_speed * 1e3
    n400 = study[(study.study == "n-beets") & (study.lift_speed_mm_s == v)]
    n600 = study[(study.study == "n-beets-600") & (study.lift_speed_mm_s == v)]
    assert set(n400.n_beets) == {400} and set(n600.n_beets) == {600}
    assert insensitive(_point(n400, **FULL), _point(n600, **FULL))


def test_full_fidelity_cylinder_radius_is_insensitive_at_that_speed(study):
    full = repose_params("full")
    wider = study[(study.study == "radius") & (study.lift_speed_mm_s == full.lift_speed * 1e3)]
    assert len(wider) >= 3
    assert wider.cylinder_radius_mm.iloc[0] > full.cylinder_radius * 1e3
    assert insensitive(_full_default_point(study), _point(wider, **FULL))


def test_a_full_fidelity_run_takes_at_most_two_minutes_of_one_core(study):
    full = repose_params("full")
    runs = study[(study.fidelity == "full") & (study.cylinder_wall == "analytic")
                 & (study.n_beets == full.n_beets) & (study.cylinder_radius_mm == full.cylinder_radius * 1e3)
                 & (study.lift_speed_mm_s == full.lift_speed * 1e3)]
    assert len(runs) >= 3 and runs.cpu_seconds.max() <= 120.0


def _quick_runs(study):
    quick = repose_params("quick")
    return study[(study.fidelity == "quick") & (study.n_beets == quick.n_beets)
                 & (study.cylinder_radius_mm == quick.cylinder_radius * 1e3)
                 & (study.lift_speed_mm_s == repose_params("full").lift_speed * 1e3)]


@pytest.mark.xfail(strict=True, reason=(
    "finding of the 25-seed study (NOTES.md, 'Lift study refreshed at the current code'): the quick "
    "pile (200 beets, 0.40 m) reads 30.95 ± 0.68° against full's 33.38 ± 0.72°, −2.43° > 2·SE_Δ = "
    "1.99°: quick fidelity is biased low, as a smaller pile (the angle rises with the number of beets)"))
def test_quick_fidelity_is_insensitive_against_full(study):
    assert insensitive(_full_default_point(study), _point(_quick_runs(study), cylinder_wall="analytic"))


def test_quick_fidelity_is_cheaper_than_full(study):
    full = repose_params("full")
    f = study[(study.study == "lift-speed") & (study.lift_speed_mm_s == full.lift_speed * 1e3)]
    q = _quick_runs(study)
    assert len(q) >= 3 and q.cpu_seconds.mean() < f.cpu_seconds.mean()
