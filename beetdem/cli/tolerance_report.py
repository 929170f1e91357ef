"""``beetdem tolerance-report``: regenerated tables vs the paper under reference/tolerances.toml.

Prints one line per compared row (pass/fail, the values, the difference and
its limit) and the physical reason of each check; always exits 0 — it is a
report, the tests in ``tests/paper`` do the gating.
"""

from __future__ import annotations

import json
from dataclasses import asdict


def register(subparsers) -> None:
    p = subparsers.add_parser("tolerance-report", help="compare regenerated tables with the paper",
                              description=__doc__.splitlines()[0])
    p.add_argument("--tolerances", default=None, help="TOML file (default reference/tolerances.toml)")
    p.add_argument("--regenerated", default=None, metavar="DIR",
                   help="folder of regenerated tables (default reference/regenerated)")
    p.add_argument("--present-only", action="store_true",
                   help="leave out the checks whose table is not in the folder (and say how many)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from beetdem.tolerance_report import (_regenerated_dir, evaluate, format_report, load_checks,
                                          report_header, table_present)

    rows = evaluate(args.tolerances, regenerated=args.regenerated, present_only=args.present_only)
    if args.json:
        print(json.dumps([asdict(r) for r in rows], indent=1, default=str))
        return 0
    print(report_header(args.regenerated))
    print(format_report(rows))
    if args.present_only:
        folder = _regenerated_dir(args.regenerated)
        left_out = sum(not table_present(c, folder) for c in load_checks(args.tolerances))
        print(f"{left_out} checks left out: their tables are not in this folder")
    return 0
