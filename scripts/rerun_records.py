"""Re-run stored run records with the current code and compare them bit for bit.

    python3 scripts/rerun_records.py reference/regenerated/large_ccd10/runs/9ef2b7f4c4a9*.json [--jobs 2]

Each record (a ``<key>.json`` file written by ``scripts/export_run_records.py``) names the
function, its parameters and its result.  The function is called again on the same
parameters, in a process pool, and every field of the new result is compared with the
stored one by ``repr`` (floats to the last bit).  Timing is not a result: ``wall_seconds``
(printed beside the stored figure instead) and each phase's wall time (the fifth entry of a
:class:`beetdem.experiments.phases.PhaseRecord` row in ``phases``) are left out.  Exits 1 if any field differs.  This is
how a store made by one code version is shown to hold what a later one computes (NOTES.md).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import importlib
import json
import multiprocessing
import sys
import time
import typing
from pathlib import Path

TIMING_FIELDS = {"wall_seconds"}


def _build(cls, values: dict):
    """``cls(**values)`` with nested dataclass fields (e.g. an Interaction) rebuilt from their
    dicts and lists made tuples, as the store's JSON flattened them."""
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        v, t = values[f.name], hints[f.name]
        if isinstance(v, dict) and dataclasses.is_dataclass(t):
            v = _build(t, v)
        elif isinstance(v, list):
            v = tuple(v)
        kwargs[f.name] = v
    return cls(**kwargs)


def _call(record: dict) -> tuple[dict, float]:
    module, _, name = record["fn"].rpartition(".")
    fn = getattr(importlib.import_module(module), name)
    module, _, name = record["params_type"].rpartition(".")
    params = _build(getattr(importlib.import_module(module), name), record["params"])
    if json.loads(json.dumps(dataclasses.asdict(params), sort_keys=True)) != record["params"]:
        raise ValueError(f"the record's parameters do not rebuild to themselves: {record['params']}")
    start = time.process_time()
    result = fn(params)
    return json.loads(json.dumps(dataclasses.asdict(result))), time.process_time() - start


PHASE_WALL = 4   # PhaseRecord(name, reason, sim_time, steps, wall_seconds, ke_per_body)


def _untimed(result: dict) -> dict:
    out = {k: v for k, v in result.items() if k not in TIMING_FIELDS}
    if "phases" in out:
        out["phases"] = [[v for i, v in enumerate(row) if i != PHASE_WALL] for row in out["phases"]]
    return out


def compare(stored: dict, new: dict) -> list[str]:
    """The result fields (timing aside) whose values differ, by repr of their JSON form."""
    a, b = _untimed(stored), _untimed(new)
    return sorted(k for k in set(a) | set(b) if repr(a.get(k)) != repr(b.get(k)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("records", nargs="+", type=Path)
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {args.jobs}")
    records = {p: json.loads(p.read_text()) for p in args.records}
    from beetdem.calibrate.beet_beet import code_version
    print(f"code version {code_version()}, {len(records)} record(s), {args.jobs} job(s)")
    failed = 0
    if args.jobs == 1:   # in this process
        outcomes = ((path, _call(rec)) for path, rec in records.items())
    else:
        pool = cf.ProcessPoolExecutor(args.jobs, mp_context=multiprocessing.get_context("spawn"))
        futures = {pool.submit(_call, rec): path for path, rec in records.items()}
        outcomes = ((futures[f], f.result()) for f in cf.as_completed(futures))
    for path, (new, cpu) in outcomes:
        stored = records[path]["result"]
        diff = compare(stored, new)
        failed += bool(diff)
        print(f"{path.name[:12]}: {'SAME' if not diff else 'DIFFERS in ' + ', '.join(diff)}"
              f" (CPU {cpu:.1f} s; stored wall {stored.get('wall_seconds', float('nan')):.1f} s)",
              flush=True)
    if args.jobs > 1:
        pool.shutdown()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
