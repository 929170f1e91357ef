"""run_many: input order, determinism whatever the number of jobs, the resumable SQLite store."""

from __future__ import annotations

import dataclasses
import json
import sqlite3
from dataclasses import dataclass, replace

import numpy as np
import pytest

from beetdem.calibrate.runner import STORE_FILE, ResultStore, run_key, run_many

pytestmark = pytest.mark.physics


@dataclass(frozen=True)
class ToyParams:
    seed: int
    scale: float = 1.0
    shape: tuple = (1.0, 2.0)


@dataclass(frozen=True)
class ToyResult:
    seed: int
    value: float
    draws: tuple


def toy_experiment(p: ToyParams) -> ToyResult:
    rng = np.random.default_rng(p.seed)
    draws = tuple(float(x) for x in rng.normal(size=3) * p.scale)
    return ToyResult(p.seed, float(sum(draws)), draws)


def failing_experiment(p: ToyParams) -> ToyResult:
    if p.seed == 2:
        raise ValueError("seed 2 is bad")
    return toy_experiment(p)


PARAMS = [ToyParams(seed=s, scale=0.5 + s) for s in (5, 3, 9, 1, 7)]


def test_results_come_back_in_input_order_and_equal_whatever_the_jobs():
    serial = run_many(toy_experiment, PARAMS, jobs=1, progress=False)
    parallel = run_many(toy_experiment, PARAMS, jobs=2, progress=False)  # spawn pool
    assert [r.seed for r in serial] == [p.seed for p in PARAMS]
    assert serial == parallel


def test_a_finished_run_is_never_recomputed(tmp_path):
    store = ResultStore(tmp_path)
    first = run_many(toy_experiment, PARAMS[:3], jobs=1, store=store, progress=False)
    assert len(store) == 3
    # tamper with one stored value: if it were recomputed the tamper would vanish
    key = run_key(toy_experiment, PARAMS[0])
    with sqlite3.connect(store.file) as db:
        (text,) = db.execute("SELECT result FROM runs WHERE key = ?", (key,)).fetchone()
        record = json.loads(text)
        record["value"] = 123.0
        db.execute("UPDATE runs SET result = ? WHERE key = ?", (json.dumps(record), key))
    again = run_many(toy_experiment, PARAMS, jobs=2, store=tmp_path, progress=False)
    assert again[0].value == 123.0
    assert again[1:3] == first[1:3]
    assert isinstance(again[1].draws, tuple)
    assert len(store) == len(PARAMS)


def test_the_store_is_one_sqlite_file_in_wal_mode(tmp_path):
    store = ResultStore(tmp_path)
    store.put(toy_experiment, PARAMS[0], toy_experiment(PARAMS[0]))
    assert store.file == tmp_path / STORE_FILE and store.file.is_file()
    assert not list(tmp_path.glob("*.json"))
    with sqlite3.connect(store.file) as db:
        assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_store_and_get_round_trip_the_result(tmp_path):
    store = ResultStore(tmp_path, code_version="abc")
    result = toy_experiment(PARAMS[1])
    store.put(toy_experiment, PARAMS[1], result)
    store.close()
    back = ResultStore(tmp_path, code_version="abc").get(toy_experiment, PARAMS[1])
    assert back == result and isinstance(back.draws, tuple)
    assert ResultStore(tmp_path, code_version="abc").get(toy_experiment, PARAMS[2]) is None


def test_another_code_version_or_any_changed_field_misses(tmp_path):
    store = ResultStore(tmp_path, code_version="v1")
    p = ToyParams(seed=4, scale=2.0, shape=(1.0, 2.0))
    store.put(toy_experiment, p, toy_experiment(p))
    assert store.get(toy_experiment, p) is not None
    assert ResultStore(tmp_path, code_version="v2").get(toy_experiment, p) is None
    assert ResultStore(tmp_path).get(toy_experiment, p) is None
    for changed in (replace(p, seed=5), replace(p, scale=2.0000001), replace(p, shape=(1.0, 2.5))):
        assert store.get(toy_experiment, changed) is None
    assert store.get(failing_experiment, p) is None


def test_a_store_of_the_earlier_json_format_is_read(tmp_path):
    p = PARAMS[0]
    result = toy_experiment(p)
    record = {"format": "beetdem-run-1", "fn": f"{__name__}.toy_experiment",
              "params_type": f"{__name__}.ToyParams", "params": dataclasses.asdict(p),
              "result_type": f"{__name__}.ToyResult", "result": dataclasses.asdict(result),
              "finished_utc": "2026-12-13T00:00:00Z"}
    (tmp_path / f"{run_key(toy_experiment, p)}.json").write_text(json.dumps(record))
    store = ResultStore(tmp_path)
    assert len(store) == 1
    assert store.get(toy_experiment, p) == result


