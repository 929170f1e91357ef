"""Issue 6 acceptance: "Killing ``beetdem reproduce`` mid-sweep and starting it again
finishes with the same tables and recomputes no finished run."

The real ``beetdem reproduce --quick --skip-beet-steel`` pipeline runs with fake pile
simulations (:mod:`tests.paper.reproduce_helpers`: a smooth angle of e, μs, μr,
0.1 s each, 42 runs) in its own process group, killed by SIGKILL once its run
store holds 12 results; the second start must compute exactly the runs that were
not stored and write the same tables as an uninterrupted run (started alongside
the second start, in another folder: both mostly sleep).
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from tests.physics.sweep_helpers import kill_group_once_stored

pytestmark = pytest.mark.paper

ROOT = Path(__file__).resolve().parents[2]
TABLES = ("table5", "table6", "table7", "table8", "beet_beet_eq9", "beet_beet_optimum",
          "beet_beet_validation", "beet_beet_iso_set")


def _start(out: Path, store: Path, log: Path, tag: str) -> subprocess.Popen:
    env = dict(os.environ, REPRODUCE_CALL_LOG=str(log), REPRODUCE_TAG=tag,
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.Popen([sys.executable, "-m", "tests.paper.reproduce_helpers", str(out), str(store)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _stored_keys(store: Path) -> set[str]:
    keys = set()
    for db_file in store.rglob("runs.sqlite"):
        try:
            with sqlite3.connect(f"file:{db_file}?mode=ro", uri=True, timeout=5) as db:
                keys |= {k for (k,) in db.execute("SELECT key FROM runs")}
        except sqlite3.OperationalError:  # table not created yet
            pass
    return keys


def _calls(log: Path, tag: str) -> list[str]:
    if not log.is_file():
        return []
    return [k for t, k in (line.split() for line in log.read_text().splitlines()) if t == tag]


def _tables(out: Path) -> dict:
    return {name: pd.read_csv(out / f"{name}.csv") for name in TABLES}


def test_killing_reproduce_mid_sweep_and_restarting_gives_the_same_tables_and_recomputes_no_finished_run(tmp_path):
    out, store, log = tmp_path / "out", tmp_path / "store", tmp_path / "calls.log"
    first = _start(out, store, log, "first")
    kill_group_once_stored(first, lambda: len(_stored_keys(store)), 12, 180, "reproduce")
    stored = _stored_keys(store)
    assert not (out / "table7.csv").exists(), "killed too late: the tables were already written"
    path_meta = json.loads((out / "table5.meta.json").read_text())
    assert path_meta["written_after_stage"] == "steepest ascent", \
        "the path's tables must be written as soon as the path is simulated, before the CCD"

    second = _start(out, store, log, "second")
    clean = _start(tmp_path / "clean_out", tmp_path / "clean_store", tmp_path / "clean.log", "clean")
    _, err = second.communicate(timeout=180)
    assert second.returncode == 0, err
    recomputed = _calls(log, "second")
    assert not stored & set(recomputed), "a run finished before the kill was computed again"
    assert len(recomputed) == len(set(recomputed))
    assert stored | set(recomputed) == _stored_keys(store)

    _, err = clean.communicate(timeout=180)
    assert clean.returncode == 0, err
    assert len(_calls(tmp_path / "clean.log", "clean")) == len(_stored_keys(store))
    resumed, uninterrupted = _tables(out), _tables(tmp_path / "clean_out")
    for name in TABLES:
        pd.testing.assert_frame_equal(resumed[name], uninterrupted[name], obj=name)
    for name in TABLES:  # the final write replaced the stage's
        assert "written_after_stage" not in json.loads((out / f"{name}.meta.json").read_text()), name
    report = json.loads((out / "tolerance_report.json").read_text())
    assert report["regenerated_dir"] == str(out.resolve())
    assert report["rows"] == json.loads((tmp_path / "clean_out" / "tolerance_report.json").read_text())["rows"]
