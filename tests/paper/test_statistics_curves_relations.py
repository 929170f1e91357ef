"""Unit tests of beetdem.stats.curves and .relations on synthetic data."""

import math

import numpy as np
import pytest

from beetdem import stats

pytestmark = pytest.mark.paper


def test_quadratic_fit_recovers_exact_coefficients_with_r2_one():
    x = np.linspace(0.1, 0.9, 7)
    curve = stats.fit_quadratic(x, 3.0 * x**2 - 2.0 * x + 0.5)
    assert (curve.a, curve.b, curve.c) == pytest.approx((3.0, -2.0, 0.5), abs=1e-10)
    assert curve.r_squared == pytest.approx(1.0, abs=1e-12)
    assert (curve.x_min, curve.x_max) == (0.1, 0.9)


def test_quadratic_fit_r2_matches_definition_on_noisy_data():
    rng = np.random.default_rng(1)
    x = np.linspace(0, 1, 20)
    y = x**2 + rng.normal(0, 0.05, x.size)
    curve = stats.fit_quadratic(x, y)
    resid = y - curve(x)
    assert curve.r_squared == pytest.approx(1 - resid @ resid / np.sum((y - y.mean()) ** 2), rel=1e-12)


def test_inverse_returns_the_root_inside_the_sampled_range():
    x = np.linspace(0.0, 1.0, 5)
    curve = stats.fit_quadratic(x, (x - 1.5) ** 2)  # roots of y = 1: x = 0.5 and 2.5
    assert curve.inverse(1.0) == pytest.approx(0.5, abs=1e-10)
    assert curve.roots(1.0) == pytest.approx((0.5, 2.5), abs=1e-10)


def test_inverse_outside_fitted_range_is_a_clear_value_error():
    x = np.linspace(0.0, 1.0, 5)
    curve = stats.fit_quadratic(x, 10 * x + 1)
    with pytest.raises(ValueError, match=r"outside the fitted curve's range"):
        curve.inverse(50.0)
    with pytest.raises(ValueError, match="finite"):
        curve.inverse(float("nan"))


def test_inverse_twice_in_range_is_ambiguous():
    x = np.linspace(-1.0, 1.0, 5)
    with pytest.raises(ValueError, match="reached twice"):
        stats.fit_quadratic(x, x**2).inverse(0.25)


def test_fit_rejects_too_few_points_and_bad_shapes():
    with pytest.raises(ValueError, match="3 distinct"):
        stats.fit_quadratic([1, 1, 2], [1, 2, 3])
    with pytest.raises(ValueError, match="equal length"):
        stats.fit_quadratic([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="finite"):
        stats.fit_quadratic([1, 2, np.nan], [1, 2, 3])


def test_restitution_from_heights_is_sqrt_of_ratio():
    assert stats.restitution_from_heights(400.0, 100.0) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="drop height"):
        stats.restitution_from_heights(0.0, 1.0)
    with pytest.raises(ValueError, match="rebound height"):
        stats.restitution_from_heights(1.0, -1.0)


def test_static_friction_is_tan_of_angle_in_degrees():
    assert stats.static_friction_from_angle(45.0) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="sliding angle"):
        stats.static_friction_from_angle(90.0)


def test_rolling_friction_energy_balance_eq3_holds():
    s, beta, big_l = 0.3, 20.0, 0.6
    mu = stats.rolling_friction_from_distances(s, beta, big_l)
    b = math.radians(beta)
    assert s * math.sin(b) == pytest.approx(mu * (s * math.cos(b) + big_l))
    with pytest.raises(ValueError, match="incline angle"):
        stats.rolling_friction_from_distances(s, 0.0, big_l)


def test_relative_error_eq5():
    assert stats.relative_error_pct(33.0, 30.0) == pytest.approx(10.0)
    assert stats.relative_error_pct(27.0, 30.0) == pytest.approx(10.0)
    np.testing.assert_allclose(stats.relative_error_pct([1.0, 3.0], 2.0), [50.0, 50.0])
    with pytest.raises(ValueError, match="measured"):
        stats.relative_error_pct(1.0, 0.0)
