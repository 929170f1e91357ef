"""Figures of ``beetdem reproduce`` (issue 6, item 7) on small synthetic inputs:
fit curves (Figs. 6–8), response surfaces (Fig. 10), pile silhouettes with fitted lines;
and the one-line message when matplotlib is missing."""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from beetdem.calibrate import beet_steel as bs
from beetdem.measure.synthetic import cone_of_spheres
from beetdem.plots import PlotUnavailable, matplotlib_missing
from beetdem.plots.fits import calibration_from_tables
from beetdem.stats import central_composite, fit_quadratic

pytestmark = pytest.mark.paper

TRUE = {"A": 2.0, "B": 4.0, "C": 1.5, "AB": 0.3, "AC": -0.2, "BC": 1.0, "A2": 1.8, "B2": 2.0, "C2": 2.1}


def synthetic_calibration() -> bs.BeetSteelCalibration:
    """Three sweeps on exact quadratics, with a small replicate spread."""
    tables = {}
    for key, spec in bs.SWEEPS.items():
        xs = np.array(spec.design)
        y = 100.0 + 50.0 * (xs - xs.mean()) / np.ptp(xs) + 10.0 * ((xs - xs.mean()) / np.ptp(xs)) ** 2
        rows = tuple(bs.SweepRow(float(x), float(v), 1.0, (float(v) - 1.0, float(v), float(v) + 1.0),
                                 "paper design") for x, v in zip(xs, y))
        curve = fit_quadratic(xs, y)
        target = float(y[2])
        tables[key] = bs.SweepTable(spec, rows, curve, target, float(curve.inverse(target)), "")
    return bs.BeetSteelCalibration(tables, *(tables[k].calibrated for k in ("table2", "table3", "table4")))


def synthetic_tables(seed: int = 0):
    """Table 7 from a known quadratic (+ small noise) on the rotatable CCD, and Table 6."""
    coded = central_composite(3, 9)
    a, b, c = coded.T
    y = (1.8 + TRUE["A"] * a + TRUE["B"] * b + TRUE["C"] * c + TRUE["AB"] * a * b + TRUE["AC"] * a * c
         + TRUE["BC"] * b * c + TRUE["A2"] * a * a + TRUE["B2"] * b * b + TRUE["C2"] * c * c)
    y = y + np.random.default_rng(seed).normal(0.0, 0.01, y.size)
    t7 = pd.DataFrame(coded, columns=["A_coded", "B_coded", "C_coded"])
    t7["relative_error_Y_pct"] = y
    t7["simulated_angle_deg"] = 31.41 + 2.0 * a + 3.0 * b + c
    z = np.array([-1.68179, -1.0, 0.0, 1.0, 1.68179])
    t6 = pd.DataFrame({"coded_level": z, "restitution": 0.55 + 0.05 * z,
                       "static_friction": 0.75 + 0.05 * z, "rolling_friction": 0.08 + 0.01 * z})
    return t7, t6


def write_beet_steel_folder(folder):
    cal = synthetic_calibration()
    folder.mkdir(parents=True, exist_ok=True)
    for key, table in cal.tables.items():
        bs.table_frame(table).to_csv(folder / f"{key}.csv", index=False)
    bs.fits_frame(cal).to_csv(folder / "beet_steel_fits.csv", index=False)
    return cal


def assert_png(path):
    assert path.is_file()
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size[0] > 100 and im.size[1] > 100


def test_the_beet_steel_calibration_is_rebuilt_from_its_written_tables(tmp_path):
    cal = write_beet_steel_folder(tmp_path)
    back = calibration_from_tables(tmp_path)
    for key, t in cal.tables.items():
        b = back.tables[key]
        assert b.spec == t.spec
        assert [r.x for r in b.rows] == pytest.approx([r.x for r in t.rows])
        assert [r.mean for r in b.rows] == pytest.approx([r.mean for r in t.rows], abs=1e-4)
        assert b.rows[0].values == pytest.approx(t.rows[0].values, abs=1e-4)
        assert (b.curve.a, b.curve.b, b.curve.c) == pytest.approx((t.curve.a, t.curve.b, t.curve.c))
        assert b.calibrated == pytest.approx(t.calibrated)
    with pytest.raises(FileNotFoundError, match="table3.csv"):
        (tmp_path / "table3.csv").unlink()
        calibration_from_tables(tmp_path)


