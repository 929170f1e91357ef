"""Unit tests of beetdem.stats design, rsm, anova, steepest, optimum and rounding on synthetic data."""

import numpy as np
import pytest

from beetdem import stats

pytestmark = pytest.mark.paper


@pytest.mark.parametrize("k, n0, runs, alpha", [(2, 5, 13, 1.414), (3, 6, 20, 1.682), (4, 7, 31, 2.0)])
def test_rotatable_ccd_point_counts_and_alpha(k, n0, runs, alpha):
    d = stats.central_composite(k, n0)
    assert d.shape == (runs, k)
    assert stats.rotatable_alpha(k) == pytest.approx(alpha, abs=5e-4)
    radius = np.linalg.norm(d, axis=1)
    assert np.sum(np.all(np.abs(d) == 1.0, axis=1)) == 2**k
    assert np.sum(np.isclose(radius, stats.rotatable_alpha(k)) & (np.count_nonzero(d, axis=1) == 1)) == 2 * k
    assert np.sum(radius == 0.0) == n0


def test_ccd_rotatability_second_moments():
    """Rotatable: Σx_i⁴ = 3 Σx_i²x_j² (Box & Hunter 1957)."""
    d = stats.central_composite(3, 6)
    assert np.sum(d[:, 0] ** 4) == pytest.approx(3 * np.sum(d[:, 0] ** 2 * d[:, 1] ** 2))


def test_ccd_standard_order_first_factor_fastest():
    d = stats.central_composite(2, 1)
    np.testing.assert_array_equal(d[:4], [[-1, -1], [1, -1], [-1, 1], [1, 1]])
    a = stats.rotatable_alpha(2)
    np.testing.assert_allclose(d[4:8], [[-a, 0], [a, 0], [0, -a], [0, a]])


def test_coded_natural_round_trip():
    levels = stats.levels_from_path([[1.0, 10.0], [2.0, 20.0], [3.0, 30.0], [4.0, 40.0]], [5.0, 1.0, 2.0, 6.0])
    assert levels.best_index == 1
    z = np.array([[-1.682, 0.3], [1.0, -1.0]])
    np.testing.assert_allclose(stats.natural_to_coded(stats.coded_to_natural(z, levels), levels), z)
    np.testing.assert_allclose(stats.coded_to_natural([[-1, 1]], levels), [[1.0, 30.0]])


def test_steepest_ascent_best_at_end_of_path_is_an_error():
    with pytest.raises(ValueError, match="end of the path"):
        stats.levels_from_path([[1.0], [2.0], [3.0]], [3.0, 2.0, 1.0])
    with pytest.raises(ValueError, match="symmetric"):
        stats.levels_from_path([[1.0], [2.0], [4.0]], [3.0, 1.0, 2.0])


def known_quadratic(z):
    a, b = z[:, 0], z[:, 1]
    return 2.0 + 1.0 * a - 0.5 * b + 0.25 * a * b + 1.5 * a**2 + 0.75 * b**2


def test_ols_recovers_a_known_quadratic_exactly():
    d = stats.central_composite(2, 5)
    s = stats.fit_quadratic_surface(d, known_quadratic(d), ("A", "B"))
    assert s.terms == ("Intercept", "A", "B", "AB", "A2", "B2")
    np.testing.assert_allclose(list(s.coefficients.values()), [2.0, 1.0, -0.5, 0.25, 1.5, 0.75], atol=1e-10)
    assert s.predict([0.3, -0.2]) == pytest.approx(known_quadratic(np.array([[0.3, -0.2]]))[0])


def test_fewer_runs_than_model_terms_is_a_clear_value_error():
    d = stats.central_composite(3, 0)[:9]  # 9 runs for 10 terms
    with pytest.raises(ValueError, match="fewer than the 10 terms"):
        stats.fit_quadratic_surface(d, np.ones(9))


def test_aliased_design_is_rejected():
    d = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [0, 0], [0, 0], [0, 0]], float)
    with pytest.raises(ValueError, match="rank"):
        stats.fit_quadratic_surface(d, np.arange(7.0))


def test_anova_partitions_total_and_matches_hand_computed_pure_error():
    rng = np.random.default_rng(3)
    d = stats.central_composite(3, 6)
    y = known_quadratic(d[:, :2]) + d[:, 2] + rng.normal(0, 0.3, len(d))
    s = stats.fit_quadratic_surface(d, y)
    rows = {r.source: r for r in stats.anova(s)}
    assert rows["Model"].sum_of_squares + rows["Residual"].sum_of_squares == pytest.approx(rows["Total"].sum_of_squares)
    assert rows["Lack of fit"].sum_of_squares + rows["Pure error"].sum_of_squares == pytest.approx(
        rows["Residual"].sum_of_squares)
    yc = y[-6:]
    assert rows["Pure error"].sum_of_squares == pytest.approx(np.sum((yc - yc.mean()) ** 2))
    assert (rows["Pure error"].df, rows["Lack of fit"].df, rows["Residual"].df) == (5, 5, 10)
    assert rows["A"].f_value == pytest.approx(rows["A"].sum_of_squares / rows["Residual"].mean_square)


