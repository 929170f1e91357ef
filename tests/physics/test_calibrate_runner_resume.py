"""Issue 6, item 6: a sweep killed (SIGKILL) mid-way and re-run computes only what is missing.

The sweep (:mod:`tests.physics.sweep_helpers`: 20 calls of 0.2 s over two worker
processes) runs in its own process group, which is killed as soon as the store
holds three results; the re-run must compute exactly the calls not stored and
return what an uninterrupted run returns.
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.physics.sweep_helpers import kill_group_once_stored

from beetdem.calibrate.runner import STORE_FILE

pytestmark = pytest.mark.physics

ROOT = Path(__file__).resolve().parents[2]
N = 20


def _start(store: Path, log: Path, tag: str) -> subprocess.Popen:
    env = dict(os.environ, SWEEP_CALL_LOG=str(log), SWEEP_TAG=tag,
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.Popen([sys.executable, "-m", "tests.physics.sweep_helpers", str(store), "2", str(N)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _stored_indices(store: Path) -> set[int]:
    db_file = store / STORE_FILE
    if not db_file.is_file():
        return set()
    try:
        with sqlite3.connect(f"file:{db_file}?mode=ro", uri=True, timeout=5) as db:
            rows = db.execute("SELECT params FROM runs").fetchall()
    except sqlite3.OperationalError:  # table not created yet
        return set()
    return {json.loads(p)["index"] for (p,) in rows}


def _calls(log: Path, tag: str) -> list[int]:
    if not log.is_file():
        return []
    return [int(i) for t, i in (line.split() for line in log.read_text().splitlines()) if t == tag]


def test_a_killed_sweep_rerun_computes_only_the_missing_runs_and_equals_an_uninterrupted_one(tmp_path):
    store, log = tmp_path / "store", tmp_path / "calls.log"
    first = _start(store, log, "first")
    kill_group_once_stored(first, lambda: len(_stored_indices(store)), 3, 120, "the sweep")
    time.sleep(0.5)  # orphaned workers, if any, have nothing to write to: the parent stores
    stored = _stored_indices(store)
    assert 3 <= len(stored) < N, f"kill came too late to test anything: {sorted(stored)} stored"

    second = _start(store, log, "second")
    out, err = second.communicate(timeout=120)
    assert second.returncode == 0, err
    recomputed = _calls(log, "second")
    assert sorted(recomputed) == sorted(set(range(N)) - stored), \
        f"stored after the kill {sorted(stored)}, recomputed {sorted(recomputed)}"
    assert _stored_indices(store) == set(range(N))

    clean = _start(tmp_path / "clean", tmp_path / "clean.log", "clean")
    ref, err = clean.communicate(timeout=120)
    assert clean.returncode == 0, err
    assert json.loads(out) == json.loads(ref)
    assert sorted(_calls(tmp_path / "clean.log", "clean")) == list(range(N))


def _children(pid: int) -> list[int]:
    """Live processes whose parent is ``pid`` (from /proc)."""
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            if fields[0] != "Z" and int(fields[1]) == pid:
                kids.append(int(entry.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        stat = (Path("/proc") / str(pid) / "stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2:].split()[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal is Linux-only")
def test_killing_only_the_parent_of_a_sweep_leaves_no_worker_running(tmp_path):
    """``kill -9 PID`` of the sweep's parent (not its process group): the workers get
    SIGTERM from the kernel and stop, instead of computing on as orphans."""
    import signal

    store, log = tmp_path / "store", tmp_path / "calls.log"
    proc = _start(store, log, "orphan")
    deadline = time.monotonic() + 120
    while len(_stored_indices(store)) < 1:         # workers exist and have run a call
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "no result stored within 120 s"
        time.sleep(0.02)
    workers = _children(proc.pid)   # the two workers (and the spawn context's resource tracker)
    assert len(workers) >= 2, workers
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [w for w in workers if _alive(w)], "orphaned workers still running"
