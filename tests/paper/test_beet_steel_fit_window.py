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


def test_a_crossing_at_the_end_of_the_table_leaves_the_window_short_on_that_side():
    from beetdem.calibrate.beet_steel import window_shortfall
    rows = _rows([760, 650, 600, 560, 520, 480, 440, 400])     # 700 crossed between rows 0 and 1
    assert window_shortfall(rows, 700.0, 7) == (3, 0)
    assert window_shortfall(rows, 450.0, 7) == (0, 1)          # crossing rows 5-6: window 2..8
    assert window_shortfall(rows, 540.0, 7) == (0, 0)          # crossing rows 3-4: window 0..6
    assert window_shortfall(rows, 700.0, 5) == (2, 0)


def test_extension_continues_until_the_window_is_centred(monkeypatch):
    """A falling response whose target lies above the paper's design: the sweep is extended
    downwards until the target is bracketed and then by (7 − 1) // 2 more rows below the
    crossing, and the 7-row window has the target between its middle rows."""
    import beetdem.calibrate.beet_steel as bs

    def fake_sweep(spec, xs, jobs=None, store=None, progress=True, replicates=None):
        return [SweepRow(x, 1000.0 - 5000.0 * x, 0.0, (1000.0 - 5000.0 * x,) * (replicates or 20),
                         "paper design" if x in spec.design else "extension") for x in xs]

    monkeypatch.setattr(bs, "run_sweep", fake_sweep)
    spec = SWEEPS["table4"]                    # design 0.09 … 0.13, step ≈ 0.007
    table = bs.sweep_and_fit(spec, 700.0, progress=False)   # 700 at x = 0.06
    xs = sorted(r.x for r in table.rows)
    window = bs.fit_window(list(table.rows), 700.0, len(spec.design))
    means = sorted(r.mean for r in window)
    assert means[2] <= 700.0 <= means[4]
    assert len([x for x in xs if x < 0.06]) >= 3
    assert "centred on the target" in table.extended
    assert table.calibrated == pytest.approx(0.06, abs=1e-9)


def _spread_rows(xs, means, std=10.0, n=20):
    return [SweepRow(x, m, std, tuple([m] * n), "x") for x, m in zip(xs, means)]


def test_a_quadratic_that_misses_a_bracketing_row_by_more_than_3_se_is_not_inverted():
    """An S-shaped response (plateau, step, plateau): the quadratic through it misses the rows
    on either side of the step by many standard errors, and the target is inverted by linear
    interpolation between them; a response the quadratic describes keeps the quadratic."""
    from beetdem.calibrate.beet_steel import LACK_OF_FIT_SE, lack_of_fit_at_bracket
    from beetdem.stats import fit_quadratic

    xs = [0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08]
    step = [900, 890, 880, 700, 600, 590, 580]
    rows = _spread_rows(xs, step)
    curve = fit_quadratic(xs, step)
    (lo, hi), z = lack_of_fit_at_bracket(rows, curve, 650.0)
    assert (lo.x, hi.x) == (0.05, 0.06) and z > LACK_OF_FIT_SE
    smooth = [1000 - 4000 * x + 10000 * x * x for x in xs]
    assert lack_of_fit_at_bracket(_spread_rows(xs, smooth), fit_quadratic(xs, smooth), 900.0) is None


def _step_response(x):
    """A rolling-distance-like response with a steep, convex drop between 0.103 and 0.110."""
    if x <= 0.103:
        return 560.0 - 1000.0 * (x - 0.09)
    if x >= 0.110:
        return 380.0 - 1000.0 * (x - 0.11)
    u = (x - 0.103) / 0.007
    return 547.0 - 167.0 * (1.0 - (1.0 - u) ** 2)   # convex: the chord overshoots the crossing


def _fake_sweep(calls):
    def fake_sweep(spec, xs, jobs=None, store=None, progress=True, replicates=None):
        calls.append((tuple(xs), replicates))
        n = replicates or spec.replicates
        return [SweepRow(x, _step_response(x), 10.0, (_step_response(x),) * n,
                         "paper design" if x in spec.design else "extension") for x in xs]
    return fake_sweep


