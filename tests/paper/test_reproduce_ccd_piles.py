"""``beetdem reproduce --ccd-piles N``: more piles per run of Table 7 with the path kept
as the fidelity's (NOTES.md, "Large fidelity, two piles per CCD run").  On fake pile runs
(:mod:`tests.paper.reproduce_helpers`): a set first regenerated with one pile per CCD run
and then with two keeps its path, its centre and every first pile, recomputes none of its
finished runs, and records the replication in its tables, sidecars and report."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from beetdem.calibrate import beet_beet as bb
from tests.paper.test_reproduce_resume import _calls, _stored_keys

pytestmark = pytest.mark.paper

ROOT = Path(__file__).resolve().parents[2]


def _reproduce(out: Path, store: Path, log: Path, tag: str, *extra: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, REPRODUCE_CALL_LOG=str(log), REPRODUCE_TAG=tag,
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "tests.paper.reproduce_helpers", str(out), str(store), *extra],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def two_sets(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ccd_piles")
    store, log = tmp / "store", tmp / "calls.log"
    one = _reproduce(tmp / "one", store, log, "one")
    assert one.returncode == 0, one.stderr
    stored_after_one = _stored_keys(store)
    two = _reproduce(tmp / "two", store, log, "two", "--ccd-piles", "2")
    assert two.returncode == 0, two.stderr
    return tmp, stored_after_one, _calls(log, "two"), _stored_keys(store)


def test_two_piles_per_ccd_run_keep_the_path_and_every_first_pile(two_sets):
    tmp = two_sets[0]
    t5 = {k: pd.read_csv(tmp / k / "table5.csv") for k in ("one", "two")}
    t7 = {k: pd.read_csv(tmp / k / "table7.csv") for k in ("one", "two")}
    pd.testing.assert_frame_equal(t5["one"], t5["two"])
    assert set(t5["two"].piles) == {bb.PILES_PER_POINT["quick"]} and set(t7["two"].piles) == {2}
    for (_, a), (_, b) in zip(t7["one"].iterrows(), t7["two"].iterrows()):
        assert (a.restitution, a.static_friction, a.rolling_friction, a.seed) == \
               (b.restitution, b.static_friction, b.rolling_friction, b.seed)
        first, second = (float(x) for x in str(b.pile_angles_deg).split(";"))
        assert first == pytest.approx(float(a.pile_angles_deg), abs=1e-4)
        assert [int(s) for s in str(b.seeds).split(";")] == bb.pile_seeds(int(b.seed), 2)
        assert b.simulated_angle_deg == pytest.approx((first + second) / 2, abs=1e-4)


def test_the_second_set_computes_only_runs_it_did_not_have(two_sets):
    _, stored_after_one, calls, stored = two_sets
    assert not stored_after_one & set(calls), "a finished run was computed again"
    assert len(calls) == len(set(calls)) and stored == stored_after_one | set(calls)
    # 23 second piles, plus the verification and unloading runs if the optimum moved
    n_verify = 2 * (bb.VERIFY_RUNS["quick"] + bb.UNLOADING_RUNS)
    assert 23 <= len(calls) <= 23 + n_verify


def test_the_tables_and_the_report_say_two_piles_per_ccd_run(two_sets):
    out = two_sets[0] / "two"
    meta = json.loads((out / "table7.meta.json").read_text())
    assert meta["settings"]["ccd_piles"] == 2 and meta["generator"].endswith("--ccd-piles 2")
    report = (out / "tolerance_report.md").read_text()
    assert "1 pile(s) per run of Table 5, 2 per run of Table 7 (--ccd-piles)" in report
    one = (two_sets[0] / "one" / "tolerance_report.md").read_text()
    assert "1 pile(s) per run of Tables 5 and 7" in one


def test_ccd_piles_below_one_is_refused_before_any_run(tmp_path):
    res = _reproduce(tmp_path / "out", tmp_path / "store", tmp_path / "log", "bad", "--ccd-piles", "0")
    assert res.returncode != 0 and "--ccd-piles must be >= 1" in res.stderr
    assert not (tmp_path / "store").exists() or not _stored_keys(tmp_path / "store")
    with pytest.raises(ValueError, match="ccd_piles must be >= 1"):
        bb.calibrate_beet_beet("quick", ccd_piles=0, progress=False)
