"""``beetdem paper-stats``: runs in-process, prints every comparison, and every
disagreement it reports is one explained in reference/paper/NOTES.md."""

import json
import re

import pytest

from beetdem.cli import main
from beetdem.paper_stats import paper_comparisons
from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper


def test_paper_stats_prints_a_table_and_returns_0(capsys):
    assert main(["paper-stats"]) == 0
    out = capsys.readouterr().out
    assert "== 3.4.3 Table 8 (type III SS)" in out
    assert re.search(r"^A sum_of_squares\s+118\.47\s+118\.472", out, re.M)
    assert re.search(r"\d+ agree, \d+ differ", out)


def test_paper_stats_json_parses_and_matches_the_records(capsys):
    assert main(["paper-stats", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    records = paper_comparisons()
    assert len(data["comparisons"]) == len(records)
    assert sum(data["summary"].values()) == len(records)
    first = data["comparisons"][0]
    assert set(first) >= {"section", "quantity", "paper", "beetdem", "difference", "tolerance", "agrees"}
    assert first["beetdem"] == pytest.approx(records[0].beetdem)


def test_every_reported_disagreement_cites_an_item_of_notes():
    notes = (reference_dir("paper") / "NOTES.md").read_text()
    items = set(re.findall(r"^\s*(\d+)\. \*\*|^(\d+)\. ", notes, re.M))
    numbers = {a or b for a, b in items}
    differing = [r for r in paper_comparisons() if r.agrees is False]
    assert differing, "the paper has known inconsistencies; none reported"
    for r in differing:
        m = re.search(r"NOTES\.md item (\d+)", r.note)
        assert m and m.group(1) in numbers, f"{r.quantity}: disagreement without a NOTES.md item ({r.note!r})"


def test_paper_stats_with_a_missing_column_is_a_one_line_error(tmp_path, monkeypatch, capsys):
    import shutil

    import beetdem.reference as ref

    paper = tmp_path / "paper"
    shutil.copytree(reference_dir("paper"), paper)
    t2 = paper / "table2_restitution.csv"
    t2.write_text(t2.read_text().replace("rebound_height_y1_mm", "rebound_mm"))
    monkeypatch.setattr(ref, "reference_dir", lambda kind="paper": tmp_path / kind)
    assert main(["paper-stats"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "table2_restitution.csv lacks column(s) 'rebound_height_y1_mm'" in err
