"""The large-fidelity beet–beet set (reference/regenerated/large/; NOTES.md, "Large fidelity",
declared 2026-12-14 04:02 UTC before any of its runs): one 1000-beet pile in a 0.714 m
cylinder per run of Tables 5 and 7, three verification runs per set.  The table checks
and the paper's claims run on it in test_beet_beet_tables.py; here, that it is the declared
design, and the declared reading (3): whether its nine centre piles spread less than the
committed full set's nine centre means of three 250-beet piles."""

import json

import numpy as np
import pytest
from scipy import stats

from beetdem.calibrate import beet_beet as bb
from beetdem.reference import load_table, reference_dir

LARGE, FULL = "regenerated/large", "regenerated"
pytestmark = [pytest.mark.paper, pytest.mark.skipif(
    not (reference_dir(FULL) / "large" / "table7.csv").is_file(),
    reason="the large set's CCD stage is not committed yet (NOTES.md, \"Large fidelity\")")]


def _meta(kind, name):
    return json.loads((reference_dir(kind) / f"{name}.meta.json").read_text())


def _centre(t7):
    return t7[(t7.A_coded == 0) & (t7.B_coded == 0) & (t7.C_coded == 0)]


def test_the_large_set_is_the_declared_design():
    for name in ("table5", "table6", "table7", "table8", "beet_beet_eq9"):
        meta = _meta(LARGE, name)
        assert meta["fidelity"] == "large" and meta["generator"] == "beetdem reproduce --large", name
        assert meta["settings"]["jobs"] == 2, name
    t5, t7 = load_table(LARGE, "table5"), load_table(LARGE, "table7")
    assert set(t5.piles) == set(t7.piles) == {1}
    assert list(t7.seed) == [bb.SEEDS["ccd"] + k + 1 for k in range(23)]
    assert all(int(s) == bb.SEEDS["path"] + bb._group_index(g) for g, s in zip(t5.group, t5.seed))
    versions = {_meta(LARGE, n)["code_version"] for n in ("table5", "table7")}
    assert len(versions) == 1, "the path and the CCD must come from one code version"


@pytest.mark.xfail(strict=True, reason="1.39 deg against 2.46 deg: variance ratio 3.12, below the F point "
                   "3.44 (one-sided 5 %, df 8, 8) - smaller, not resolved by nine piles a side")
def test_the_large_centre_piles_spread_less_than_the_full_centre_means():
    """Reading (3), by the spread study's declared rule: a one-sided F test at 5 % on the
    variances (df 8 and 8; 95 % point 3.44).  The spread study predicts about 1.2° against
    the 2.46° of the full set's centre means (a variance ratio near 4); the test fails if
    the large piles do not resolve it."""
    large = _centre(load_table(LARGE, "table7")).simulated_angle_deg.to_numpy()
    full = _centre(load_table(FULL, "table7")).simulated_angle_deg.to_numpy()
    assert len(large) == len(full) == 9
    ratio = np.var(full, ddof=1) / np.var(large, ddof=1)
    assert ratio > stats.f.ppf(0.95, len(full) - 1, len(large) - 1), ratio


def test_the_large_pure_error_is_the_spread_of_its_nine_centre_piles():
    t7, t8 = load_table(LARGE, "table7"), load_table(LARGE, "table8").set_index("source")
    y = _centre(t7).relative_error_Y_pct.to_numpy()
    assert t8.loc["Pure error", "sum_of_squares"] == pytest.approx(np.sum((y - y.mean()) ** 2), rel=1e-4)


def test_the_committed_run_records_are_the_runs_behind_tables_5_and_7(tmp_path):
    """reference/regenerated/large/runs/ (scripts/export_run_records.py): one record per pile of
    Tables 5 and 7, read back by a run store, with the tables' parameters, seeds and angles."""
    import shutil

    from beetdem.calibrate.runner import ResultStore

    folder = reference_dir(LARGE) / "runs"
    records = [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]
    by_seed = {r["params"]["seed"]: r for r in records}
    rows = [r for t in ("table5", "table7") for _, r in load_table(LARGE, t).iterrows()]
    assert len(records) == len(by_seed) == len(rows)
    for row in rows:
        rec = by_seed[int(row.seed)]
        bbp = rec["params"]["beet_beet"]
        assert (rec["params"]["n_beets"], rec["params"]["fidelity"]) == (1000, "large")
        assert np.allclose([bbp["restitution"], bbp["static_friction"], bbp["rolling_friction"]],
                           [row.restitution, row.static_friction, row.rolling_friction], atol=1e-5)
        assert rec["result"]["angle_deg"] == pytest.approx(row.simulated_angle_deg, abs=1e-4)
    for p in folder.glob("*.json"):
        shutil.copy(p, tmp_path)
    assert len(ResultStore(tmp_path)) == len(records)