def test_type1_sequential_ss_add_up_to_model_ss():
    rng = np.random.default_rng(4)
    d = stats.central_composite(2, 3)
    s = stats.fit_quadratic_surface(d, known_quadratic(d) + rng.normal(0, 0.2, len(d)), ("A", "B"))
    rows = stats.anova(s, ss_type=1)
    terms = sum(r.sum_of_squares for r in rows if r.source in s.terms)
    assert terms == pytest.approx(rows[0].sum_of_squares)
    with pytest.raises(ValueError, match="ss_type"):
        stats.anova(s, ss_type=4)


def test_predicted_r2_is_one_minus_press_over_total():
    rng = np.random.default_rng(5)
    d = stats.central_composite(2, 5)
    y = known_quadratic(d) + rng.normal(0, 0.2, len(d))
    s = stats.fit_quadratic_surface(d, y, ("A", "B"))
    press = 0.0
    for i in range(len(d)):  # leave-one-out by brute force
        keep = np.arange(len(d)) != i
        si = stats.fit_quadratic_surface(d[keep], y[keep], ("A", "B"))
        press += (y[i] - si.predict(d[i])) ** 2
    assert s.predicted_r_squared == pytest.approx(1 - press / np.sum((y - y.mean()) ** 2), rel=1e-9)
    assert s.adj_r_squared < s.r_squared


def test_optimum_finds_a_known_constrained_minimum_on_the_bound():
    d = stats.central_composite(2, 5)
    s = stats.fit_quadratic_surface(d, known_quadratic(d), ("A", "B"))
    levels = stats.levels_from_path([[0.0, 0.0], [1.0, 10.0], [2.0, 20.0]], [2.0, 1.0, 3.0])
    # unconstrained minimum of known_quadratic lies at A<0; restrict A >= 0 (natural >= 1.0)
    minima = stats.constrained_minima(s, levels, [[1.0, 2.0], [0.0, 20.0]])
    assert len(minima) == 1
    m = minima[0]
    assert m.active[0] == -1 and m.coded[0] == pytest.approx(0.0, abs=1e-9)
    # with A = 0: 0.75 b² − 0.5 b → b = 1/3
    assert m.coded[1] == pytest.approx(1 / 3, abs=1e-6)
    assert m.predicted == pytest.approx(2.0 - 0.5 / 3 + 0.75 / 9, abs=1e-9)
    np.testing.assert_allclose(m.natural, levels.natural(m.coded))


def test_optimum_returns_every_distinct_local_minimum_of_a_saddle():
    d = stats.central_composite(2, 5)
    z = d
    y = z[:, 0] ** 2 - z[:, 1] ** 2  # saddle: minima at both B bounds
    s = stats.fit_quadratic_surface(d, y, ("A", "B"))
    levels = stats.levels_from_path([[-1.0, -1.0], [0.0, 0.0], [1.0, 1.0]], [1.0, 0.0, 1.0])
    minima = stats.constrained_minima(s, levels, [[-1.0, 1.0], [-1.0, 1.0]])
    assert len(minima) == 2
    assert sorted(m.active[1] for m in minima) == [-1, 1]
    assert all(m.predicted == pytest.approx(-1.0, abs=1e-9) for m in minima)
    with pytest.raises(ValueError, match="lower < upper"):
        stats.constrained_minima(s, levels, [[1.0, -1.0], [-1.0, 1.0]])


def test_rounding_shift_of_a_linear_statistic_is_exact():
    y = np.array([1.0, 2.0, 3.0])
    assert stats.worst_case_rounding_shift(lambda v: 2 * v[0] - v[1], y, 0.005) == pytest.approx(0.015)
    shifts = stats.worst_case_rounding_shift(lambda v: np.array([v.sum(), v[2]]), y, 0.01)
    np.testing.assert_allclose(shifts, [0.03, 0.01])


def test_rounding_shift_bounds_sum_of_squares_under_random_rounding():
    rng = np.random.default_rng(6)
    d = stats.central_composite(2, 5)
    y = known_quadratic(d) + rng.normal(0, 0.3, len(d))

    def ss_a(v):
        return stats.anova(stats.fit_quadratic_surface(d, v, ("A", "B")))[1].sum_of_squares

    bound = stats.worst_case_rounding_shift(ss_a, y, 0.005, quadratic_form=True)
    for _ in range(20):
        assert abs(ss_a(y + rng.uniform(-0.005, 0.005, y.size)) - ss_a(y)) <= bound


def test_optimum_multistart_agrees_with_exact_face_enumeration():
    rng = np.random.default_rng(7)
    d = stats.central_composite(3, 6)
    y = rng.normal(0, 1, len(d)) + d[:, 0] ** 2 - 0.5 * d[:, 1] ** 2 + d[:, 0] * d[:, 2]
    s = stats.fit_quadratic_surface(d, y)
    levels = stats.levels_from_path(np.array([[-1.0] * 3, [0.0] * 3, [1.0] * 3]), [1.0, 0.0, 1.0])
    box = [[-1.5, 1.5]] * 3
    faces = stats.constrained_minima(s, levels, box)
    multi = stats.constrained_minima(s, levels, box, method="multistart", n_random=16)
    assert len(faces) >= 1
    assert {tuple(np.round(m.coded, 6)) for m in multi} <= {tuple(np.round(m.coded, 6)) for m in faces}
    assert multi[0].predicted == pytest.approx(faces[0].predicted, abs=1e-9)
    with pytest.raises(ValueError, match="method"):
        stats.constrained_minima(s, levels, box, method="simplex")
