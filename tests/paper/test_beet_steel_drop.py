"""Drop-rebound experiment (Section 2.2.1, Eq. 1): engine against theory, converged step."""

import math

import pytest

from beetdem.experiments.drop import DropParams, run_drop

pytestmark = pytest.mark.paper


def test_elastic_sphere_rebounds_to_its_release_height_within_half_a_percent():
    """e = 1: no energy is lost, so the lowest point returns to H0 (issue 5)."""
    r = run_drop(DropParams(shape="sphere", restitution=1.0, height=0.45))
    assert abs(r.rebound_height - 0.45) / 0.45 < 0.005, r


def test_sphere_rebound_speed_ratio_is_the_input_restitution():
    """Hertz–Mindlin with Tsuji damping, unclipped: v1/v0 = e for a normal impact."""
    r = run_drop(DropParams(shape="sphere", restitution=0.5, height=0.45))
    assert r.rebound_speed / r.impact_speed == pytest.approx(0.5, abs=0.01)
    assert r.impact_speed == pytest.approx(math.sqrt(2 * 9.81 * 0.45), rel=2e-3)


def test_halving_the_default_time_step_changes_the_beet_rebound_by_less_than_half_a_percent():
    base = DropParams()
    coarse = run_drop(base)
    fine = run_drop(DropParams(dt_fraction=base.dt_fraction / 2))
    assert fine.dt == pytest.approx(coarse.dt / 2)
    assert abs(fine.rebound_height - coarse.rebound_height) / coarse.rebound_height < 0.005


def test_the_beet_drop_records_impact_quantities():
    r = run_drop(DropParams())
    assert r.impact_speed == pytest.approx(math.sqrt(2 * 9.81 * 0.45), rel=5e-3)
    assert 0 < r.rebound_speed < r.impact_speed
    assert 0 < r.contact_duration < 0.05
    assert 0 < r.peak_overlap < 0.02 and r.peak_normal_force > 0


def test_replicates_differ_only_by_the_seed():
    a, b, a2 = run_drop(DropParams(seed=1)), run_drop(DropParams(seed=2)), run_drop(DropParams(seed=1))
    assert a == a2
    assert a.rebound_height != b.rebound_height


def test_bad_drop_parameters_are_refused():
    with pytest.raises(ValueError, match="drop height"):
        DropParams(height=-0.1)
    with pytest.raises(ValueError, match="shape"):
        DropParams(shape="cube")
    with pytest.raises(ValueError, match="restitution"):
        DropParams(restitution=1.5)
