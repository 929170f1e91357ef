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
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from beetdem.tolerance_report import evaluate, format_report, report_header

    rows = evaluate(args.tolerances, regenerated=args.regenerated)
    if args.json:
        print(json.dumps([asdict(r) for r in rows], indent=1, default=str))
    else:
        print(report_header(args.regenerated))
        print(format_report(rows))
    return 0
