"""Run many experiment calls over a process pool, with an optional resumable store.

This is the one parallel-sweep API of beetdem (used by the beet–steel and the
beet–beet pipelines).  It is small on purpose and stable:

``run_many(fn, params_list, jobs=None, store=None, progress=True, label=None) -> list``
    Call ``fn(p)`` for every ``p`` of ``params_list`` and return the results
    **in input order**.  ``fn`` must be a module-level function (it is pickled
    by reference) and every ``p`` a frozen dataclass instance (its fields plain
    numbers, strings, booleans or tuples of them).  ``jobs``: number of worker
    processes, default ``os.cpu_count()``; ``jobs=1`` runs in this process.
    Workers are started with the ``"spawn"`` context (no fork of a process that
    may hold Numba threads), so a *script* calling ``run_many`` with ``jobs > 1``
    needs the usual ``if __name__ == "__main__":`` guard.  The result of each call depends only on ``p``
    (experiments draw their randomness from a seed field), so the returned
    list is the same whatever ``jobs`` is.  ``progress=True`` prints one
    updating line ``label: k/n done (s from store), elapsed, eta`` on stderr.
    The first exception raised by a call is re-raised (the pool is then
    discarded); calls already finished are kept in the store.  The worker pool
    is kept between calls with the same ``jobs`` (``shutdown_pools()``, or the
    end of the interpreter, closes it).  On Linux a worker is sent SIGTERM by the
    kernel when the process that started it dies (``prctl(PR_SET_PDEATHSIG)``), so
    killing only the parent leaves no orphan computing on.

``ResultStore(directory, code_version="")``
    One SQLite file, ``directory/runs.sqlite`` (stdlib :mod:`sqlite3`, WAL
    journal), holding one row per finished call keyed by :func:`run_key`.  The
    parent process writes (and commits) each result as it arrives from a
    worker, so a sweep killed at any moment — even by SIGKILL — keeps every
    call that had finished; re-run, it computes only what is missing.  A call
    whose row exists is never recomputed: its result is rebuilt from the row.
    Results must be dataclass instances whose fields are JSON-encodable
    numbers, strings, booleans, ``None`` or tuples/lists of them; tuples come
    back as tuples.  ``code_version`` (any string, e.g. a hash of the sources
    a run depends on) is part of every key, so a store never hands back a
    result computed by other code; the pipelines also put their code version
    in the store's folder name.  Stores of the earlier format (one
    ``<key>.json`` file per call in ``directory``) are read: their records are
    copied into the SQLite file when the store is opened (keys of that format
    are those of ``code_version=""``).  ``store`` may be given to ``run_many``
    as a ``ResultStore`` or a path.

``run_key(fn, params, code_version="") -> str``
    The hexadecimal key of one call (stable across processes and sessions:
    a SHA-256 of ``module.qualname`` of ``fn`` and of the params class, the
    params' complete fields as sorted JSON (floats by ``repr``) and, when not
    empty, the code version).

Nothing here knows about DEM: any picklable ``fn`` of a dataclass works.
"""

from __future__ import annotations

import atexit
import ctypes
import concurrent.futures as _cf
import dataclasses
import hashlib
import importlib
import json
import multiprocessing
import os
import signal
import sqlite3
import sys
import time
from pathlib import Path

__all__ = ["run_many", "ResultStore", "run_key", "shutdown_pools", "STORE_FILE"]

STORE_FORMAT = "beetdem-run-1"
"""Format tag of a stored record (the legacy JSON files carry it too)."""
STORE_FILE = "runs.sqlite"
"""Name of the SQLite file inside a store's directory."""

_SCHEMA = """CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    format TEXT NOT NULL,
    fn TEXT NOT NULL,
    params_type TEXT NOT NULL,
    params TEXT NOT NULL,
    code_version TEXT NOT NULL,
    result_type TEXT NOT NULL,
    result TEXT NOT NULL,
    finished_utc TEXT NOT NULL
)"""


def _qualname(obj) -> str:
    return f"{obj.__module__}.{obj.__qualname__}"


