"""The six-piles-per-run CCD study (bench/ccd_piles_study.py; reference/paper/NOTES.md, "Six
piles per CCD run"): the full-fidelity Table 7 of session 9 with three more piles per run.  That
Table 7 was read with the 15–85 % window alone; it is kept, with its Table 8, in
reference/regenerated/fraction_window/ since the tables were regenerated with the window in root
diameters (session 10).  These tests check that the stored study is what it says it is — that
Table 7's runs extended, its ANOVA the one its run means give — not any value of it."""

import json

import numpy as np
import pandas as pd
import pytest

from beetdem.calibrate.beet_beet import CODED, anova_table, pile_seeds
from beetdem.reference import reference_dir
from beetdem.stats import fit_quadratic_surface, relative_error_pct

pytestmark = pytest.mark.paper

REGEN = reference_dir("regenerated")


@pytest.fixture(scope="module")
def study():
    return pd.read_csv(REGEN / "ccd_six_piles.csv")


def _piles(frame):
    return [[float(v) for v in str(s).split(";")] for s in frame.pile_angles_deg]


def test_the_study_extends_every_run_of_table7_by_three_new_piles(study):
    t7 = pd.read_csv(REGEN / "fraction_window" / "table7.csv")
    assert len(study) == len(t7) == 23
    for col in ("no", *(f"{c}_coded" for c in CODED), "restitution", "static_friction",
                "rolling_friction", "seed"):
        assert np.array_equal(study[col].to_numpy(), t7[col].to_numpy()), col
    assert set(study.piles) == {6}
    for new, old in zip(_piles(study), _piles(t7)):
        assert len(new) == 6 and new[:3] == old


def test_its_run_means_and_errors_follow_from_the_piles(study):
    means = np.array([np.mean(p) for p in _piles(study)])
    assert np.allclose(study.simulated_angle_deg, means, atol=1e-4)
    assert np.allclose(study.relative_error_Y_pct, relative_error_pct(means, 31.41), atol=1e-3)


def test_its_anova_is_the_one_its_run_means_give(study):
    stored = pd.read_csv(REGEN / "ccd_six_piles_anova.csv")
    coded = study[[f"{c}_coded" for c in CODED]].to_numpy()
    for model, col in (("Y_pct", "relative_error_Y_pct"), ("angle_deg", "simulated_angle_deg")):
        a = anova_table(fit_quadratic_surface(coded, study[col].to_numpy(), CODED)).set_index("source")
        s = stored[stored.model == model].set_index("source")
        for src in ("Model", "Lack of fit", "Pure error", "Residual"):
            assert s.loc[src, "sum_of_squares"] == pytest.approx(a.loc[src, "sum_of_squares"], rel=1e-4)
        for src in ("Model", "Lack of fit"):
            assert s.loc[src, "p_value"] == pytest.approx(a.loc[src, "p_value"], rel=1e-3, abs=1e-6)


def test_the_new_piles_have_the_seeds_the_pipeline_gives_them(study):
    for seed, seeds in zip(study.seed, study.seeds):
        assert [int(v) for v in seeds.split(";")] == pile_seeds(int(seed), 6)


def test_a_committed_pile_was_reproduced_by_the_code_that_made_the_new_ones():
    meta = json.loads((REGEN / "ccd_six_piles.meta.json").read_text())
    assert meta["piles_per_run"] == 6 and meta["committed_piles_per_run"] == 3
    assert meta["new_piles"] == 23 * 3
    assert meta["check"]["same_to_4_decimals"], meta["check"]
