"""``beetdem reproduce [--quick|--full] [--jobs N] [--out DIR] [--store DIR]``: every table of the paper.

1. the beet–steel stage of scripts/regenerate_reference.py (Tables 2–4, Eqs. 6–8,
   calibrated_beet_steel.csv, the beet–steel validation);
2. the beet–beet pipeline (Tables 5–8, Eq. 9, Eq. 10 + verification, the
   iso-response set, the unloading validation) with the beet–steel values just
   calibrated (the paper's 0.508, 0.757, 0.099 if calibrated_beet_steel.csv is absent);
3. the tolerance report (Markdown and JSON next to the tables, and printed).

Resumable: every finished simulation is stored in ``--store`` (default ``runs/`` at
the repository root, one folder per pipeline and code version); killing the command
and starting it again recomputes no finished run.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

from beetdem.cli import UserError

ROOT = Path(__file__).resolve().parents[2]


def register(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="regenerate every table of the paper and print the tolerance report",
                              description=__doc__.splitlines()[0])
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="fidelity", action="store_const", const="quick",
                      help="quick fidelity: 120 beets per pile instead of 250 (default)")
    mode.add_argument("--full", dest="fidelity", action="store_const", const="full",
                      help="full fidelity (250 beets per pile)")
    p.set_defaults(fidelity="quick")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--out", default=None, metavar="DIR", help="output folder (default reference/regenerated)")
    p.add_argument("--store", default=None, metavar="DIR", help="run store (default runs/ at the repository root)")
    p.add_argument("--skip-beet-steel", action="store_true",
                   help="reuse the beet–steel tables already in the output folder")
    p.set_defaults(func=run)


def _regeneration_script():
    path = ROOT / "scripts" / "regenerate_reference.py"
    if not path.is_file():
        raise UserError(f"{path} not found: beetdem reproduce needs a checkout of the repository")
    spec = importlib.util.spec_from_file_location("_beetdem_regenerate_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def beet_steel_values(outdir: Path):
    """(Interaction, source text): beetdem's calibrated beet–steel values, else the paper's."""
    import pandas as pd

    from beetdem.materials import BEET_STEEL, Interaction

    path = outdir / "calibrated_beet_steel.csv"
    if not path.is_file():
        return BEET_STEEL, "the paper's 0.508, 0.757, 0.099 (no calibrated_beet_steel.csv)"
    row = pd.read_csv(path).iloc[0]
    inter = Interaction(restitution=float(row.restitution), static_friction=float(row.static_friction),
                        rolling_friction=float(row.rolling_friction))
    return inter, f"beetdem's calibrated values from {path.name}"


def run(args) -> int:
    from beetdem.calibrate.beet_beet import calibrate_beet_beet
    from beetdem.calibrate.beet_beet_tables import format_summary, write_tables
    from beetdem.tolerance_report import evaluate, format_report

    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")
    outdir = Path(args.out) if args.out else ROOT / "reference" / "regenerated"
    store = Path(args.store) if args.store else ROOT / "runs"
    t0 = time.perf_counter()
    if not args.skip_beet_steel:
        script = _regeneration_script()
        ns = argparse.Namespace(jobs=args.jobs, store=str(store / "beet-steel"), outdir=str(outdir),
                                fidelity=args.fidelity)
        for path in script.STAGES["beet-steel"](ns, outdir):
            print(f"wrote {path}", file=sys.stderr)
    beet_steel, source = beet_steel_values(outdir)
    print(f"beet–steel parameters for the beet–beet stage: {source}", file=sys.stderr)
    result = calibrate_beet_beet(args.fidelity, jobs=args.jobs, store=store / "beet-beet",
                                 progress=True, beet_steel=beet_steel)
    written = write_tables(result, outdir, generator=f"beetdem reproduce --{args.fidelity}",
                           settings={"jobs": args.jobs, "beet_steel_source": source})
    for path in written:
        print(f"wrote {path}", file=sys.stderr)
    print(format_summary(result))
    rows = evaluate()
    report = format_report(rows)
    (outdir / "tolerance_report.md").write_text(
        f"# Tolerance report ({args.fidelity} fidelity)\n\n```\n{report}\n```\n")
    (outdir / "tolerance_report.json").write_text(json.dumps([asdict(r) for r in rows], indent=1, default=str))
    print(f"\ntolerance report ({args.fidelity} fidelity; reads reference/regenerated):\n{report}")
    print(f"\nwall time {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0
