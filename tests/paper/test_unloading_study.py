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


@pytest.mark.xfail(strict=True, reason="no declared candidate (release 0.8 / 0.4 / 0.2 m, 250 beets) forms a pile by "
                                        "the rule: 0.8 m is 2.9 d high with 22 % lone beets, 0.4 m has 16 % lone "
                                        "beets, 0.2 m leaves 60 % in the container (NOTES.md, unloading study)")
def test_the_default_unloading_design_forms_a_pile_by_the_declared_rule(study):
    p = unloading_params("full")
    runs = study[(study.study == "release-height") & (study.n_beets == p.n_beets)
                 & (study.container_radius_mm == p.container_radius * 1e3)
                 & (study.release_height_mm == p.release_height * 1e3)
                 & (study.door_speed_mm_s == p.door_speed * 1e3)]
    assert len(runs) >= 3
    assert is_pile(runs)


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
