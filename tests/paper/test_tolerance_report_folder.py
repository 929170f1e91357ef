"""The tolerance report reads the folder it is given (issue 6, item 7: ``beetdem reproduce``
reports on its ``--out`` folder) and says which folder and which fidelity it read."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from beetdem.cli import main
from beetdem.cli.reproduce import write_report
from beetdem.reference import reference_dir
from beetdem.tolerance_report import evaluate, load_checks, regenerated_fidelity, report_header

pytestmark = pytest.mark.paper


@pytest.fixture
def folder(tmp_path):
    """A copy of reference/regenerated whose Table 3 row mu_s = 0.55 is 5 deg off the paper."""
    out = tmp_path / "regen"
    shutil.copytree(reference_dir("regenerated"), out)
    t3 = pd.read_csv(out / "table3.csv")
    t3.loc[(t3.static_friction_x2 - 0.55).abs() < 1e-9, "inclination_angle_y2_deg"] = 28.84 + 5.0
    t3.to_csv(out / "table3.csv", index=False)
    return out


def _row(rows, check, item):
    (r,) = [r for r in rows if r.check == check and r.item == item]
    return r


def test_the_report_is_evaluated_on_the_given_folder_not_on_reference_regenerated(folder):
    committed = _row(evaluate(), "table3_sliding_angles", "static_friction_x2 = 0.55")
    modified = _row(evaluate(regenerated=folder), "table3_sliding_angles", "static_friction_x2 = 0.55")
    assert modified.regenerated == pytest.approx(33.84)
    assert modified.status == "fail"
    assert committed.regenerated != pytest.approx(33.84)


def test_a_table_absent_from_the_folder_is_reported_missing(folder):
    (folder / "table8.csv").unlink()
    rows = [r for r in evaluate(regenerated=folder) if r.check.startswith("table8")]
    assert rows and all(r.status == "missing" for r in rows)


def test_present_only_leaves_out_the_checks_of_absent_tables_and_says_how_many(folder, capsys):
    (folder / "table8.csv").unlink()
    rows = evaluate(regenerated=folder, present_only=True)
    assert rows and not any(r.check.startswith("table8") for r in rows)
    assert not any(r.status == "missing" for r in rows if r.item == "table8")
    assert {r.check for r in rows} < {r.check for r in evaluate(regenerated=folder)}
    assert main(["tolerance-report", "--regenerated", str(folder), "--present-only"]) == 0
    n_table8 = sum(c["regenerated"] == "table8" for c in load_checks())
    assert f"{n_table8} checks left out: their tables are not in this folder" in capsys.readouterr().out


def test_the_report_names_the_folder_read_and_the_fidelity(folder):
    meta = json.loads((folder / "table7.meta.json").read_text())
    header = report_header(folder)
    assert str(folder.resolve()) in header
    assert f"{meta['fidelity']}: " in header
    assert regenerated_fidelity(folder)["table7"] == meta["fidelity"]
    assert regenerated_fidelity(folder)["table3"] == ""


def test_reproduce_writes_the_report_of_its_out_folder(folder):
    text = write_report(folder, "quick")
    md = (folder / "tolerance_report.md").read_text()
    data = json.loads((folder / "tolerance_report.json").read_text())
    assert str(folder.resolve()) in text and str(folder.resolve()) in md
    assert data["regenerated_dir"] == str(folder.resolve())
    row = [r for r in data["rows"] if r["check"] == "table3_sliding_angles"
           and r["item"] == "static_friction_x2 = 0.55"]
    assert row[0]["regenerated"] == pytest.approx(33.84) and row[0]["status"] == "fail"


def test_a_folder_that_does_not_exist_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere"):
        evaluate(regenerated=tmp_path / "nowhere")


def test_the_tolerance_report_command_reads_the_folder_given_by_regenerated(folder, capsys):
    from beetdem.cli import main

    assert main(["tolerance-report", "--regenerated", str(folder), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    (row,) = [r for r in rows if r["check"] == "table3_sliding_angles" and r["item"] == "static_friction_x2 = 0.55"]
    assert row["regenerated"] == pytest.approx(33.84) and row["status"] == "fail"
    assert main(["tolerance-report", "--regenerated", str(folder)]) == 0
    assert str(folder) in capsys.readouterr().out


def test_the_header_says_what_the_fidelity_of_the_tables_means(folder):
    """Each fidelity named in the sidecars is spelled out: beets, cylinder, lift speed,
    piles per run and verification runs (beetdem/calibrate/beet_beet.py)."""
    from beetdem.calibrate import beet_beet as bb
    from beetdem.experiments.repose import repose_params

    header = report_header(folder)
    for fid in set(regenerated_fidelity(folder).values()) & {"quick", "full", "large"}:
        p = repose_params(fid)
        line = next(ln for ln in header.splitlines() if ln.strip().startswith(f"{fid}: {p.n_beets} beets"))
        assert f"{bb.PILES_PER_POINT[fid]} pile(s) per run" in line
        assert f"{bb.VERIFY_RUNS[fid]} verification runs" in line
        assert f"{p.cylinder_radius:.3g} m cylinder" in line
