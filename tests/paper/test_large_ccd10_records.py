"""The ten-piles-per-CCD-run set while it runs (NOTES.md, "Large fidelity, ten piles per CCD run",
declared 2026-12-22 03:07 UTC before any of its runs; several sessions).  Between sessions its
finished piles are committed as plain records in reference/regenerated/large_ccd10/runs/ and
nothing is read from them; these tests read only their inputs and keys (never an angle), to
show that every committed record is a pile of the declared design, made by the declared code."""

import hashlib
import json

import pytest

from beetdem.calibrate import beet_beet as bb
from beetdem.reference import reference_dir
from tests.paper.committed_sets import set_meta

DECLARED_CODE_VERSION = "5af0131ae135"
CONTINUATION = json.loads((reference_dir("regenerated") / "large_ccd10" / "code_continuation.json").read_text())
"""From 2026-12-22 17:10 UTC the set ran on with later code shown to compute the declared code's
piles to the last bit (scripts/rerun_records.py; NOTES.md)."""
CODE_VERSIONS = (DECLARED_CODE_VERSION, CONTINUATION["continued_with_code_version"])
NEW_PILES = range(2, 10)   # piles 0 and 1 are the large and two-pile sets' records
RUNS = 23

pytestmark = pytest.mark.paper


def _records(name):
    folder = reference_dir("regenerated") / name / "runs"   # absent until the first piles are committed
    return {p.stem: json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))}


NEW = _records("large_ccd10")


def _key(rec):
    """The store's key of a record (beetdem.calibrate.runner.run_key of its stored inputs; the
    pipelines' stores keep the code version in their folder name, so the key has none)."""
    payload = {"fn": rec["fn"], "params_type": rec["params_type"], "params": rec["params"]}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _first_piles():
    """The large set's Table 7 piles (pile 0 of every CCD run), by seed."""
    return {r["params"]["seed"]: r for r in _records("large").values()
            if r["fn"] == "beetdem.calibrate.beet_beet.repose_run"
            and bb.SEEDS["ccd"] < r["params"]["seed"] <= bb.SEEDS["ccd"] + RUNS}


@pytest.mark.skipif(not NEW, reason="no pile of the ten-pile set is committed yet")
def test_every_committed_pile_was_made_by_the_declared_code():
    """The records come from the store folder of the declared code version, or of the code it
    continued with (the sidecar says which, and which commit ran them), and each is filed under
    its own inputs' key."""
    meta = set_meta("regenerated/large_ccd10", "runs")
    assert meta["code_version"] in CODE_VERSIONS
    assert set_meta("regenerated/large", "table7")["code_version"] == DECLARED_CODE_VERSION
    assert meta["records"] == len(NEW)
    for key, rec in NEW.items():
        assert rec["fn"] == "beetdem.calibrate.beet_beet.repose_run", key
        assert _key(rec) == key, key


@pytest.mark.skipif(not NEW, reason="no pile of the ten-pile set is committed yet")
def test_every_committed_pile_is_a_new_pile_of_a_ccd_run_at_that_runs_point():
    first = _first_piles()
    assert len(first) == RUNS
    seen = set()
    for key, rec in NEW.items():
        seed = rec["params"]["seed"]
        pile, base_seed = divmod(seed - bb.SEEDS["ccd"], bb.SEED_STRIDE)
        base_seed += bb.SEEDS["ccd"]
        assert pile in NEW_PILES and base_seed in first, (key, seed)
        assert bb.pile_seeds(base_seed, 10)[pile] == seed
        assert seed not in seen, seed
        seen.add(seed)
        ours = dict(rec["params"], seed=None)
        theirs = dict(first[base_seed]["params"], seed=None)
        assert ours == theirs, (key, seed)   # the same point, fidelity and beet-steel, bit for bit


def test_the_code_the_set_continued_with_recomputed_committed_piles_to_the_last_bit():
    """The continuation record names the declared code, and at least two committed piles of the
    set that the continued code re-ran the same to the last bit, one of them also re-run by the
    declared code in the same sitting (the evidence is the record's, written from
    scripts/rerun_records.py's output; re-running a 1000-beet pile takes minutes)."""
    assert CONTINUATION["declared_code_version"] == DECLARED_CODE_VERSION
    assert CONTINUATION["continued_with_code_version"] != DECLARED_CODE_VERSION
    reruns = [e for e in CONTINUATION["evidence"] if "record" in e]
    committed = {key[:12] for key in NEW}
    by_new = {e["record"] for e in reruns if e["code_version"] == CONTINUATION["continued_with_code_version"]}
    by_old = {e["record"] for e in reruns if e["code_version"] == DECLARED_CODE_VERSION}
    assert all(e["outcome"] == "SAME" for e in reruns)
    assert len(by_new) >= 2 and by_new <= committed
    assert by_old & by_new
