"""The unloading design against the pile rule declared before its study ran (issue 6
item 5; reference/paper/NOTES.md, "Studies with the analytic cylinder"; rows in
reference/regenerated/unloading_study.csv).  The rule looks at the heap's shape, never
at its angle: (i) height >= 3 equivalent beet diameters, (ii) at most 10 % lone beets,
(iv) every beet has left the container."""

import pandas as pd
import pytest

from beetdem.experiments.unloading import unloading_params
from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper


@pytest.fixture(scope="module")
def study():
    return pd.read_csv(reference_dir("regenerated") / "unloading_study.csv")


def is_pile(runs: pd.DataFrame) -> bool:
    """The declared rule on the mean over seeds (criteria i, ii and iv)."""
    return bool(runs.pile_height_diameters.mean() >= 3.0
                and (runs.detached_beets / runs.n_beets).mean() <= 0.10
                and runs.retained_beets.max() == 0)


def test_the_rule_reads_the_shape_of_the_heap():
    ok = pd.DataFrame(dict(pile_height_diameters=[4.0, 4.2], detached_beets=[20, 22], n_beets=[250, 250],
                           retained_beets=[0, 0]))
    assert is_pile(ok)
    assert not is_pile(ok.assign(pile_height_diameters=[2.8, 2.9]))
    assert not is_pile(ok.assign(detached_beets=[40, 45]))
    assert not is_pile(ok.assign(retained_beets=[0, 3]))


def test_the_study_tried_each_declared_release_height_with_three_seeds(study):
    runs = study[study.study == "release-height"]
    assert sorted(set(runs.release_height_mm)) == [200, 400, 800]
    assert runs.groupby("release_height_mm").size().min() >= 3


def _candidate(runs: pd.DataFrame, n_beets, radius_mm, height_mm, door_mm_s, floor) -> pd.DataFrame:
    return runs[(runs.n_beets == n_beets) & (runs.container_radius_mm.round(3) == radius_mm)
                & (runs.release_height_mm.round(3) == height_mm) & (runs.door_speed_mm_s.round(3) == door_mm_s)
                & (runs.floor.fillna("steel") == floor)]


def _design(p) -> tuple:
    return (p.n_beets, round(p.container_radius * 1e3, 3), round(p.release_height * 1e3, 3),
            round(p.door_speed * 1e3, 3), p.floor)


def test_the_earlier_250_beet_design_forms_no_pile_and_stays_reachable(study):
    """The full default before the third study (250 beets, 0.45 m, 0.8 m, steel) failed the
    rule (2.9 d high, 22 % lone beets); it is kept as SMALL_DESIGN."""
    from beetdem.experiments.unloading import SMALL_DESIGN

    p = unloading_params("full", **SMALL_DESIGN)
    assert _design(p) == (250, 450, 800, 500, "steel")
    runs = _candidate(study[study.study == "release-height"], *_design(p))
    assert len(runs) >= 3
    assert not is_pile(runs)


def test_the_floor_is_steel_by_default_or_a_beet_ground_stand_in():
    from beetdem.experiments.unloading import build_scene

    assert unloading_params("full").floor == "steel"
    scene, _, _ = build_scene(unloading_params("quick", floor="beet", n_beets=12))
    assert scene.walls[0].name == "floor" and scene.walls[0].material == "beet"
    with pytest.raises(ValueError, match="floor must be one of"):
        unloading_params("full", floor="soil")


def test_the_default_design_follows_the_beet_floor_study_by_its_declared_rule(study):
    """Second study (NOTES.md, declared before its runs): candidates in order (beet floor,
    0.8 m), (beet floor, 0.4 m); the first that forms a pile by the rule becomes the
    default; if none does, the default stays the steel floor at 0.8 m."""
    runs = study[study.study == "floor-beet"]
    passing = None
    for height in (800, 400):
        cand = runs[runs.release_height_mm == height]
        assert len(cand) >= 3, f"candidate {height} mm has {len(cand)} runs"
        if passing is None and is_pile(cand):
            passing = height
    p = unloading_params("full")
    if passing is None:
        assert (p.floor, p.release_height) == ("steel", 0.8)
    else:
        assert (p.floor, p.release_height) == ("beet", passing / 1e3)


