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
    end of the interpreter, closes it).

``ResultStore(directory)``
    A directory of one JSON file per finished call, named by :func:`run_key`
    (a SHA-256 of the function's qualified name and the parameters).  A call
    whose file exists is never recomputed: its result is rebuilt from the
    file.  Results must be dataclass instances whose fields are JSON-encodable
    numbers, strings, booleans, ``None`` or tuples/lists of them; tuples come
    back as tuples.  Files are written atomically (temporary file + rename),
    so an interrupted sweep leaves only whole files.  ``store`` may be given as
    a ``ResultStore`` or a path.

``run_key(fn, params) -> str``
    The hexadecimal key of one call (stable across processes and sessions:
    it hashes ``module.qualname`` of ``fn`` and of the params class, and the
    params' fields as sorted JSON; floats by ``repr``).

Nothing here knows about DEM: any picklable ``fn`` of a dataclass works.
"""

from __future__ import annotations

import atexit
import concurrent.futures as _cf
import dataclasses
import hashlib
import importlib
import json
import multiprocessing
import os
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["run_many", "ResultStore", "run_key", "shutdown_pools"]

STORE_FORMAT = "beetdem-run-1"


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


def run_key(fn, params) -> str:
    """SHA-256 hex key of the call ``fn(params)``."""
    if not (dataclasses.is_dataclass(params) and not isinstance(params, type)):
        raise TypeError(f"params must be a dataclass instance, got {type(params).__name__}")
    payload = {"fn": _qualname(fn), "params_type": _qualname(type(params)), "params": _plain(params)}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _tuples(value):
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


class ResultStore:
    """A directory holding one JSON file per finished call (see the module docstring)."""

    def __init__(self, directory):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.json"

    def get(self, fn, params):
        """The stored result of ``fn(params)``, or ``None`` if it has not finished."""
        path = self.path(run_key(fn, params))
        if not path.is_file():
            return None
        record = json.loads(path.read_text())
        if record.get("format") != STORE_FORMAT:
            raise ValueError(f"{path}: not a beetdem run record (format {record.get('format')!r})")
        module, _, name = record["result_type"].rpartition(".")
        cls = getattr(importlib.import_module(module), name)
        return cls(**{k: _tuples(v) for k, v in record["result"].items()})

    def put(self, fn, params, result) -> Path:
        """Write the result of ``fn(params)`` atomically; returns the file written."""
        if not (dataclasses.is_dataclass(result) and not isinstance(result, type)):
            raise TypeError(f"only dataclass results can be stored, got {type(result).__name__}")
        if "<locals>" in type(result).__qualname__:
            raise TypeError("result classes must be defined at module level to be stored")
        key = run_key(fn, params)
        record = {"format": STORE_FORMAT, "fn": _qualname(fn), "params_type": _qualname(type(params)),
                  "params": _plain(params), "result_type": _qualname(type(result)),
                  "result": _plain(result), "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                        time.gmtime())}
        fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=".tmp-", suffix=".json")
        with os.fdopen(fd, "w") as fh:
            json.dump(record, fh, indent=1, sort_keys=True)
        os.replace(tmp, self.path(key))
        return self.path(key)

    def __len__(self) -> int:
        return sum(1 for _ in self.directory.glob("*.json"))


class _Progress:
    def __init__(self, label: str, total: int, enabled: bool):
        self.label, self.total, self.enabled = label, total, enabled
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
        eta = f", eta {elapsed / computed * left:.0f} s" if computed and left else ""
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
    if store is not None and not isinstance(store, ResultStore):
        store = ResultStore(store)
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


def _pool(jobs: int) -> _cf.ProcessPoolExecutor:
    """A ``jobs``-worker spawn pool, kept for the next call (workers pay Numba's start-up once)."""
    if jobs not in _POOLS:
        _POOLS[jobs] = _cf.ProcessPoolExecutor(max_workers=jobs,
                                               mp_context=multiprocessing.get_context("spawn"))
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
