"""The committed regenerated beet–steel numbers come from the current code: one row of each
table and one validation run are simulated again (same seed → same value).  The full sweeps
run under ``-m slow`` (and in scripts/regenerate_reference.py)."""

from dataclasses import replace

import numpy as np
import pytest

from beetdem.calibrate import beet_steel as bs
from beetdem.experiments import drop, roll, slide
from beetdem.reference import load_table

pytestmark = pytest.mark.paper


def committed_runs(table, x_column, x, unit):
    frame = load_table("regenerated", table, (x_column, f"runs_{unit}"))
    row = frame[np.isclose(frame[x_column], x)]
    assert len(row) == 1, f"{table}: no row at {x_column} = {x}"
    return [float(v) for v in row[f"runs_{unit}"].iloc[0].split()]


def test_table2_row_e_0_49_replicate_0_is_reproduced():
    stored = committed_runs("table2", "restitution_x1", 0.49, "mm")[0]
    got = drop.run_drop(drop.DropParams(restitution=0.49, seed=0)).rebound_height * 1e3
    assert got == pytest.approx(stored, abs=1e-3)


def test_table3_row_mu_s_0_55_replicate_0_is_reproduced():
    stored = committed_runs("table3", "static_friction_x2", 0.55, "deg")[0]
    got = slide.run_slide(slide.SlideParams(static_friction=0.55, seed=0)).sliding_angle_deg
    assert got == pytest.approx(stored, abs=1e-3)


def test_table4_row_mu_r_0_130_replicate_0_is_reproduced():
    stored = committed_runs("table4", "rolling_friction_x3", 0.130, "mm")[0]
    got = roll.run_roll(roll.RollParams(rolling_friction=0.130, seed=0)).rolling_distance * 1e3
    assert got == pytest.approx(stored, abs=1e-3)


def test_first_rolling_validation_run_is_reproduced():
    val = load_table("regenerated", "beet_steel_validation", ("experiment", "parameter_value", "runs"))
    row = val[val.experiment == "rolling_beet_steel"].iloc[0]
    stored = float(row["runs"].split()[0])
    p = roll.RollParams(rolling_friction=float(row["parameter_value"]), seed=bs.VALIDATION_SEED)
    assert roll.run_roll(p).rolling_distance * 1e3 == pytest.approx(stored, abs=1e-3)


def test_calibrated_values_are_the_inverses_of_the_committed_fits():
    """Each solved x is the quadratic's inverse at the target, or — where the fits table says
    the quadratic missed a bracketing row (rule iv) — the linear interpolation between the
    two adjacent committed rows (refinement rows included, rule vi) that first bracket the
    target."""
    fits = load_table("regenerated", "beet_steel_fits",
                      ("table", "a_x2", "b_x", "c", "target_y", "solved_x", "inverse"))
    for _, f in fits.iterrows():
        if f.inverse == "quadratic":
            y = f.a_x2 * f.solved_x ** 2 + f.b_x * f.solved_x + f.c
            assert y == pytest.approx(f.target_y, rel=1e-9), f.table
            continue
        assert f.inverse == "linear between refined rows", f.inverse
        spec = bs.SWEEPS[f.table]
        t = load_table("regenerated", f.table).sort_values(spec.x_column)
        x, y = t[spec.x_column].to_numpy(), t[spec.y_column].to_numpy()
        k = next(i for i in range(len(x) - 1) if min(y[i], y[i + 1]) <= f.target_y <= max(y[i], y[i + 1]))
        expected = x[k] + (f.target_y - y[k]) / (y[k + 1] - y[k]) * (x[k + 1] - x[k])
        assert f.solved_x == pytest.approx(expected, abs=1e-5), f.table   # rows printed to 4-6 digits
    cal = load_table("regenerated", "calibrated_beet_steel").iloc[0]
    solved = dict(zip(fits.parameter, fits.solved_x))
    for name in ("restitution", "static_friction", "rolling_friction"):
        assert cal[name] == pytest.approx(solved[name], rel=1e-12)


@pytest.mark.slow
def test_full_beet_steel_calibration_reproduces_every_committed_number():
    cal = bs.calibrate_beet_steel(jobs=None, store=None, progress=False)
    for name, table in cal.tables.items():
        committed = load_table("regenerated", name)
        fresh = bs.table_frame(table)
        assert list(committed[table.spec.x_column]) == pytest.approx(list(fresh[table.spec.x_column]))
        assert list(committed[table.spec.y_column]) == pytest.approx(list(fresh[table.spec.y_column]), abs=1e-3)
    committed = load_table("regenerated", "beet_steel_validation")
    fresh = bs.validation_frame(cal)
    assert list(committed.simulated_mean) == pytest.approx(list(fresh.simulated_mean), abs=1e-3)
