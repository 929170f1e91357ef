"""Compare the regenerated tables with the paper under ``reference/tolerances.toml``.

Table-driven: each ``[[check]]`` entry of the TOML file names a regenerated
table, a kind (``rows``, ``range``, ``max``, ``ranking``; documented at the top of
the TOML file), its limits and the physical reason for them.  A ``ranking`` entry is a
finding, not a gate: its status is ``agrees`` or ``differs`` (the paper's order of the
factors against beetdem's), never ``fail``.  :func:`evaluate` turns
every entry into :class:`CheckRow` records (one per compared row), which the
CLI prints and the tests in ``tests/paper`` assert on.  A regenerated table
that does not exist yet gives one row with status ``missing``.

The regenerated tables are read from ``regenerated`` (a folder; default
``reference/regenerated``), e.g. the ``--out`` folder ``beetdem reproduce`` has
just written; the paper's tables always come from ``reference/paper``.
:func:`report_header` names the folder read and the fidelity of its tables
(from their ``.meta.json`` sidecars), and :func:`report_json` bundles both with
the rows.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

from beetdem.reference import load_table, reference_dir

__all__ = ["CheckRow", "load_checks", "evaluate", "evaluate_check", "format_report", "tolerances_path",
           "regenerated_fidelity", "report_header", "report_json"]


@dataclass(frozen=True)
class CheckRow:
    check: str
    item: str           # which row / value
    regenerated: float
    reference: str      # the paper value or the allowed range, as text
    difference: str
    status: str         # "pass" | "fail" | "missing"; a ranking: "agrees" | "differs" | "missing"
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


def _regenerated_dir(regenerated) -> Path:
    if regenerated is None:
        return reference_dir("regenerated")
    folder = Path(regenerated)
    if not folder.is_dir():
        raise FileNotFoundError(f"regenerated folder {folder} not found")
    return folder


def _load_regenerated(folder: Path, name: str) -> pd.DataFrame:
    path = folder / (name if name.endswith(".csv") else f"{name}.csv")
    if not path.is_file():
        raise FileNotFoundError(f"regenerated table {path} not found")
    return pd.read_csv(path)


def evaluate_check(check: dict, regenerated=None) -> list[CheckRow]:
    """The rows of one check (see the module docstring); ``regenerated`` the folder of
    the regenerated tables (default ``reference/regenerated``)."""
    name, kind, reason = check["name"], check["kind"], _one_line(check.get("reason", ""))
    folder = _regenerated_dir(regenerated)
    try:
        regen = _load_regenerated(folder, check["regenerated"])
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
        if sel.empty or col not in sel.columns:   # a table written before the check existed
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
    elif kind == "ranking":
        rows.append(_ranking_row(check, regen, reason))
    else:
        raise ValueError(f"check {name!r}: unknown kind {kind!r} (rows, range, max, ranking)")
    return rows


def _values(frame, key: str, column: str, items) -> dict | None:
    out = {}
    for it in items:
        match = frame[frame[key].astype(str) == str(it)]
        if match.empty or column not in frame.columns or not math.isfinite(float(match[column].iloc[0])):
            return None
        out[it] = float(match[column].iloc[0])
    return out


def _ranking_row(check: dict, regen: pd.DataFrame, reason: str) -> CheckRow:
    """The order of ``items`` by ``value`` (largest first) in the regenerated and the paper
    table, joined on ``key``.  ``regenerated`` is Spearman's rank correlation of the two
    orders (1 = same order, −1 = reversed); with ``p_column`` the difference text says
    when no regenerated item is significant at 5 % (its order is then a draw)."""
    (kr, kp), (vr, vp), items = check["key"], check["value"], list(check["items"])
    labels = check.get("labels", {})
    paper = _values(load_table("paper", check["paper"]), kp, vp, items)
    ours = _values(regen, kr, vr, items)
    if paper is None or ours is None:
        return CheckRow(check["name"], f"order by {vr}", math.nan, "", "", "missing", reason)

    def order(vals):
        return sorted(items, key=lambda i: -vals[i])

    po, ro = order(paper), order(ours)
    n = len(items)
    rho = 1.0 - 6.0 * sum((po.index(i) - ro.index(i)) ** 2 for i in items) / (n * (n * n - 1)) if n > 1 else 1.0

    def text(o):
        return " > ".join(f"{i} ({labels[i]})" if i in labels else str(i) for i in o)

    diff = "beetdem: " + text(ro) + f" ({vr} " + ", ".join(f"{ours[i]:.3g}" for i in ro) + ")"
    if "p_column" in check:
        p = _values(regen, kr, check["p_column"], items)
        if p is not None and min(p.values()) >= 0.05:
            diff += "; no item significant at 5 %, so the order is a draw"
    return CheckRow(check["name"], f"order by {vr}", rho, " > ".join(po), diff,
                    "agrees" if po == ro else "differs", reason)


def evaluate(path=None, regenerated=None, present_only: bool = False) -> list[CheckRow]:
    """Every check of the TOML file ``path`` (default reference/tolerances.toml) on the
    tables in the folder ``regenerated`` (default reference/regenerated); with
    ``present_only``, only the checks whose table is in that folder (a folder holding one
    pipeline's tables, e.g. ``reference/regenerated/large``)."""
    folder = _regenerated_dir(regenerated)
    checks = [c for c in load_checks(path) if not present_only or table_present(c, folder)]
    return [row for check in checks for row in evaluate_check(check, folder)]


def table_present(check: dict, folder: Path) -> bool:
    """Whether the regenerated table that ``check`` reads is in ``folder``."""
    name = check["regenerated"]
    return (folder / (name if name.endswith(".csv") else f"{name}.csv")).is_file()


def regenerated_fidelity(regenerated=None) -> dict[str, str]:
    """Table stem -> fidelity of each regenerated table in the folder, from its sidecar
    ``<stem>.meta.json`` (key ``fidelity``, else ``settings.fidelity``); tables with no
    stated fidelity (the beet–steel ones: a single fidelity) map to ``""``."""
    folder = _regenerated_dir(regenerated)
    out = {}
    for csv in sorted(folder.glob("*.csv")):
        meta, fid = csv.with_suffix(".meta.json"), ""
        if meta.is_file():
            try:
                data = json.loads(meta.read_text())
            except json.JSONDecodeError as exc:
                raise ValueError(f"{meta}: not JSON ({exc})") from exc
            fid = data.get("fidelity") or (data.get("settings") or {}).get("fidelity") or ""
        out[csv.stem] = str(fid)
    return out


def _ccd_piles(folder: Path) -> int | None:
    """Piles per CCD run when the set overrode its fidelity's (table7's sidecar, ``--ccd-piles``)."""
    side = folder / "table7.meta.json"
    if not side.is_file():
        return None
    return json.loads(side.read_text()).get("settings", {}).get("ccd_piles")


def report_header(regenerated=None) -> str:
    """Which folder the report read, and the fidelity of its tables."""
    folder = _regenerated_dir(regenerated)
    fids = regenerated_fidelity(folder)
    by = {}
    for stem, fid in fids.items():
        by.setdefault(fid or "not stated (single-fidelity tables)", []).append(stem)
    parts = [f"{fid}: {', '.join(stems)}" for fid, stems in sorted(by.items())]
    from beetdem.calibrate.beet_beet import fidelity_text
    from beetdem.experiments.repose import FIDELITIES

    ccd_piles = _ccd_piles(folder)
    defined = [f"  {fidelity_text(f, ccd_piles)}" for f in sorted(set(fids.values())) if f in FIDELITIES]
    return (f"regenerated tables read from {folder.resolve()}\n"
            f"fidelity: {'; '.join(parts) if parts else 'no tables'}"
            + ("\n" + "\n".join(defined) if defined else ""))


def report_json(rows: list[CheckRow], regenerated=None) -> str:
    """The report as JSON: the folder read, the fidelity of each table, and the rows."""
    folder = _regenerated_dir(regenerated)
    return json.dumps({"regenerated_dir": str(folder.resolve()),
                       "fidelity": regenerated_fidelity(folder),
                       "rows": [asdict(r) for r in rows]}, indent=1, default=str)


def format_report(rows: list[CheckRow]) -> str:
    out, last = [], None
    for r in rows:
        if r.check != last:
            out.append(f"\n{r.check}\n  reason: {r.reason}")
            last = r.check
        out.append(f"  {r.status.upper():7s} {r.item:42s} regenerated {r.regenerated:10.4g}  "
                   f"paper/limit {r.reference:>14s}  {r.difference}")
    n = {s: sum(r.status == s for r in rows) for s in ("pass", "fail", "missing", "agrees", "differs")}
    findings = (f", findings: {n['agrees']} agree with the paper, {n['differs']} differ (not failures)"
                if n["agrees"] + n["differs"] else "")
    out.append(f"\n{n['pass']} pass, {n['fail']} fail, {n['missing']} missing{findings} "
               f"(a report; the tests in tests/paper do the gating)")
    return "\n".join(out).lstrip("\n")
