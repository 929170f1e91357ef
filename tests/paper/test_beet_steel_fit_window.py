"""The quadratic of an extended sweep is fitted over a window of the paper's design size
centred on the target (beetdem/calibrate/beet_steel.py, item 3; NOTES.md)."""

from __future__ import annotations

import pytest

from beetdem.calibrate.beet_steel import SWEEPS, SweepRow, fit_window

pytestmark = pytest.mark.paper


def _rows(means):
    return [SweepRow(0.01 * k, m, 0.0, (m,), "x") for k, m in enumerate(means)]


def test_a_sweep_no_longer_than_the_design_is_fitted_whole():
    rows = _rows([700, 600, 500, 400, 300])
    assert fit_window(rows, 450.0, 7) == rows


def test_the_window_is_centred_on_the_target_crossing():
    rows = _rows([760, 700, 650, 600, 560, 520, 480, 440, 400, 370, 340, 310, 290])
    window = fit_window(rows, 655.0, 7)
    assert [r.mean for r in window] == [760, 700, 650, 600, 560, 520, 480]   # clamped at the low end
    window = fit_window(rows, 430.0, 7)
    assert [r.mean for r in window] == [560, 520, 480, 440, 400, 370, 340]
    assert min(r.mean for r in window) <= 430.0 <= max(r.mean for r in window)


def test_the_window_of_a_shuffled_table_is_taken_in_x_order():
    rows = _rows([760, 700, 650, 600, 560, 520, 480, 440])
    assert fit_window(rows[::-1], 500.0, 7) == fit_window(rows, 500.0, 7)


def test_a_window_below_three_rows_is_refused():
    with pytest.raises(ValueError, match="at least 3"):
        fit_window(_rows([3, 2, 1, 0]), 1.5, 2)


def test_the_shape_dependent_sweeps_run_twenty_seeds_and_sliding_five():
    assert (SWEEPS["table2"].replicates, SWEEPS["table3"].replicates, SWEEPS["table4"].replicates) == (20, 5, 20)