def test_fit_curves_figs_6_to_8_are_drawn(tmp_path):
    pytest.importorskip("matplotlib")
    from beetdem.plots.fits import plot_fit_curves

    write_beet_steel_folder(tmp_path / "regen")
    paths = plot_fit_curves(tmp_path / "regen", tmp_path / "fig")
    assert [p.name for p in paths] == ["fig6_restitution.png", "fig7_static_friction.png",
                                       "fig8_rolling_friction.png"]
    for p in paths:
        assert_png(p)


def test_the_fig_10_surface_is_the_quadratic_refitted_to_table_7():
    from beetdem.plots.surfaces import natural_axis, surface_from_table7

    t7, t6 = synthetic_tables()
    surf = surface_from_table7(t7)
    for term, value in TRUE.items():
        assert surf.coefficients[term] == pytest.approx(value, abs=0.02)
    assert natural_axis(t6, "static_friction", [-1.0, 0.0, 1.68179]) == pytest.approx([0.70, 0.75, 0.834], abs=1e-3)
    with pytest.raises(ValueError, match="at least 10 runs"):
        surface_from_table7(t7.iloc[:8])


def test_response_surfaces_like_fig_10_are_drawn(tmp_path):
    pytest.importorskip("matplotlib")
    from beetdem.plots.surfaces import plot_response_surfaces

    t7, t6 = synthetic_tables()
    assert_png(plot_response_surfaces(t7, t6, tmp_path / "fig10.png", grid=9))
    assert_png(plot_response_surfaces(t7, t6, tmp_path / "angle.png", response="simulated_angle_deg", grid=9))


def test_pile_silhouettes_are_drawn_with_the_measured_angle_of_a_30_degree_cone(tmp_path):
    pytest.importorskip("matplotlib")
    from beetdem.plots.pile import plot_pile_silhouettes

    centres, radii = cone_of_spheres(np.radians(30.0), 0.30, 0.02, 0.04, candidates=8000, seed=1)
    path, angle = plot_pile_silhouettes(centres, radii, tmp_path / "pile.png", azimuths=2)
    assert_png(path)
    assert angle.mean_deg == pytest.approx(30.0, abs=3.0)
    with pytest.raises(ValueError, match="centres"):
        plot_pile_silhouettes(centres[:, :2], radii, tmp_path / "bad.png")


def test_write_figures_draws_what_the_folder_holds_and_says_what_it_left_out(tmp_path):
    pytest.importorskip("matplotlib")
    from beetdem.plots.figures import write_figures

    regen = tmp_path / "regen"
    write_beet_steel_folder(regen)
    t7, t6 = synthetic_tables()
    t7.to_csv(regen / "table7.csv", index=False)
    t6.to_csv(regen / "table6.csv", index=False)
    written, skipped = write_figures(regen, tmp_path / "figures")
    assert sorted(p.name for p in written) == ["fig10_angle_surfaces.png", "fig10_response_surfaces.png",
                                               "fig6_restitution.png", "fig7_static_friction.png",
                                               "fig8_rolling_friction.png"]
    assert len(skipped) == 1 and "pile" in skipped[0]
    centres, radii = cone_of_spheres(np.radians(30.0), 0.25, 0.02, 0.04, candidates=4000, seed=2)
    written, skipped = write_figures(regen, tmp_path / "figures", pile=(centres, radii, 2))
    assert "pile_silhouettes.png" in [p.name for p in written] and not skipped
    assert_png(tmp_path / "figures" / "pile_silhouettes.png")
    (regen / "table7.csv").unlink()
    written, skipped = write_figures(regen, tmp_path / "figures2")
    assert len(written) == 3 and any("Fig. 10" in s for s in skipped)


def test_without_matplotlib_figures_are_skipped_with_one_clear_line(tmp_path, monkeypatch, capsys):
    from beetdem.cli import UserError
    from beetdem.cli.reproduce import write_figures as reproduce_figures
    from beetdem.materials import BEET_STEEL
    from beetdem.plots.figures import write_figures

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    reason = matplotlib_missing()
    assert reason is not None and "matplotlib" in reason and "\n" not in reason
    with pytest.raises(PlotUnavailable, match="matplotlib"):
        write_figures(tmp_path, tmp_path / "figures")
    assert reproduce_figures(tmp_path, "quick", BEET_STEEL, None) == []
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("figures skipped:") and "matplotlib" in err[0]
    with pytest.raises(UserError, match="--plot"):
        reproduce_figures(tmp_path, "quick", BEET_STEEL, True)
    assert reproduce_figures(tmp_path, "quick", BEET_STEEL, False) == []
