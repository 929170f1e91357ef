#!/usr/bin/env python3
"""Regenerate ``reference/regenerated/`` from beetdem's own simulations, stage by stage.

    python3 scripts/regenerate_reference.py --stage beet-steel [--jobs N] [--store DIR]
    python3 scripts/regenerate_reference.py --stage report [--plot]
    python3 scripts/regenerate_reference.py --list

Each stage is a function ``stage_<name>(args, outdir) -> list[Path]`` registered
in :data:`STAGES`; it writes its CSV files and, next to each, a sidecar
``<name>.meta.json`` naming the generator, the date, the git commit (and
whether the tree was dirty), the settings and the input geometry.  The CSVs
stay plain (no comment lines) so that ``beetdem.reference.load_table`` reads
them.  Stages of other pipelines (beet–beet, issue 6) are added the same way.

``--store DIR`` keeps every finished run in SQLite files (``runs.sqlite``, see
:mod:`beetdem.calibrate.runner`) under ``DIR/beet-steel/<code version>/`` and
``DIR/beet-beet/<code version>/`` (the code version a hash of the sources the runs
depend on), so an interrupted regeneration, re-run, computes only what is missing
and a code change never reuses stale runs.  The ``report`` stage writes the
tolerance report of the output folder (``tolerance_report.md`` and ``.json``) and,
with ``--plot``, the figures into ``<outdir>/figures``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUTDIR = ROOT / "reference" / "regenerated"


def git_state() -> dict:
    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True).stdout
    status = git("status", "--porcelain", "--untracked-files=no").splitlines()
    return {"commit": git("rev-parse", "HEAD").strip(), "dirty_files": [l[3:] for l in status if l.strip()]}


def file_sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def write_table(frame, path: Path, meta: dict) -> list[Path]:
    """Write ``frame`` to ``path`` (CSV) and its sidecar ``path.with_suffix('.meta.json')``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)
    side = path.with_suffix(".meta.json")
    side.write_text(json.dumps(dict(meta, file=path.name), indent=1, sort_keys=True, default=str) + "\n")
    return [path, side]


def common_meta(stage: str, settings: dict) -> dict:
    return {"generator": f"scripts/regenerate_reference.py --stage {stage}",
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "git": git_state(), "python": sys.version.split()[0], "settings": settings}


def beet_steel_code_version() -> str:
    """Short SHA-256 of the sources the beet-steel runs depend on (engine, materials,
    bodies, the drop/slide/roll experiments), as code (beetdem.calibrate.source_version:
    comments and docstrings do not count): the beet-steel store's folder name (the
    template files are keyed by beetdem.calibrate.beet_steel.geometry_key below it)."""
    pkg = ROOT / "beetdem"
    files = sorted([*pkg.glob("engine/*.py"), pkg / "materials.py", pkg / "bodies.py",
                    *(pkg / "experiments" / f for f in ("common.py", "drop.py", "slide.py", "roll.py",
                                                        "phases.py"))])
    from beetdem.calibrate.source_version import source_version

    return source_version([f for f in files if f.is_file()])


def stage_beet_steel(args, outdir: Path) -> list[Path]:
    """Tables 2-4, the fits (Eqs. 6-8), calibrated e, mu_s, mu_r and the validation runs."""
    from dataclasses import asdict

    from beetdem.calibrate import beet_steel as bs
    from beetdem.experiments import drop, roll, slide
    from beetdem.geometry.templates import CLUMP_FILE, PAIR_FILE, REFERENCE_DIR

    t0 = time.perf_counter()
    store = Path(args.store) / "beet-steel" / beet_steel_code_version() if args.store else None
    cal = bs.calibrate_beet_steel(jobs=args.jobs, store=store, progress=True)
    wall = time.perf_counter() - t0
    settings = {"jobs": args.jobs, "wall_seconds": round(wall, 1),
                "store": args.store,  # finished runs reused from it are not re-timed
                "replicates": {name: spec.replicates for name, spec in bs.SWEEPS.items()},
                "validation_runs": asdict(bs.VALIDATION_RUNS), "validation_seed": bs.VALIDATION_SEED,
                "max_extension_steps": bs.MAX_EXTENSION,
                "drop_defaults": asdict(drop.DropParams()), "slide_defaults": asdict(slide.SlideParams()),
                "roll_defaults": asdict(roll.RollParams()),
                "geometry": {CLUMP_FILE: file_sha256(REFERENCE_DIR / CLUMP_FILE),
                             PAIR_FILE: file_sha256(REFERENCE_DIR / PAIR_FILE)},
                "targets": bs.measured_targets()}
    meta = common_meta("beet-steel", settings)
    written = []
    for name, table in cal.tables.items():
        written += write_table(bs.table_frame(table), outdir / f"{name}.csv",
                               dict(meta, sweep=asdict(table.spec), extension=table.extended))
    written += write_table(bs.fits_frame(cal), outdir / "beet_steel_fits.csv", meta)
    written += write_table(bs.validation_frame(cal), outdir / "beet_steel_validation.csv", meta)
    written += write_table(bs.calibrated_frame(cal), outdir / "calibrated_beet_steel.csv", meta)
    print(f"beet-steel: e = {cal.restitution:.4f}, mu_s = {cal.static_friction:.4f}, "
          f"mu_r = {cal.rolling_friction:.4f}; {wall:.0f} s", file=sys.stderr)
    return written


