"""Compare the regenerated tables with the paper under ``reference/tolerances.toml``.

Table-driven: each ``[[check]]`` entry of the TOML file names a regenerated
table, a kind (``rows``, ``range``, ``max``; documented at the top of the TOML
file), its limits and the physical reason for them.  :func:`evaluate` turns
every entry into :class:`CheckRow` records (one per compared row), which the
CLI prints and the tests in ``tests/paper`` assert on.  A regenerated table
that does not exist yet gives one row with status ``missing``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from beetdem.reference import load_table, reference_dir

__all__ = ["CheckRow", "load_checks", "evaluate", "evaluate_check", "format_report", "tolerances_path"]


@dataclass(frozen=True)
class CheckRow:
    check: str
    item: str           # which row / value
    regenerated: float
    reference: str      # the paper value or the allowed range, as text
    difference: str
    status: str         # "pass" | "fail" | "missing"
    reason: str


def tolerances_path() -> Path:
    return reference_dir("paper").parent / "tolerances.toml"


def load_checks(path=None) -> list[dict]:
    path = Path(path) if path is not None else tolerances_path()
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    checks = data.get("check", [])
    names = [c.get("name") for c in checks]
    if len(set(names)) != len(names) or None in names:
        raise ValueError(f"{path}: every [[check]] needs a unique name, got {names}")
    return checks


def _filter(frame, selection: dict | None):
    for col, want in (selection or {}).items():
        if col not in frame.columns:
            raise ValueError(f"filter column {col!r} not in table (columns {list(frame.columns)})")
        want = want if isinstance(want, list) else [want]
        frame = frame[frame[col].isin(want)]
    return frame


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def evaluate_check(check: dict) -> list[CheckRow]:
    """The rows of one check (see the module docstring)."""
    name, kind, reason = check["name"], check["kind"], _one_line(check.get("reason", ""))
    try:
        regen = load_table("regenerated", check["regenerated"])
    except FileNotFoundError:
        return [CheckRow(name, check["regenerated"], math.nan, "", "", "missing", reason)]
    regen = _filter(regen, check.get("regen_filter"))
    rows = []
    if kind == "rows":
        kr, kp = check["key"]
        vr, vp = check["value"]
        paper = load_table("paper", check["paper"], (kp, vp))
        for _, prow in paper.iterrows():
            match = regen[(regen[kr] - prow[kp]).abs() < 1e-9]
            item = f"{kp} = {prow[kp]:g}"
            if match.empty:
                rows.append(CheckRow(name, item, math.nan, f"{prow[vp]:g}", "", "missing", reason))
                continue
            got, ref = float(match[vr].iloc[0]), float(prow[vp])
            diff = got - ref
            if "abs_tol" in check:
                ok, text = abs(diff) <= check["abs_tol"], f"{diff:+.3g} (limit ±{check['abs_tol']:g})"
            else:
                rel = diff / ref
                ok, text = abs(rel) <= check["rel_tol"], f"{100 * rel:+.1f} % (limit ±{100 * check['rel_tol']:g} %)"
            rows.append(CheckRow(name, item, got, f"{ref:g}", text, "pass" if ok else "fail", reason))
    elif kind in ("range", "max"):
        sel = _filter(regen, check.get("where"))
        col = check["column"]
        label_col = "experiment" if "experiment" in sel.columns else None
        if sel.empty:
            return [CheckRow(name, col, math.nan, "", "", "missing", reason)]
        for _, r in sel.iterrows():
            got = float(r[col])
            item = f"{r[label_col]}: {col}" if label_col else col
            if kind == "range":
                ok = check["min"] <= got <= check["max"]
                rows.append(CheckRow(name, item, got, f"[{check['min']:g}, {check['max']:g}]", "",
                                     "pass" if ok else "fail", reason))
            else:
                ok = abs(got) <= check["limit"]
                rows.append(CheckRow(name, item, got, f"<= {check['limit']:g}", "",
                                     "pass" if ok else "fail", reason))
    else:
        raise ValueError(f"check {name!r}: unknown kind {kind!r} (rows, range, max)")
    return rows


def evaluate(path=None) -> list[CheckRow]:
    return [row for check in load_checks(path) for row in evaluate_check(check)]


def format_report(rows: list[CheckRow]) -> str:
    out, last = [], None
    for r in rows:
        if r.check != last:
            out.append(f"\n{r.check}\n  reason: {r.reason}")
            last = r.check
        out.append(f"  {r.status.upper():7s} {r.item:42s} regenerated {r.regenerated:10.4g}  "
                   f"paper/limit {r.reference:>14s}  {r.difference}")
    n = {s: sum(r.status == s for r in rows) for s in ("pass", "fail", "missing")}
    out.append(f"\n{n['pass']} pass, {n['fail']} fail, {n['missing']} missing "
               f"(a report; the tests in tests/paper do the gating)")
    return "\n".join(out).lstrip("\n")
