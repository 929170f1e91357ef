"""The verification runs keep their piles in the run store, so that ``beetdem reproduce``
draws the pile figure from the stored first Eq. 10 verification run instead of
simulating it once more (issue 6, item 7: the quick reproduction's time)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from beetdem.calibrate.beet_beet import PileRun, repose_pile_run
from beetdem.calibrate.runner import ResultStore, run_many
from beetdem.experiments.repose import repose_params, run_repose

pytestmark = pytest.mark.paper

# a one-second pile: the record, not the angle, is tested; 12 beets are too low for the window in
# root diameters, so the 15-85 % window alone reads it
SMALL = dict(n_beets=12, cylinder_radius=0.2, toe_diameters=0.0, apex_diameters=0.0)


def test_a_verification_run_keeps_its_pile_through_the_run_store(tmp_path):
    params = repose_params("quick", **SMALL)
    store = ResultStore(tmp_path / "store", code_version="test")
    first = run_many(repose_pile_run, [params], jobs=1, store=store, progress=False)[0]
    again = run_many(repose_pile_run, [params], jobs=1, store=store, progress=False)[0]
    direct = run_repose(params)
    assert isinstance(again, PileRun) and again == first
    centres, radii = again.spheres()
    assert np.array_equal(centres, direct.element_positions)
    assert np.array_equal(radii, direct.element_radii)
    assert again.angle_deg == direct.angle_deg and again.azimuths == params.azimuths


def test_reproduce_draws_the_pile_figure_from_the_stored_run_without_simulating(tmp_path, monkeypatch,
                                                                                 capsys):
    pytest.importorskip("matplotlib")
    from beetdem.cli import reproduce
    from beetdem.reference import reference_dir

    def no_simulation(*args, **kwargs):
        raise AssertionError("the pile figure re-simulated a run it was given")

    monkeypatch.setattr(reproduce, "verification_pile", no_simulation)
    out = tmp_path / "regen"
    shutil.copytree(reference_dir("regenerated"), out)
    pile = repose_pile_run(repose_params("quick", **SMALL))
    steel, _ = reproduce.beet_steel_values(out)
    written = reproduce.write_figures(out, "quick", steel, True, pile)
    assert out / "figures" / "pile_silhouettes.png" in written
    assert "from the run store" in capsys.readouterr().err
