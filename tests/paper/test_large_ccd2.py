"""The large set with two piles per CCD run (reference/regenerated/large_ccd2/; NOTES.md,
"Large fidelity, two piles per CCD run", declared 2026-12-21 21:40 UTC before any of its
runs): the large set's path, and each of Table 7's 23 runs the mean of two 1000-beet
piles, the first of them the large set's.  The paper's claims run on it in
test_beet_beet_tables.py; here, that it is the declared design, and the declared
reading (2): whether two piles per run resolve a smaller pure error than one."""

import json

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_beet as bb
from beetdem.reference import load_table, reference_dir
from tests.paper.committed_sets import centre_runs, pile_angles, set_meta

CCD2, LARGE = "regenerated/large_ccd2", "regenerated/large"
pytestmark = [pytest.mark.paper, pytest.mark.skipif(
    not (reference_dir(LARGE).parent / "large_ccd2" / "table7.csv").is_file(),
    reason="the two-pile CCD set is not committed yet (NOTES.md, \"two piles per CCD run\")")]


def test_the_set_is_the_declared_design():
    for name in ("table5", "table6", "table7", "table8", "beet_beet_eq9"):
        meta = set_meta(CCD2, name)
        assert meta["fidelity"] == "large" and meta["generator"] == "beetdem reproduce --large --ccd-piles 2", name
        assert meta["settings"]["ccd_piles"] == 2 and meta["settings"]["jobs"] == 2, name
        assert meta["code_version"] == set_meta(LARGE, "table7")["code_version"], name
        assert meta["beet_steel"] == set_meta(LARGE, "table7")["beet_steel"], name
    assert set(load_table(CCD2, "table7").piles) == {2}


def test_the_path_and_the_levels_are_the_large_sets():
    for name in ("table5", "table6"):
        ours, theirs = load_table(CCD2, name), load_table(LARGE, name)
        assert ours.drop(columns="fidelity").equals(theirs.drop(columns="fidelity")), name


def test_every_ccd_runs_first_pile_is_the_large_sets_pile():
    ours, theirs = load_table(CCD2, "table7"), load_table(LARGE, "table7")
    assert list(ours.seed) == list(theirs.seed)
    for (_, a), (_, b) in zip(ours.iterrows(), theirs.iterrows()):
        assert np.allclose([a.restitution, a.static_friction, a.rolling_friction],
                           [b.restitution, b.static_friction, b.rolling_friction])
        assert [int(s) for s in str(a.seeds).split(";")] == bb.pile_seeds(int(a.seed), 2)
        assert pile_angles(a)[0] == pytest.approx(pile_angles(b)[0], abs=1e-4)


@pytest.mark.xfail(strict=True, reason="the nine centre means of two piles spread 1.18 deg against the large set's "
                   "1.39 deg for single piles: variance ratio 1.39, below the F point 3.44 (the second piles "
                   "alone spread 1.75 deg)")
def test_two_piles_per_run_spread_less_at_the_centre_than_one():
    """Reading (2): the large set's nine centre piles against these nine centre means of two,
    a one-sided F test at 5 % (df 8, 8; 95 % point 3.44); independent piles predict a ratio
    of 2, so this fails unless the draw is favourable — a halved variance needs more than
    nine runs a side to be resolved."""
    one = centre_runs(load_table(LARGE, "table7")).simulated_angle_deg.to_numpy()
    two = centre_runs(load_table(CCD2, "table7")).simulated_angle_deg.to_numpy()
    assert len(one) == len(two) == 9
    ratio = np.var(one, ddof=1) / np.var(two, ddof=1)
    assert ratio > stats.f.ppf(0.95, 8, 8), ratio


def test_the_pure_error_is_the_spread_of_the_nine_centre_means():
    t7, t8 = load_table(CCD2, "table7"), load_table(CCD2, "table8").set_index("source")
    y = centre_runs(t7).relative_error_Y_pct.to_numpy()
    assert t8.loc["Pure error", "sum_of_squares"] == pytest.approx(np.sum((y - y.mean()) ** 2), rel=1e-4)


def test_the_committed_run_records_are_the_second_piles(tmp_path):
    """reference/regenerated/large_ccd2/runs/: the 23 new piles (seed + 10 000); the first
    piles are the large set's records.  Both folders together resume the set's store."""
    import shutil

    from beetdem.calibrate.runner import ResultStore

    folder = reference_dir(CCD2) / "runs"
    records = [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]
    by_seed = {r["params"]["seed"]: r for r in records}
    t7 = load_table(CCD2, "table7")
    assert sorted(by_seed) == sorted(int(s) + bb.SEED_STRIDE for s in t7.seed)
    for _, row in t7.iterrows():
        rec = by_seed[int(row.seed) + bb.SEED_STRIDE]
        assert (rec["params"]["n_beets"], rec["params"]["fidelity"]) == (1000, "large")
        assert rec["result"]["angle_deg"] == pytest.approx(pile_angles(row)[1], abs=1e-4)
    for p in [*folder.glob("*.json"), *(reference_dir(LARGE) / "runs").glob("*.json")]:
        shutil.copy(p, tmp_path)
    assert len(ResultStore(tmp_path)) == len(records) + 34