THIRD_STUDY = (  # NOTES.md, "Third unloading study", declared in commit 6c155b8 before its runs
    ("U4", 1000, 650, 800, 500, "steel"),
    ("U5", 1000, 650, 800, 500, "beet"),
    ("U6", 1000, 650, 600, 500, "beet"),
    ("U7", 1000, 650, 1200, 500, "beet"),
)


def test_the_default_design_is_the_first_many_beets_candidate_that_forms_a_pile(study):
    """Third study: candidates U4..U7 in their declared order, seeds 0-2 each, until one
    forms a pile by the rule; that one is the full default.  If none does, the default
    stays the 250-beet design."""
    runs = study[study.study == "many-beets"]
    assert len(runs) >= 3
    declared = [c for _, *c in THIRD_STUDY]
    assert sum(len(_candidate(runs, *c)) for c in declared) == len(runs), "a run outside the declared candidates"
    first = None
    for name, *c in THIRD_STUDY:
        cand = _candidate(runs, *c)
        assert {0, 1, 2} <= set(cand.seed), f"candidate {name} lacks seeds 0-2: {sorted(cand.seed)}"
        if is_pile(cand):
            first = tuple(c)
            break
    default = _design(unloading_params("full"))
    if first is None:
        assert default == (250, 450, 800, 500, "steel")
    else:
        assert default == first
        later = declared[declared.index(list(first)) + 1:]
        assert all(len(_candidate(runs, *c)) == 0 for c in later), "candidates after the first pile were run"


def test_the_many_beets_study_checked_criterion_iii_with_three_seeds(study):
    """(iii) for U4: the same design with 1400 beets, seeds 0-2 (NOTES.md, third study)."""
    runs = _candidate(study[study.study == "many-beets-n-check"], 1400, 650, 800, 500, "steel")
    assert {0, 1, 2} <= set(runs.seed)


@pytest.mark.xfail(strict=True, reason="criterion (iii) failed for U4: 1000 -> 1400 beets raised the angle by "
                                        "3.95 deg (2 SE 0.89 deg); the default heap is a pile by the shape rule "
                                        "but its angle is not converged in the number of beets (NOTES.md)")
def test_the_default_design_angle_is_insensitive_to_more_beets(study):
    p = unloading_params("full")
    a = _candidate(study[study.study == "many-beets"], *_design(p)).angle_deg
    b = _candidate(study[study.study == "many-beets-n-check"], 1400, *_design(p)[1:]).angle_deg
    assert len(a) >= 3 and len(b) >= 3
    se = lambda x: x.std(ddof=1) / len(x) ** 0.5  # noqa: E731
    delta, se_delta = b.mean() - a.mean(), (se(a) ** 2 + se(b) ** 2) ** 0.5
    assert abs(delta) < max(0.5, 2 * se_delta)


FOURTH_STUDY = (2500, 870, 800, 500, "steel")  # NOTES.md, "Fourth unloading study", declared in 4b6c130


def test_the_fourth_study_recorded_its_failed_timing_run_and_wrote_no_row(study):
    """Fourth study (convergence in the number of beets, U4 with 2500 beets in r = 0.87 m):
    its declared timing run (seed 0) failed in the angle measurement after ~11 CPU-min (a body
    ejected ~hundreds of km), over the declared 540 CPU-s, so the study stopped after it.  The
    CSV holds no row of it, the sidecar records the attempt, and no default was changed."""
    import json

    assert len(study[study.study == "many-beets-2500"]) == 0
    meta = json.loads((reference_dir("regenerated") / "unloading_study.meta.json").read_text())
    tries = [r for r in meta["runs"] if "--study many-beets-2500" in r["command"]]
    assert len(tries) == 1
    t = tries[0]
    assert t["rows_appended"] == 0 and t["status"].startswith("FAILED")
    assert "--n-beets 2500 --radius-mm 870 --heights 800 --floor steel --seeds 0 " in t["command"]
    assert _design(unloading_params("full")) == (1000, 650, 800, 500, "steel")


