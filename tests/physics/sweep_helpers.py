"""A cheap, slow, module-level sweep for the kill-and-resume tests of the run store.

Run as ``python3 -m tests.physics.sweep_helpers STORE JOBS N`` (from the repository
root): prints the results of ``run_many(slow_square, ...)`` as JSON on stdout.
Every finished call appends ``"<tag> <index>"`` to the file named by the
environment variable ``SWEEP_CALL_LOG`` (tag from ``SWEEP_TAG``), so a test can
count which calls were computed by which run.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class SlowParams:
    index: int
    scale: float = 1.5
    delay: float = 0.2  # [s] of sleep per call


@dataclass(frozen=True)
class SlowResult:
    index: int
    value: float
    parts: tuple


def slow_square(p: SlowParams) -> SlowResult:
    """Sleep ``p.delay`` s, log the call, return a value depending only on ``p``."""
    time.sleep(p.delay)
    log = os.environ.get("SWEEP_CALL_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(f"{os.environ.get('SWEEP_TAG', '')} {p.index}\n")
    return SlowResult(p.index, p.scale * p.index ** 2, (float(p.index), p.scale))


def sweep_params(n: int) -> list[SlowParams]:
    return [SlowParams(index=k) for k in range(n)]


def main(argv=None) -> int:
    from beetdem.calibrate.runner import run_many

    store, jobs, n = (argv or sys.argv[1:])[:3]
    results = run_many(slow_square, sweep_params(int(n)), jobs=int(jobs), store=store,
                       progress=False)
    print(json.dumps([asdict(r) for r in results]))
    return 0


if __name__ == "__main__":
    sys.exit(main())


def kill_group_once_stored(proc, count_stored, n: int, timeout: float, what: str) -> None:
    """SIGKILL ``proc``'s process group (parent and workers) as soon as ``count_stored()``
    reaches ``n``; fail if ``proc`` ends first or ``timeout`` [s] passes."""
    import signal

    deadline = time.monotonic() + timeout
    try:
        while count_stored() < n:
            assert proc.poll() is None, f"{what} ended before it could be killed: {proc.stderr.read()}"
            assert time.monotonic() < deadline, f"no {n} results stored within {timeout:g} s"
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