def _plain(value):
    """Dataclass fields as JSON-ready plain values (tuples as lists)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"cannot store a value of type {type(value).__name__} ({value!r}) as JSON")


def run_key(fn, params, code_version: str = "") -> str:
    """SHA-256 hex key of the call ``fn(params)`` made by code of version ``code_version``."""
    if not (dataclasses.is_dataclass(params) and not isinstance(params, type)):
        raise TypeError(f"params must be a dataclass instance, got {type(params).__name__}")
    if not isinstance(code_version, str):
        raise TypeError(f"code_version must be a string, got {code_version!r}")
    payload = {"fn": _qualname(fn), "params_type": _qualname(type(params)), "params": _plain(params)}
    if code_version:  # absent when empty: the keys of the earlier JSON stores
        payload["code_version"] = code_version
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _tuples(value):
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def _rebuild(result_type: str, result: dict):
    module, _, name = result_type.rpartition(".")
    cls = getattr(importlib.import_module(module), name)
    return cls(**{k: _tuples(v) for k, v in result.items()})


class ResultStore:
    """Finished calls in one SQLite file ``directory/runs.sqlite`` (see the module docstring).

    Only the process that owns the store writes to it (``run_many``'s parent);
    the connection is opened lazily and never shared with workers.
    """

    def __init__(self, directory, code_version: str = ""):
        if not isinstance(code_version, str):
            raise TypeError(f"code_version must be a string, got {code_version!r}")
        self.directory = Path(directory)
        if self.directory.exists() and not self.directory.is_dir():
            raise ValueError(f"store {self.directory} exists and is not a directory")
        self.directory.mkdir(parents=True, exist_ok=True)
        self.code_version = code_version
        self.file = self.directory / STORE_FILE
        self._conn: sqlite3.Connection | None = None
        self._import_json_records()

    # -- connection -----------------------------------------------------------------------
    def _db(self) -> sqlite3.Connection:
        if self._conn is None:
            conn = sqlite3.connect(self.file, timeout=30.0)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")  # WAL: a killed process loses no commit
            conn.execute(_SCHEMA)
            conn.commit()
            self._conn = conn
        return self._conn

    def close(self) -> None:
        """Close the connection (reopened on the next use)."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __getstate__(self):  # picklable: the connection is not carried along
        return {"directory": self.directory, "code_version": self.code_version}

    def __setstate__(self, state) -> None:
        self.directory, self.code_version = state["directory"], state["code_version"]
        self.file = self.directory / STORE_FILE
        self._conn = None

    # -- records --------------------------------------------------------------------------
    def key(self, fn, params) -> str:
        """The key of ``fn(params)`` in this store (:func:`run_key` with its code version)."""
        return run_key(fn, params, self.code_version)

    def get(self, fn, params):
        """The stored result of ``fn(params)``, or ``None`` if it has not finished."""
        key = self.key(fn, params)
        row = self._db().execute("SELECT format, result_type, result FROM runs WHERE key = ?",
                                 (key,)).fetchone()
        if row is None:
            return None
        fmt, result_type, result = row
        if fmt != STORE_FORMAT:
            raise ValueError(f"{self.file}: record {key[:12]} is not a beetdem run record (format {fmt!r})")
        return _rebuild(result_type, json.loads(result))

    def put(self, fn, params, result) -> str:
        """Store (and commit) the result of ``fn(params)``; returns its key."""
        if not (dataclasses.is_dataclass(result) and not isinstance(result, type)):
            raise TypeError(f"only dataclass results can be stored, got {type(result).__name__}")
        if "<locals>" in type(result).__qualname__:
            raise TypeError("result classes must be defined at module level to be stored")
        key = self.key(fn, params)
        record = (key, STORE_FORMAT, _qualname(fn), _qualname(type(params)),
                  json.dumps(_plain(params), sort_keys=True), self.code_version,
                  _qualname(type(result)), json.dumps(_plain(result), sort_keys=True),
                  time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
        db = self._db()
        with db:  # one transaction per result: committed before the next call is awaited
            db.execute("INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", record)
        return key

    def keys(self) -> set[str]:
        """Keys of every stored call."""
        return {k for (k,) in self._db().execute("SELECT key FROM runs")}

    def __len__(self) -> int:
        return int(self._db().execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def export_json_records(self, directory, fn_names=None) -> list[Path]:
        """Write every stored call (of the functions ``fn_names``, qualified names, if given) as
        one ``<key>.json`` record of the earlier format into ``directory``: a plain-text copy
        of the store that a store opened on a folder holding those files reads back (keys of
        ``code_version=""`` only, as for that format).  Returns the files written."""
        if self.code_version:
            raise ValueError("only a store of code_version='' (the pipelines' per-version folders) "
                             "can be exported: the earlier format's keys carry no code version")
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        rows = self._db().execute("SELECT key, fn, params_type, params, result_type, result, finished_utc "
                                  "FROM runs ORDER BY key").fetchall()
        for key, fn, params_type, params, result_type, result, finished in rows:
            if fn_names is not None and fn not in fn_names:
                continue
            rec = dict(format=STORE_FORMAT, fn=fn, params_type=params_type, params=json.loads(params),
                       result_type=result_type, result=json.loads(result), finished_utc=finished)
            path = out / f"{key}.json"
            path.write_text(json.dumps(rec, sort_keys=True, indent=1) + "\n")
            written.append(path)
        return written

    def _import_json_records(self) -> None:
        """Copy the records of the earlier one-JSON-file-per-call format into the SQLite file."""
        files = sorted(self.directory.glob("*.json"))
        if not files:
            return
        have = self.keys()
        rows = []
        for path in files:
            if path.stem in have or path.name.startswith(".tmp-"):
                continue
            try:
                rec = json.loads(path.read_text())
            except (OSError, json.JSONDecodeError):
                continue  # not a record (a half-written temporary file of the old format)
            if not isinstance(rec, dict) or rec.get("format") != STORE_FORMAT:
                continue
            rows.append((path.stem, STORE_FORMAT, rec["fn"], rec["params_type"],
                         json.dumps(rec["params"], sort_keys=True), "", rec["result_type"],
                         json.dumps(rec["result"], sort_keys=True), rec.get("finished_utc", "")))
        if rows:
            db = self._db()
            with db:
                db.executemany("INSERT OR IGNORE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", rows)


class _Progress:
    """The progress line.  Its estimate of the time left is the elapsed time per computed run
    times the runs left, printed once every worker has finished a run (``workers``): before
    that one early finish among runs in flight would overstate the time per run up to
    ``workers``-fold."""

    def __init__(self, label: str, total: int, enabled: bool, workers: int = 1):
        self.label, self.total, self.enabled, self.workers = label, total, enabled, workers
        self.done = self.cached = 0
        self.start = time.perf_counter()

    def update(self, cached: bool = False) -> None:
        self.done += 1
        self.cached += int(cached)
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        computed = self.done - self.cached
        left = self.total - self.done
        eta = f", eta {elapsed / computed * left:.0f} s" if computed >= self.workers and left else ""
        end = "\n" if self.done == self.total else ""
        print(f"\r{self.label}: {self.done}/{self.total} done ({self.cached} from store), "
              f"elapsed {elapsed:.0f} s{eta}   ", end=end, file=sys.stderr, flush=True)


def run_many(fn, params_list, jobs: int | None = None, store=None, progress: bool = True,
             label: str | None = None) -> list:
    """Run ``fn`` on each parameter object, in parallel; results in input order.

    See the module docstring for the contract (determinism, store, progress).
    """
    params_list = list(params_list)
    if jobs is None:
        jobs = os.cpu_count() or 1
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    owned = store is not None and not isinstance(store, ResultStore)
    if owned:
        store = ResultStore(store)
    try:
        return _run(fn, params_list, jobs, store, progress, label)
    finally:
        if owned:
            store.close()


def _run(fn, params_list, jobs, store, progress, label) -> list:
    label = label or getattr(fn, "__name__", "runs")
    bar = _Progress(label, len(params_list), progress and bool(params_list))
    results: list = [None] * len(params_list)
    todo = []
    for k, p in enumerate(params_list):
        hit = store.get(fn, p) if store is not None else None
        if hit is not None:
            results[k] = hit
            bar.update(cached=True)
        else:
            todo.append(k)
    bar.workers = 1 if jobs == 1 or len(todo) <= 1 else min(jobs, len(todo))

    def finish(k, value):
        results[k] = value
        if store is not None:
            store.put(fn, params_list[k], value)
        bar.update()

    if jobs == 1 or len(todo) <= 1:
        for k in todo:
            finish(k, fn(params_list[k]))
        return results
    pool = _pool(jobs)
    futures = {pool.submit(fn, params_list[k]): k for k in todo}
    try:
        for fut in _cf.as_completed(futures):
            finish(futures[fut], fut.result())
    except BaseException:
        _drop_pool(jobs)
        raise
    return results


_POOLS: dict = {}


PR_SET_PDEATHSIG = 1   # <linux/prctl.h>


def _die_with_parent() -> None:
    """Worker initializer: on Linux, ask the kernel to send this worker SIGTERM when the
    process that started it dies, so a sweep whose parent is killed (``kill PID``, not
    only the whole process group) leaves no orphaned worker computing piles nobody will
    read.  Elsewhere a no-op."""
    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):   # no prctl: behave as before
        pass
    if os.getppid() == 1:               # the parent died before the call took effect
        os._exit(1)


def _pool(jobs: int) -> _cf.ProcessPoolExecutor:
    """A ``jobs``-worker spawn pool, kept for the next call (workers pay Numba's start-up once)."""
    if jobs not in _POOLS:
        _POOLS[jobs] = _cf.ProcessPoolExecutor(max_workers=jobs,
                                               mp_context=multiprocessing.get_context("spawn"),
                                               initializer=_die_with_parent)
    return _POOLS[jobs]


def _drop_pool(jobs: int) -> None:
    pool = _POOLS.pop(jobs, None)
    if pool is not None:
        pool.shutdown(wait=False, cancel_futures=True)


def shutdown_pools() -> None:
    """Shut the kept worker pools down (also done at interpreter exit)."""
    for jobs in list(_POOLS):
        pool = _POOLS.pop(jobs)
        pool.shutdown(wait=True, cancel_futures=True)


atexit.register(shutdown_pools)
