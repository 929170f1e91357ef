"""Tilting-plate sliding experiment (Section 2.2.1, Eq. 2): rate independence, converged step."""

import math

import pytest

from beetdem.experiments.slide import SlideParams, run_slide

pytestmark = pytest.mark.paper


def test_sliding_starts_near_tan_alpha_equal_to_mu_s():
    """Eq. 2: α = atan(μs); the onset threshold adds a lag of a fraction of a degree."""
    r = run_slide(SlideParams(static_friction=0.757))
    lag = r.sliding_angle_deg - math.degrees(math.atan(0.757))
    assert 0.0 <= lag < 0.5, r


def test_halving_the_tilt_rate_changes_the_sliding_angle_by_less_than_0_1_degree():
    fast = run_slide(SlideParams(tilt_rate=math.radians(1.0)))
    slow = run_slide(SlideParams(tilt_rate=math.radians(0.5)))
    assert abs(fast.sliding_angle_deg - slow.sliding_angle_deg) < 0.1, (fast, slow)


def test_halving_the_default_time_step_changes_the_sliding_angle_by_less_than_half_a_percent():
    base = SlideParams()
    coarse = run_slide(base)
    fine = run_slide(SlideParams(dt_fraction=base.dt_fraction / 2))
    assert abs(fine.sliding_angle - coarse.sliding_angle) / coarse.sliding_angle < 0.005


def test_the_pair_is_at_rest_before_the_plate_tilts():
    r = run_slide(SlideParams(static_friction=0.55))
    assert r.settle_energy < SlideParams().settle_energy
