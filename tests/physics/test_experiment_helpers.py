"""Measurement helpers of the virtual experiments, on synthetic inputs (no engine run)."""

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

from beetdem.bodies import BodyTemplate
from beetdem.experiments.common import (kinetic_energy_below, lowest_point_offset,
                                        perturbed_orientation, quat_from_axis_angle,
                                        resting_orientation, rotate, summarise)
from beetdem.experiments.slide import SlideDetector, SlideParams

pytestmark = pytest.mark.physics


def rotation_angle(q):
    return 2 * math.acos(min(1.0, abs(q[0])))


def test_zero_perturbation_returns_the_base_orientation():
    base = quat_from_axis_angle((0, 0, 1), 0.3)
    assert np.allclose(perturbed_orientation(base, seed=5, sigma=0.0), base)


def test_perturbation_is_seeded_and_has_the_stated_maxwell_mean_angle():
    """φ = σ z, z ~ N(0, I3): |φ| has the Maxwell mean 2σ√(2/π)."""
    sigma = math.radians(3.0)
    base = np.array([1.0, 0, 0, 0])
    assert np.array_equal(perturbed_orientation(base, 7, sigma), perturbed_orientation(base, 7, sigma))
    angles = [rotation_angle(perturbed_orientation(base, s, sigma)) for s in range(4000)]
    assert np.mean(angles) == pytest.approx(2 * sigma * math.sqrt(2 / math.pi), rel=0.03)


def test_negative_sigma_is_refused():
    with pytest.raises(ValueError, match="sigma"):
        perturbed_orientation((1, 0, 0, 0), 0, -0.1)


def snowman():
    return BodyTemplate(offsets=[[0, 0, -0.02], [0, 0, 0.06]], radii=[0.05, 0.02], mass=1.0,
                        inertia=[1e-3, 1e-3, 1e-3])


def test_lowest_point_of_a_union_of_spheres_in_any_orientation():
    t = snowman()
    assert lowest_point_offset(t, (1, 0, 0, 0)) == pytest.approx(-0.07)
    flipped = quat_from_axis_angle((1, 0, 0), math.pi)
    assert lowest_point_offset(t, flipped) == pytest.approx(-0.08)
    side = quat_from_axis_angle((1, 0, 0), math.pi / 2)
    assert lowest_point_offset(t, side) == pytest.approx(-0.05)


def test_resting_orientation_puts_the_centre_of_mass_lowest():
    t = snowman()
    q = resting_orientation(t, axis=(1, 0, 0), step_deg=0.5)
    # height of the centre of mass at roll angle φ: max(0.05 + 0.02 cos φ, 0.02 − 0.06 cos φ),
    # lowest where both spheres touch, cos φ = −0.375: 0.0425 m
    assert -lowest_point_offset(t, q) == pytest.approx(0.0425, abs=1e-5)


def test_rotate_matches_a_quarter_turn_about_z():
    assert np.allclose(rotate(quat_from_axis_angle((0, 0, 1), math.pi / 2), [[1.0, 0, 0]]), [[0, 1.0, 0]])


def fake_sim(t, pos):
    return SimpleNamespace(time=t, pos=np.array([pos], float))


def plate_point(p, angle, local):
    """A point fixed in the plate frame, in world coordinates at plate angle ``angle``."""
    q = quat_from_axis_angle((0.0, -1.0, 0.0), angle)
    return rotate(q, [local])[0] + np.array([-0.5 * p.plate_side, 0, 0])


def test_a_body_carried_rigidly_by_the_turning_plate_does_not_count_as_sliding():
    p = SlideParams()
    local = np.array([0.15, 0.01, 0.06])
    det = SlideDetector(p)
    for t in np.linspace(0, 30, 301):
        assert not det(fake_sim(t, plate_point(p, t * p.tilt_rate, local)))


def test_sliding_onset_is_the_angle_at_which_the_in_plane_displacement_passes_the_threshold():
    p = SlideParams()
    local = np.array([0.15, 0.0, 0.06])
    det = SlideDetector(p)
    t_slip = 20.0
    fired = None
    for t in np.arange(0, 30, 0.01):
        s = max(0.0, t - t_slip) * 0.01  # 10 mm/s down the slope after t_slip
        if det(fake_sim(t, plate_point(p, t * p.tilt_rate, local - [s, 0, 0]))):
            fired = t
            break
    t_onset = t_slip + p.slide_threshold / 0.01
    assert t_onset <= fired < t_onset + 0.011
    # interpolated between the bracketing checks: exact for a displacement linear in time
    assert det.angle == pytest.approx(t_onset * p.tilt_rate, rel=1e-6)


def test_kinetic_energy_rule_needs_consecutive_checks():
    rule = kinetic_energy_below(1.0, hold=2)
    sim = SimpleNamespace(kinetic_energy=lambda: 0.5)
    hot = SimpleNamespace(kinetic_energy=lambda: 2.0)
    assert [rule(sim), rule(hot), rule(sim), rule(sim)] == [False, False, False, True]


@dataclass(frozen=True)
class R:
    x: float
    seed: int


def test_replicate_summary_is_mean_and_sample_std():
    s = summarise([R(1.0, 0), R(2.0, 1), R(4.0, 2)], "x")
    assert s.mean["x"] == pytest.approx(7 / 3)
    assert s.std["x"] == pytest.approx(np.std([1, 2, 4], ddof=1))
    assert s.values == (1.0, 2.0, 4.0)


class _ExactEveryCheck(SlideDetector):
    """The detector without its floating-point screen: the exact displacement at every check."""

    def _clearly_below(self, x, angle):
        return False


def test_the_screened_sliding_detector_gives_the_exact_detectors_onset_bit_for_bit():
    from beetdem.experiments import slide
    p = SlideParams(static_friction=0.6, seed=1)
    angles = []
    for detector in (SlideDetector(p), _ExactEveryCheck(p)):
        settle, tilt = slide.phases(p, detector)
        sim = slide.Simulation(slide.build_scene(p), dt_fraction=p.dt_fraction, threads=1)
        slide.run_phases(sim, [settle])
        sim = slide.Simulation(slide.build_tilt_scene(p, sim.pos[0], sim.quat[0], sim.vel[0],
                                                      sim.omega[0]), dt=sim.dt, threads=1)
        detector(sim)
        slide.run_phases(sim, [tilt])
        angles.append(detector.angle)
    assert angles[0] == angles[1]
    assert angles[0] == slide.run_slide(p).sliding_angle