def stage_beet_beet(args, outdir: Path) -> list[Path]:
    """Tables 5-8, Eq. 9, the Eq. 10 optimum + verification, the iso-response set, the unloading validation."""
    import pandas as pd

    from beetdem.calibrate.beet_beet import calibrate_beet_beet
    from beetdem.calibrate.beet_beet_tables import format_summary, write_power_table, write_tables
    from beetdem.materials import BEET_STEEL, Interaction

    fidelity = getattr(args, "fidelity", None) or "full"
    cal = outdir / "calibrated_beet_steel.csv"
    if cal.is_file():
        row = pd.read_csv(cal).iloc[0]
        steel, source = Interaction(float(row.restitution), float(row.static_friction),
                                    float(row.rolling_friction)), cal.name
    else:
        steel, source = BEET_STEEL, "paper values (no calibrated_beet_steel.csv)"
    store = Path(args.store) / "beet-beet" if args.store else None
    result = calibrate_beet_beet(fidelity, jobs=args.jobs, store=store, progress=True, beet_steel=steel)
    print(format_summary(result), file=sys.stderr)
    written = write_tables(result, outdir, generator=f"scripts/regenerate_reference.py --stage beet-beet "
                           f"--fidelity {fidelity}", settings={"jobs": args.jobs, "beet_steel_source": source})
    return written + write_power_table(outdir)


def stage_unloading(args, outdir: Path) -> list[Path]:
    """Only the unloading rows of beet_beet_validation.csv, re-run with the current design (not in the default run)."""
    from beetdem.calibrate.beet_beet_tables import rerun_unloading_validation

    store = Path(args.store) / "unloading" if args.store else None
    return rerun_unloading_validation(outdir, jobs=args.jobs, store=store,
                                      generator="scripts/regenerate_reference.py --stage unloading")


def stage_report(args, outdir: Path) -> list[Path]:
    """Tolerance report of the output folder (Markdown + JSON); with --plot, the figures."""
    from beetdem.cli.reproduce import beet_steel_values, write_figures, write_report

    fidelity = getattr(args, "fidelity", None) or "full"
    print(write_report(outdir, fidelity), file=sys.stderr)
    written = [outdir / "tolerance_report.md", outdir / "tolerance_report.json"]
    if getattr(args, "plot", False):
        written += write_figures(outdir, fidelity, beet_steel_values(outdir)[0], True)
    return written


STAGES = {"beet-steel": stage_beet_steel, "beet-beet": stage_beet_beet, "report": stage_report,
          "unloading": stage_unloading}
DEFAULT_STAGES = ("beet-steel", "beet-beet", "report")
"""The stages run without --stage (beet-beet already includes the unloading rows)."""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stage", action="append", choices=sorted(STAGES),
                        help="stage to run (repeatable; default: " + ", ".join(DEFAULT_STAGES) + ")")
    parser.add_argument("--list", action="store_true", help="list the stages and exit")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default all cores)")
    parser.add_argument("--store", default=None, help="resumable result store directory (default none)")
    parser.add_argument("--fidelity", choices=("quick", "full", "large"), default="full",
                        help="beet-beet stage: pile size (default full)")
    parser.add_argument("--outdir", default=str(OUTDIR), help="output directory (reference/regenerated)")
    parser.add_argument("--plot", action="store_true",
                        help="report stage: also write the figures (needs matplotlib; re-simulates one pile)")
    args = parser.parse_args(argv)
    if args.list:
        for name, fn in STAGES.items():
            print(f"{name}: {fn.__doc__.splitlines()[0]}")
        return 0
    for stage in args.stage or list(DEFAULT_STAGES):
        for path in STAGES[stage](args, Path(args.outdir)):
            print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