@pytest.mark.xfail(strict=True, reason="fourth unloading study: the 2500-beet seed-0 run blew up (its bottom "
                                        "beets' contacts outgrew the step under the 3.4 m column: diagnosed in "
                                        "session 6; the stability guard now stops it at t = 1.30 s), so seeds "
                                        "0-2 do not exist and 1400 -> 2500 beets is unchecked (NOTES.md)")
def test_the_fourth_study_has_its_declared_three_seeds(study):
    runs = _candidate(study[study.study == "many-beets-2500"], *FOURTH_STUDY)
    assert set(runs.seed) == {0, 1, 2}


FIFTH_STUDY = "step-halved"   # NOTES.md, "Fifth unloading study", declared before its runs


def _halved(study, n_beets, radius_mm):
    runs = _candidate(study[study.study == FIFTH_STUDY], n_beets, radius_mm, 800, 500, "steel")
    assert set(runs.seed) == {0, 1, 2} and (runs.dt_fraction == 0.1).all()
    return runs


def _insensitive(a: pd.Series, b: pd.Series) -> bool:
    """The declared rule of criterion (iii): |Δ| < max(0.5°, 2·SE_Δ)."""
    se = lambda x: x.std(ddof=1) / len(x) ** 0.5  # noqa: E731
    return abs(b.mean() - a.mean()) < max(0.5, 2 * (se(a) ** 2 + se(b) ** 2) ** 0.5)


def test_the_fifth_study_ran_its_declared_runs_and_the_guard_let_them_finish(study):
    """Both designs at dt_fraction 0.1, seeds 0-2 (the 2500-beet column stops at the default
    step: the stability guard)."""
    assert len(_halved(study, 1400, 650)) == 3 and len(_halved(study, 2500, 870)) == 3


def test_halving_the_step_leaves_the_1400_beet_angle_unchanged(study):
    at_default = _candidate(study[study.study == "many-beets-n-check"], 1400, 650, 800, 500, "steel")
    assert _insensitive(at_default.angle_deg, _halved(study, 1400, 650).angle_deg)


@pytest.mark.xfail(strict=True, reason="fifth unloading study: 1400 -> 2500 beets at dt_fraction 0.1 raised "
                                        "the angle 19.98 -> 28.79 deg (SE 0.28, 0.46): the unloading angle is "
                                        "still far from converged in the number of beets (NOTES.md)")
def test_more_beets_at_the_halved_step_leave_the_angle_unchanged(study):
    assert _insensitive(_halved(study, 1400, 650).angle_deg, _halved(study, 2500, 870).angle_deg)


@pytest.mark.xfail(strict=True, reason="fifth unloading study: 2, 14 and 20 of the 2500 beets stayed in the "
                                        "container at the end, so the 2500-beet heap fails "
                                        "criterion (iv) although it meets (i) and (ii) (NOTES.md)")
def test_the_2500_beet_heap_is_a_pile_by_the_declared_rule(study):
    assert is_pile(_halved(study, 2500, 870))


def test_the_2500_beet_heap_meets_the_height_and_lone_beet_criteria(study):
    runs = _halved(study, 2500, 870)
    assert runs.pile_height_diameters.mean() >= 3.0
    assert (runs.detached_beets / runs.n_beets).mean() <= 0.10


SIXTH_STUDY = "larger-heap"   # NOTES.md, "Sixth unloading study", declared before its runs


def _at_halved_step(study, name, n_beets, radius_mm, height_mm, seeds=(0, 1, 2)):
    """The rows of one declared design of the sixth to ninth studies (steel floor, door
    0.5 m/s, dt_fraction 0.1), checked to hold exactly the declared seeds."""
    runs = _candidate(study[study.study == name], n_beets, radius_mm, height_mm, 500, "steel")
    assert set(runs.seed) == set(seeds) and (runs.dt_fraction == 0.1).all()
    return runs