def test_the_lack_of_fit_fallback_interpolates_between_refined_quarter_step_rows(monkeypatch):
    """Rules (iv) and (vi): the quadratic misses the bracketing rows, so the interval between
    them (0.103 … 0.110) is run at its three quarter points with the bracketing rows' 100 seeds
    and the target is interpolated between the refined neighbours that bracket it."""
    import beetdem.calibrate.beet_steel as bs

    calls = []
    monkeypatch.setattr(bs, "run_sweep", _fake_sweep(calls))
    table = bs.sweep_and_fit(SWEEPS["table4"], 450.0, progress=False)
    quarter = (0.10475, 0.1065, 0.10825)
    assert calls[-1][0] == pytest.approx(quarter) and calls[-1][1] == bs.BRACKET_REPLICATES
    refined = sorted(r.x for r in table.rows if r.source == "refinement")
    assert refined == pytest.approx(quarter)
    assert table.inverse == "linear between refined rows"
    lo, hi = 0.10475, 0.1065        # 450 mm lies between these two refined points
    ylo, yhi = _step_response(lo), _step_response(hi)
    assert ylo >= 450.0 >= yhi
    assert table.calibrated == pytest.approx(lo + (450.0 - ylo) / (yhi - ylo) * (hi - lo))
    assert "rule vi" in table.extended and "linear interpolation" in table.extended


def test_the_refined_rows_leave_the_quadratic_and_the_paper_comparison_alone(monkeypatch):
    import beetdem.calibrate.beet_steel as bs

    monkeypatch.setattr(bs, "run_sweep", _fake_sweep([]))
    table = bs.sweep_and_fit(SWEEPS["table4"], 450.0, progress=False)
    coarse = [r for r in table.rows if r.source != "refinement"]
    curve = bs.fit_quadratic([r.x for r in coarse], [r.mean for r in coarse])
    assert (table.curve.a, table.curve.b, table.curve.c) == pytest.approx((curve.a, curve.b, curve.c))
    frame = bs.table_frame(table)
    assert list(frame[frame.source == "paper design"].rolling_friction_x3) == pytest.approx(
        list(SWEEPS["table4"].design))


def test_a_refined_sliding_table_keeps_its_five_seeds(monkeypatch):
    import beetdem.calibrate.beet_steel as bs

    calls = []
    monkeypatch.setattr(bs, "run_sweep", _fake_sweep(calls))
    spec = SWEEPS["table3"]
    lo = SweepRow(0.69, 34.0, 0.01, (34.0,) * 5, "paper design")
    hi = SweepRow(0.76, 37.5, 0.01, (37.5,) * 5, "paper design")
    rows, pair, _ = bs._refine_bracket(spec, [lo, hi], lo, hi, 37.14, None, None, False, "")
    assert calls == [((0.7075, 0.725, 0.7425), 5)]
    assert len(rows) == 5 and pair[0].x < pair[1].x


def test_the_rows_bracketing_the_target_are_rerun_with_more_seeds(monkeypatch):
    """Rule (v): Tables 2 and 4 re-run the two rows whose means bracket the target with
    BRACKET_REPLICATES seeds before the fit; every other row keeps its 20; Table 3 none."""
    import beetdem.calibrate.beet_steel as bs

    calls = []

    def fake_sweep(spec, xs, jobs=None, store=None, progress=True, replicates=None):
        calls.append((tuple(xs), replicates))
        n = replicates or spec.replicates
        return [SweepRow(x, 1000.0 - 5000.0 * x, 1.0, (1000.0 - 5000.0 * x,) * n, "paper design") for x in xs]

    monkeypatch.setattr(bs, "run_sweep", fake_sweep)
    spec = SWEEPS["table4"]
    assert spec.bracket_replicates == bs.BRACKET_REPLICATES == 100 and SWEEPS["table3"].bracket_replicates == 0
    table = bs.sweep_and_fit(spec, 1000.0 - 5000.0 * 0.1065, progress=False)   # between 0.103 and 0.110
    n_by_x = {round(r.x, 3): len(r.values) for r in table.rows}
    assert n_by_x.pop(0.103) == 100 and n_by_x.pop(0.11) == 100
    assert set(n_by_x.values()) == {20}
    assert calls[-1] == ((0.103, 0.11), 100) and "re-run with 100 seeds" in table.extended
