"""``beetdem reproduce``'s figures on the committed regenerated tables, with the pile
figure's verification run re-simulated (one quick pile run, ~30-60 s: slow)."""

from __future__ import annotations

import shutil

import pytest

from beetdem.cli.reproduce import beet_steel_values, write_figures
from beetdem.reference import reference_dir

pytestmark = pytest.mark.slow


def test_reproduce_writes_figs_6_to_8_fig_10_and_the_pile_silhouettes(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "regen"
    shutil.copytree(reference_dir("regenerated"), out)
    steel, _ = beet_steel_values(out)
    written = write_figures(out, "quick", steel, True)
    assert sorted(p.name for p in written) == sorted([
        "fig6_restitution.png", "fig7_static_friction.png", "fig8_rolling_friction.png",
        "fig10_response_surfaces.png", "fig10_angle_surfaces.png", "pile_silhouettes.png"])
    assert all(p.parent == out / "figures" and p.stat().st_size > 10_000 for p in written)
    assert "re-simulated" in capsys.readouterr().err
