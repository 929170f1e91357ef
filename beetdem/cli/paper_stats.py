"""``beetdem paper-stats``: the paper's statistics recomputed from its own tables.

Prints every reproduced equation and table entry next to the paper's printed
value, the difference and the tolerance (half a unit of the last printed digit);
``--json`` prints the same records for machines.  The computation is
:func:`beetdem.paper_stats.paper_comparisons`; this module only formats.
"""

from __future__ import annotations

import json

from beetdem.paper_stats import paper_comparisons

STATUS = {True: "ok", False: "DIFFERS", None: "info"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "paper-stats", help="recompute the paper's fits, ANOVA and errors from its tables",
        description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print machine-readable JSON records")
    p.set_defaults(func=run)


def _fmt(value) -> str:
    if value is None:
        return "-"
    if value == 0 or 1e-4 <= abs(value) < 1e6:
        return f"{value:.6g}"
    return f"{value:.4g}"


def summary(records) -> dict:
    counts = {"ok": 0, "DIFFERS": 0, "info": 0}
    for r in records:
        counts[STATUS[r.agrees]] += 1
    return {"agree": counts["ok"], "differ": counts["DIFFERS"], "info": counts["info"]}


def run(args) -> int:
    records = paper_comparisons()
    if args.json:
        print(json.dumps({"comparisons": [r.as_dict() for r in records], "summary": summary(records)}, indent=1))
        return 0
    header = f"{'quantity':<56} {'paper':>10} {'beetdem':>12} {'diff':>11} {'tol':>8}  status"
    section = None
    for r in records:
        if r.section != section:
            section = r.section
            print(f"\n== {section}\n{header}")
        paper = ("<" if r.relation == "below" else "") + (r.paper_text or "-")
        line = (f"{r.quantity:<56} {paper:>10} {_fmt(r.beetdem):>12} {_fmt(r.difference):>11} "
                f"{_fmt(r.tolerance) if r.relation == 'approx' else '':>8}  {STATUS[r.agrees]}")
        print(line + (f"  ({r.note})" if r.note and r.agrees is not True or r.relation == "info" else ""))
    s = summary(records)
    print(f"\n{s['agree']} agree, {s['differ']} differ (each explained in reference/paper/NOTES.md), "
          f"{s['info']} for information")
    return 0
