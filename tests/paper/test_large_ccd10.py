"""The large set with ten piles per CCD run (reference/regenerated/large_ccd10/; NOTES.md,
"Large fidelity, ten piles per CCD run", declared 2026-12-22 03:07 UTC before any of its runs).
Written while the set runs, before any of its results exists, so that its readings are fixed in
code as well as in NOTES: readings (1), (4), (5) and (6) are the paper's claims, run on this set
by test_beet_beet_tables.py; here, that it is the declared design, reading (2) (the angle model,
which the set was sized for) and reading (3) (the centre means' spread).  When the set finishes,
a reading that fails becomes a strict xfail with its numbers; none is changed otherwise."""

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_beet as bb
from beetdem.reference import load_table, reference_dir
from beetdem.stats import fit_quadratic_surface
from beetdem.stats.anova import anova
from tests.paper.committed_sets import centre_runs, pile_angles, set_meta
from tests.paper.test_large_ccd10_records import CODE_VERSIONS, DECLARED_CODE_VERSION

CCD10, CCD2, LARGE = "regenerated/large_ccd10", "regenerated/large_ccd2", "regenerated/large"
PILES = 10
POOLED_ONE_PILE_SD = 1.62
"""deg: the pooled sd of one 1000-beet pile (NOTES.md, "Pile noise at 1000 beets, pooled")."""
pytestmark = [pytest.mark.paper, pytest.mark.skipif(
    not (reference_dir("regenerated") / "large_ccd10" / "table7.csv").is_file(),
    reason="the ten-pile CCD set is not finished yet (NOTES.md, \"ten piles per CCD run\")")]


def _rows(t8):
    return {r.source: r for r in t8}


def test_the_set_is_the_declared_design():
    """The declared fidelity, generator and piles, the large set's beet-steel values, and the
    declared code (the large set's) or the code it continued with (test_large_ccd10_records)."""
    assert set_meta(LARGE, "table7")["code_version"] == DECLARED_CODE_VERSION
    for name in ("table5", "table6", "table7", "table8", "beet_beet_eq9"):
        meta = set_meta(CCD10, name)
        assert meta["fidelity"] == "large" and meta["generator"] == "beetdem reproduce --large --ccd-piles 10", name
        assert meta["settings"]["ccd_piles"] == PILES, name
        assert meta["code_version"] in CODE_VERSIONS, name
        assert meta["beet_steel"] == set_meta(LARGE, "table7")["beet_steel"], name
    assert set(load_table(CCD10, "table7").piles) == {PILES}


def test_the_path_and_the_levels_are_the_large_sets():
    for name in ("table5", "table6"):
        ours, theirs = load_table(CCD10, name), load_table(LARGE, name)
        assert ours.drop(columns="fidelity").equals(theirs.drop(columns="fidelity")), name


def test_every_ccd_runs_first_two_piles_are_the_committed_sets_piles():
    ours, one, two = (load_table(k, "table7") for k in (CCD10, LARGE, CCD2))
    assert list(ours.seed) == list(one.seed) == list(two.seed)
    for (_, a), (_, b), (_, c) in zip(ours.iterrows(), one.iterrows(), two.iterrows()):
        assert [int(s) for s in str(a.seeds).split(";")] == bb.pile_seeds(int(a.seed), PILES)
        assert pile_angles(a)[0] == pytest.approx(pile_angles(b)[0], abs=1e-4)
        assert pile_angles(a)[:2] == pytest.approx(pile_angles(c), abs=1e-4)


def test_the_angle_model_is_significant_at_1_percent_without_lack_of_fit():
    """Reading (2): Eq. 9's quadratic fitted to the run means of the angle itself (the smooth
    response the two-pile power table sized this set for), model p < 0.01, lack of fit p > 0.05."""
    t7 = load_table(CCD10, "table7")
    rows = _rows(anova(fit_quadratic_surface(t7[["A_coded", "B_coded", "C_coded"]].to_numpy(),
                                             t7.simulated_angle_deg, ("A", "B", "C"))))
    assert rows["Model"].p_value < 0.01, rows["Model"]
    assert rows["Lack of fit"].p_value > 0.05, rows["Lack of fit"]


def test_ten_piles_per_run_spread_less_at_the_centre_than_one():
    """Reading (3): the large set's nine centre piles against these nine centre means of ten,
    one-sided F test at 5 % (df 8, 8; F > 3.44).  Independent piles predict sd 1.62/sqrt(10)."""
    one = centre_runs(load_table(LARGE, "table7")).simulated_angle_deg.to_numpy()
    ten = centre_runs(load_table(CCD10, "table7")).simulated_angle_deg.to_numpy()
    assert len(one) == len(ten) == 9
    ratio = np.var(one, ddof=1) / np.var(ten, ddof=1)
    assert ratio > stats.f.ppf(0.95, 8, 8), (ratio, np.std(ten, ddof=1), POOLED_ONE_PILE_SD / np.sqrt(PILES))