def _larger(study):
    return _at_halved_step(study, SIXTH_STUDY, 4500, 1170, 800)


def test_the_sixth_study_ran_its_declared_runs(study):
    assert len(_larger(study)) == 3


@pytest.mark.xfail(strict=True, reason="sixth unloading study: 2500 -> 4500 beets raised the angle "
                                        "28.79 -> 33.32 deg (SE 0.46, 0.27): still not converged (NOTES.md)")
def test_more_beets_again_leave_the_angle_unchanged(study):
    assert _insensitive(_halved(study, 2500, 870).angle_deg, _larger(study).angle_deg)


@pytest.mark.xfail(strict=True, reason="sixth unloading study: 591-636 of the 4500 beets stayed in the "
                                        "container: the heap grows into the container bottom at 0.8 m, "
                                        "so it fails criterion (iv) (NOTES.md)")
def test_the_4500_beet_heap_is_a_pile_by_the_declared_rule(study):
    assert is_pile(_larger(study))


def test_the_4500_beet_heap_meets_the_height_and_lone_beet_criteria(study):
    runs = _larger(study)
    assert runs.pile_height_diameters.mean() >= 3.0
    assert (runs.detached_beets / runs.n_beets).mean() <= 0.10


def test_the_4500_beet_heap_holds_more_than_a_tenth_of_the_load_in_the_container(study):
    """What (iv)'s failure is: not a few stragglers, as at 2500 beets, but the load above a heap
    that has reached the container bottom."""
    runs = _larger(study)
    assert (runs.retained_beets / runs.n_beets).min() > 0.10


SEVENTH_STUDY = "larger-heap-high-release"   # NOTES.md, "Seventh unloading study", declared before its runs


def _high_release(study):
    return _at_halved_step(study, SEVENTH_STUDY, 4500, 1170, 1600)


def test_the_4500_beet_heap_released_from_1_6_m_is_a_pile_by_the_declared_rule(study):
    assert is_pile(_high_release(study))


@pytest.mark.xfail(strict=True, reason="seventh unloading study: released from 1.6 m instead of 0.8 m the "
                                        "4500-beet heap stands at 22.65 deg instead of 33.32 deg (SE 0.28, "
                                        "0.27): the release height sets this test's angle (NOTES.md)")
def test_the_release_height_leaves_the_4500_beet_angle_unchanged(study):
    assert _insensitive(_larger(study).angle_deg, _high_release(study).angle_deg)


EIGHTH_STUDY = "free-pile-size"   # NOTES.md, "Eighth unloading study", declared before its runs


def test_the_2500_beet_heap_released_from_1_6_m_is_a_pile_by_the_declared_rule(study):
    assert is_pile(_at_halved_step(study, EIGHTH_STUDY, 2500, 870, 1600))


@pytest.mark.xfail(strict=True, reason="eighth unloading study: from 1.6 m, 2500 -> 4500 beets raised the "
                                        "angle 17.90 -> 22.65 deg (SE 0.68, 0.28): the free pile is not "
                                        "converged in its size (NOTES.md)")
def test_more_beets_leave_the_free_pile_angle_from_1_6_m_unchanged(study):
    small = _at_halved_step(study, EIGHTH_STUDY, 2500, 870, 1600)
    assert _insensitive(small.angle_deg, _high_release(study).angle_deg)


NINTH_STUDY = "optimum-free-pile"   # NOTES.md, "Ninth unloading study", declared before its runs


def test_the_eq10_optimum_unloaded_as_a_free_4500_beet_pile_is_a_pile_and_misses_the_field_angle(study):
    """Reported, not adopted: 27.27 deg, 14 % below 31.76 (the committed U4 validation: 29.5 %)."""
    runs = _at_halved_step(study, NINTH_STUDY, 4500, 1170, 1600, seeds=(3001, 3002, 3003))
    assert (runs.restitution == 0.8).all() and (runs.static_friction == 1.084).all()
    assert is_pile(runs)
    assert abs(runs.angle_deg.mean() - 31.76) / 31.76 > 0.02
