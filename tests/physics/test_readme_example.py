"""README's Python example runs as printed and does what its comments say."""

import re
import runpy
import xml.etree.ElementTree as ET

import pytest

pytestmark = pytest.mark.physics


def test_the_readme_python_example_runs_and_writes_its_snapshots(repo_root, tmp_path, monkeypatch, capsys):
    text = (repo_root / "README.md").read_text(encoding="utf-8")
    section = text.split("## From Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "example.py").write_text(code, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(tmp_path / "example.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert re.match(r"t = 3\.00 s, dt = \S+ s, kinetic energy \S+ J", out), out
    frames = ET.parse(tmp_path / "stack-vtk" / "particles.pvd").getroot().findall("Collection/DataSet")
    assert len(frames) >= 3 and all((tmp_path / "stack-vtk" / f.get("file")).is_file() for f in frames)
