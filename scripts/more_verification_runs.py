#!/usr/bin/env python3
"""More verification piles at a committed beet–beet set's Eq. 10 optimum (a declared study).

    python3 scripts/more_verification_runs.py reference/regenerated/large_ccd2 --runs 12 --jobs 2 \
        [--latest-start 02:58] [--store DIR]

The set folder must have a declared study (``STUDIES``: the two-pile and the ten-pile sets).

Reads the set's optimum (``beet_beet_optimum.csv``, rows ``eq10_optimum``: e, μs, μr and the
seeds of its committed runs), its fidelity and its beet–steel values (``table7.meta.json``),
and runs ``--runs`` more cylinder-lifting piles there with the verification family's next seeds,
through the pipeline's own run function (:func:`beetdem.calibrate.beet_beet.repose_run`, with
its step fallback) and run store (``DIR/beet-beet/<code version>/``: an interrupted study,
re-run, recomputes nothing finished).  Piles go out ``--jobs`` at a time; after each batch the
finished piles are written to ``optimum_more_runs.csv`` in the set's folder, with a sidecar.
No batch starts after ``--latest-start`` (UTC, HH:MM, today): the piles not started are listed
in the sidecar as not run.  Angles in degrees; the study's readings are in
``tests/paper/test_optimum_more_runs.py``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from beetdem.calibrate import beet_beet as bb
from beetdem.calibrate.beet_beet_tables import git_state
from beetdem.calibrate.runner import run_many
from beetdem.experiments.repose import repose_params, with_beet_beet
from beetdem.materials import Interaction

ROOT = Path(__file__).resolve().parents[1]
OUT_NAME = "optimum_more_runs.csv"
# the declared studies (NOTES.md) by set folder: a set without one is refused
STUDIES = {"large_ccd2": "NOTES.md, 'More verification runs at the two-pile set's Eq. 10 optimum'",
           "large_ccd10": "NOTES.md, 'More verification runs at the ten-pile set's Eq. 10 optimum'"}


def _optimum(set_dir: Path) -> tuple[np.ndarray, list[int], str]:
    opt = pd.read_csv(set_dir / "beet_beet_optimum.csv")
    rows = opt[opt["set"] == "eq10_optimum"]
    if rows.empty:
        raise SystemExit(f"error: {set_dir / 'beet_beet_optimum.csv'} has no eq10_optimum rows")
    x = rows[["restitution", "static_friction", "rolling_friction"]].to_numpy(float)
    if not np.allclose(x, x[0]):
        raise SystemExit("error: the eq10_optimum rows do not share one point")
    return x[0], [int(s) for s in rows.seed], str(rows.fidelity.iloc[0])


def _beet_steel(set_dir: Path) -> Interaction:
    s = json.loads((set_dir / "table7.meta.json").read_text())["beet_steel"]
    return Interaction(s["restitution"], s["static_friction"], s["rolling_friction"])


def _deadline(text: str | None):
    if text is None:
        return None
    h, m = (int(v) for v in text.split(":"))
    now = _dt.datetime.now(_dt.timezone.utc)
    return now.replace(hour=h, minute=m, second=0, microsecond=0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("set_dir", help="a committed beet-beet set's folder (reference/regenerated/...)")
    parser.add_argument("--runs", type=int, required=True, help="number of new piles")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes")
    parser.add_argument("--latest-start", default=None, metavar="HH:MM", help="no batch starts after this UTC time")
    parser.add_argument("--store", default=str(ROOT / "runs"), help="run store root (default runs/)")
    args = parser.parse_args(argv)
    if args.runs < 1 or args.jobs < 1:
        parser.error("--runs and --jobs must be positive")
    set_dir = Path(args.set_dir)
    if set_dir.name not in STUDIES:
        parser.error(f"no declared study for {set_dir.name!r} (NOTES.md); declared: {sorted(STUDIES)}")
    x, committed_seeds, fidelity = _optimum(set_dir)
    steel = _beet_steel(set_dir)
    base = repose_params(fidelity, beet_steel=steel)
    seeds = [max(committed_seeds) + 1 + k for k in range(args.runs)]
    store = Path(args.store) / "beet-beet" / bb.code_version()
    deadline = _deadline(args.latest_start)
    started = _dt.datetime.now(_dt.timezone.utc)
    load_before = os.getloadavg()
    rows, not_run = [], []
    for first in range(0, len(seeds), args.jobs):
        batch = seeds[first:first + args.jobs]
        if deadline is not None and _dt.datetime.now(_dt.timezone.utc) > deadline:
            not_run = seeds[first:]
            break
        plist = [with_beet_beet(base, *x, seed=s) for s in batch]
        results = run_many(bb.repose_run, plist, jobs=args.jobs, store=store,
                           label=f"piles {first + 1}-{first + len(batch)} of {len(seeds)}")
        for s, r in zip(batch, results):
            rows.append(dict(seed=s, restitution=x[0], static_friction=x[1], rolling_friction=x[2],
                             simulated_angle_deg=r.angle_deg, simulated_std_deg=r.std_deg,
                             dt_fraction=r.dt_fraction, retained_beets=r.retained_beets,
                             wall_seconds=r.wall_seconds, fidelity=fidelity))
        _write(set_dir, rows, seeds, [], x, committed_seeds, fidelity, steel, args, started, load_before)
    if not_run:   # the clock cut the study: say which piles were not started
        _write(set_dir, rows, seeds, not_run, x, committed_seeds, fidelity, steel, args, started, load_before)
    angles = np.array([r["simulated_angle_deg"] for r in rows])
    print(f"{len(rows)} piles at ({x[0]:g}, {x[1]:g}, {x[2]:g}): "
          + (f"mean {angles.mean():.2f} deg, sd {angles.std(ddof=1):.2f} deg" if len(rows) > 1 else "")
          + (f"; not run: {not_run}" if not_run else ""))
    return 0


def _write(set_dir, rows, seeds, not_run, x, committed_seeds, fidelity, steel, args, started, load_before):
    path = set_dir / OUT_NAME
    pd.DataFrame(rows).to_csv(path, index=False)
    meta = {"file": OUT_NAME,
            "generator": "scripts/more_verification_runs.py",
            "command": " ".join(["python3", "scripts/more_verification_runs.py", *sys.argv[1:]]),
            "study": STUDIES[set_dir.name],
            "point": [float(v) for v in x], "fidelity": fidelity,
            "committed_runs_seeds": committed_seeds, "seeds": seeds,
            "finished_seeds": [r["seed"] for r in rows], "not_run_seeds": not_run,
            "beet_steel": {"restitution": steel.restitution, "static_friction": steel.static_friction,
                           "rolling_friction": steel.rolling_friction},
            "code_version": bb.code_version(), "git": git_state(ROOT),
            "jobs": args.jobs, "latest_start_utc": args.latest_start,
            "started_utc": started.isoformat(timespec="seconds"),
            "written_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "load_average_before": list(load_before), "load_average_now": list(os.getloadavg())}
    path.with_suffix(".meta.json").write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    sys.exit(main())
