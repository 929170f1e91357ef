"""``beetdem beet`` and ``beetdem clump`` from the command line."""

import importlib.util
import json
import sys

import numpy as np
import pytest

from beetdem.cli import main
from beetdem.geometry import load_template

pytestmark = pytest.mark.physics


@pytest.fixture(scope="module")
def small_beet(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "beet.stl"
    assert main(["beet", "--out", str(path), "--mass-g", "600"]) == 0
    return path


def test_beet_writes_the_representative_mesh(tmp_path, capsys):
    out = tmp_path / "beet.stl"
    assert main(["beet", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert out.is_file()
    assert report["width"] == pytest.approx(0.13321) and report["sphericity_index"] == pytest.approx(0.88)


def test_clump_prints_the_quality_table_and_writes_csv_and_sidecar(small_beet, tmp_path, capsys):
    out = tmp_path / "beet.csv"
    code = main(["clump", str(small_beet), "--spheres", "6", "--rmin-mm", "15", "--rmax-mm", "45",
                 "--pitch-mm", "5", "--quality-pitch-mm", "3", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0
    assert "union / mesh volume [%]" in text and "mesh -> clump surface mean / max [mm]" in text
    t = load_template(out)
    assert t.n_elements == 6 and np.all((t.radii >= 0.015) & (t.radii <= 0.045))
    assert t.mass == pytest.approx(0.6, rel=1e-6)                  # STL stores float32 vertices
    assert t.metadata["source_mesh"]["file"] == "beet.stl"


def test_clump_json_output_is_machine_readable(small_beet, tmp_path, capsys):
    out = tmp_path / "b.csv"
    assert main(["clump", str(small_beet), "--spheres", "3", "--rmin-mm", "15", "--rmax-mm", "45",
                 "--pitch-mm", "6", "--quality-pitch-mm", "4", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["quality"]["n_spheres"] == 3


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None, reason="matplotlib not installed")
def test_clump_plot_saves_a_picture(small_beet, tmp_path):
    png = tmp_path / "beet.png"
    assert main(["clump", str(small_beet), "--spheres", "3", "--rmin-mm", "15", "--rmax-mm", "45",
                 "--pitch-mm", "6", "--quality-pitch-mm", "4", "--out", str(tmp_path / "b.csv"), "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (["--spheres", "0"], "--spheres"),
    (["--rmin-mm", "50", "--rmax-mm", "20"], "exceeds"),
    (["--density", "-1"], "density"),
])
def test_bad_clump_options_exit_2_with_one_line(small_beet, tmp_path, capsys, args, message):
    code = main(["clump", str(small_beet), "--out", str(tmp_path / "x.csv"), "--pitch-mm", "8", *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_missing_mesh_file_exits_2(tmp_path, capsys):
    assert main(["clump", str(tmp_path / "none.stl"), "--out", str(tmp_path / "x.csv")]) == 2
    assert "not found" in capsys.readouterr().err


def test_plot_without_matplotlib_is_a_clear_error(small_beet, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)       # makes `import matplotlib` fail
    code = main(["clump", str(small_beet), "--out", str(tmp_path / "x.csv"), "--plot", str(tmp_path / "x.png")])
    assert code == 2 and "needs matplotlib" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()