def test_exported_json_records_resume_a_store_on_another_machine(tmp_path):
    """A store's records exported as ``<key>.json`` files (a plain-text copy that can be
    committed) are read back, bit for bit, by a new store opened on a folder holding them."""
    store = ResultStore(tmp_path / "a")
    for p in PARAMS[:3]:
        store.put(toy_experiment, p, toy_experiment(p))
    store.put(failing_experiment, PARAMS[3], toy_experiment(PARAMS[3]))
    files = store.export_json_records(tmp_path / "records", fn_names={f"{__name__}.toy_experiment"})
    assert len(files) == 3
    resumed = ResultStore(tmp_path / "records")
    assert len(resumed) == 3
    for p in PARAMS[:3]:
        assert resumed.get(toy_experiment, p) == store.get(toy_experiment, p)
    assert resumed.get(failing_experiment, PARAMS[3]) is None
    with pytest.raises(ValueError, match="code_version"):
        ResultStore(tmp_path / "v", code_version="v1").export_json_records(tmp_path / "x")



def _export_script():
    return _script("export_run_records")


def test_the_export_script_leaves_out_records_another_set_committed_and_says_which_code(tmp_path):
    """scripts/export_run_records.py --skip-present-in DIR --meta: only the records not yet in
    DIR are written, and OUT.meta.json names the store folder's code version and the count."""
    store_dir = tmp_path / "runs" / "beet-beet" / "abc123"
    store = ResultStore(store_dir)
    for p in PARAMS[:4]:
        store.put(toy_experiment, p, toy_experiment(p))
    store.close()
    older = tmp_path / "older"
    written = ResultStore(tmp_path / "a0")
    for p in PARAMS[:2]:
        written.put(toy_experiment, p, toy_experiment(p))
    written.export_json_records(older)
    out = tmp_path / "set" / "runs"
    script = _export_script()
    assert script.main([str(store_dir), str(out), "--skip-present-in", str(older), "--meta"]) == 0
    names = sorted(p.name for p in out.glob("*.json"))
    assert names == sorted(f"{run_key(toy_experiment, p)}.json" for p in PARAMS[2:4])
    meta = json.loads((tmp_path / "set" / "runs.meta.json").read_text())
    assert meta["code_version"] == "abc123" and meta["records"] == 2
    assert script.main([str(store_dir), str(out), "--skip-present-in", str(tmp_path / "nowhere")]) == 2

def _script(name):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_rerunning_exported_records_finds_them_the_same_and_a_changed_result_different(tmp_path, capsys):
    """scripts/rerun_records.py calls each record's function again on its stored parameters
    (nested tuples rebuilt) and compares every result field to the last bit: the exported
    records pass; a record whose result was changed in its last bit fails, naming the field."""
    store = ResultStore(tmp_path / "store")
    for p in PARAMS[:2]:
        store.put(toy_experiment, p, toy_experiment(p))
    records = store.export_json_records(tmp_path / "records")
    store.close()
    rerun = _script("rerun_records")
    assert rerun.main([str(r) for r in records]) == 0
    assert capsys.readouterr().out.count("SAME") == 2
    rec = json.loads(records[0].read_text())
    rec["result"]["value"] = float(np.nextafter(rec["result"]["value"], np.inf))
    records[0].write_text(json.dumps(rec))
    assert rerun.main([str(r) for r in records]) == 1
    assert "DIFFERS in value" in capsys.readouterr().out


def test_rerunning_records_leaves_out_only_timing():
    rerun = _script("rerun_records")
    stored = {"angle_deg": 1.0, "wall_seconds": 5.0, "phases": [["fill", "rule", 0.5, 10, 3.0, 1e-4]]}
    assert rerun.compare(stored, dict(stored, wall_seconds=9.0,
                                      phases=[["fill", "rule", 0.5, 10, 7.0, 1e-4]])) == []
    assert rerun.compare(stored, dict(stored, phases=[["fill", "rule", 0.5, 11, 3.0, 1e-4]])) == ["phases"]


def test_the_key_depends_on_the_function_and_every_field():
    keys = {run_key(toy_experiment, ToyParams(1)), run_key(failing_experiment, ToyParams(1)),
            run_key(toy_experiment, ToyParams(1, scale=1.0000001)),
            run_key(toy_experiment, ToyParams(1, shape=(1.0, 3.0)))}
    assert len(keys) == 4
    assert run_key(toy_experiment, ToyParams(1)) == run_key(toy_experiment, ToyParams(1))


def test_an_exception_in_a_worker_is_raised_and_finished_runs_are_kept(tmp_path):
    params = [ToyParams(seed=s) for s in (0, 1, 2, 3)]
    with pytest.raises(ValueError, match="seed 2 is bad"):
        run_many(failing_experiment, params, jobs=1, store=tmp_path, progress=False)
    assert len(ResultStore(tmp_path)) == 2


def test_progress_line_goes_to_stderr(capsys):
    run_many(toy_experiment, PARAMS[:2], jobs=1, progress=True, label="toy")
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "toy: 2/2 done" in captured.err


def test_the_time_left_is_estimated_once_every_worker_has_finished_a_run(capsys):
    """With two workers the first finish is one of two runs in flight: no estimate yet."""
    from beetdem.calibrate.runner import _Progress

    bar = _Progress("toy", 5, True, workers=2)
    bar.update(cached=True)
    bar.update()
    assert "eta" not in capsys.readouterr().err
    bar.update()
    assert "eta" in capsys.readouterr().err


def test_bad_jobs_is_refused():
    with pytest.raises(ValueError, match="jobs must be a positive integer"):
        run_many(toy_experiment, PARAMS, jobs=0)
