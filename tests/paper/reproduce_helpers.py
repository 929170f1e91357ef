"""``beetdem reproduce`` with fake pile runs, for the kill-and-resume acceptance test.

Run as ``python3 -m tests.paper.reproduce_helpers OUT STORE [OPTION ...]`` (from the repository
root): replaces the cylinder-lifting and unloading runs of
:mod:`beetdem.calibrate.beet_beet` by fakes (:func:`fake_angle`: a smooth function
of e, μs, μr plus a seed-dependent wobble, 0.1 s of sleep per call) and runs
``beetdem reproduce --quick --skip-beet-steel --jobs 1 --no-plot --out OUT
--store STORE [OPTION ...]``: the real pipeline (path, extension rule, CCD, ANOVA, optimum,
iso-response set, tables, tolerance report) on fake simulations.  Every call
appends ``"<tag> <run key>"`` to the file named by ``REPRODUCE_CALL_LOG``
(tag from ``REPRODUCE_TAG``).
"""

from __future__ import annotations

import math
import os
import sys
import time

from beetdem.calibrate import beet_beet
from beetdem.calibrate.runner import run_key


def fake_angle(params) -> float:
    """A smooth angle [deg] of the beet–beet (e, μs, μr), 31.41° at the paper's group d,
    plus ±0.5° depending on the packing seed."""
    bb = params.beet_beet
    return (31.41 + 8.0 * (bb.restitution - 0.55) + 60.0 * (bb.static_friction - 0.75)
            + 150.0 * (bb.rolling_friction - 0.08) + 0.5 * math.sin(1.7 * params.seed))


def _fake(params, fn) -> beet_beet.AngleRun:
    time.sleep(0.1)
    log = os.environ.get("REPRODUCE_CALL_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(f"{os.environ.get('REPRODUCE_TAG', '')} {run_key(fn, params)}\n")
    a = fake_angle(params)
    return beet_beet.AngleRun(angle_deg=a, std_deg=1.0, flank_angles_deg=(a - 1.0, a + 1.0),
                              wall_seconds=0.1, phases=(), retained_beets=0)


def fake_repose_run(params) -> beet_beet.AngleRun:
    return _fake(params, fake_repose_run)


def fake_unloading_run(params) -> beet_beet.AngleRun:
    return _fake(params, fake_unloading_run)


def fake_repose_pile_run(params) -> beet_beet.PileRun:
    """The verification runs' counterpart: the fake angle and a one-sphere "pile"."""
    a = _fake(params, fake_repose_pile_run)
    return beet_beet.PileRun(a.angle_deg, a.std_deg, a.flank_angles_deg, a.wall_seconds, a.phases,
                             a.retained_beets, elements=(0.0, 0.0, 0.05, 0.05))


def main(argv=None) -> int:
    from beetdem.cli import main as cli_main

    args = list(argv or sys.argv[1:])
    out, store, extra = args[0], args[1], args[2:]
    beet_beet.repose_run = fake_repose_run
    beet_beet.unloading_run = fake_unloading_run
    beet_beet.repose_pile_run = fake_repose_pile_run
    return cli_main(["reproduce", "--quick", "--skip-beet-steel", "--jobs", "1", "--no-plot",
                     "--out", out, "--store", store, *extra])


if __name__ == "__main__":
    sys.exit(main())
