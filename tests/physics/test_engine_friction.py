"""Coulomb friction of the Hertz–Mindlin (no slip) tangential law in the engine.

References (tests/physics/reference_solutions.py): the block on an incline (paper Eq. 2:
sliding starts at tan α = μs, then a = g (sin α − μ cos α), static = kinetic friction in
Hertz–Mindlin) and the sliding sphere that rolls at 5u0/7 after 2u0/(7 μ g).
"""

import math

import numpy as np
import pytest

from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import Motion, PlaneWall
from tests.physics import engine_scenes as es
from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics

MU_S = 0.757
"""Paper's calibrated beet–steel static friction (Section 3.2)."""
ALPHA_C = math.atan(MU_S)
"""Critical angle of paper Eq. 2, 37.13° [rad]."""


def _block_on_incline(alpha, mu_s=MU_S):
    """The four-sphere square block resting (static Hertz overlap) on a plane through the
    origin tilted by α about y; downhill is +x.  Returns the scene and the downhill unit."""
    tpl = es.square_block()
    normal = np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    sc = es.scene(restitution=0.5, mu_s=mu_s)
    overlap = es.equilibrium_overlap(tpl.mass * 9.81 * math.cos(alpha) / 4)
    sc.add_body(tpl, normal * (es.RADIUS - overlap),
                orientation=(math.cos(alpha / 2), 0.0, math.sin(alpha / 2), 0.0))
    return sc, tpl, normal


def _tilted_to(alpha, tilt=math.radians(3.0), rate=math.radians(1.0), settle=0.5):
    """The paper's procedure (Section 2.2.2): the block settles on the plate at α − 3°, then
    the plate is tilted slowly (1°/s about the y axis through the block's contact patch) up
    to α and held there.  Returns the simulation at the end of the tilt."""
    sc, tpl, normal = _block_on_incline(alpha - tilt)
    sc.add_wall(PlaneWall(normal=tuple(normal), motion=Motion(
        angular_velocity=(0.0, rate, 0.0), start=settle, stop=settle + tilt / rate)))
    sim = Simulation(sc)
    sim.run(settle + tilt / rate)
    return sim


def _downhill_track(sim, alpha, hold):
    downhill = np.array([math.cos(alpha), 0.0, -math.sin(alpha)])
    rows = es.run_recording(sim, hold, lambda s: [s.time, s.pos[0] @ downhill, s.vel[0] @ downhill],
                            every=20)
    return rows[:, 0], rows[:, 1] - rows[0, 1], rows[:, 2]


def test_block_on_incline_stays_when_tan_alpha_is_below_mu_s_by_0_2_degrees():
    alpha = ALPHA_C - math.radians(0.2)
    t, x, v = _downhill_track(_tilted_to(alpha), alpha, hold=1.5)
    assert abs(x[-1]) < 1e-4  # less than 0.1 mm in 1.5 s
    assert np.max(np.abs(v[len(v) // 2:])) < 1e-6


def test_block_on_incline_slides_when_tan_alpha_exceeds_mu_s_by_0_2_degrees():
    alpha = ALPHA_C + math.radians(0.2)
    t, x, v = _downhill_track(_tilted_to(alpha), alpha, hold=1.5)
    late = t > t[0] + 0.3
    measured = np.polyfit(t[late], v[late], 1)[0]
    assert measured == pytest.approx(rs.incline_block_acceleration(alpha, MU_S), rel=0.01)
    assert x[-1] > 0.02


@pytest.mark.parametrize("above_deg", [5.0, 15.0])
def test_sliding_block_accelerates_at_g_times_sin_alpha_minus_mu_cos_alpha(above_deg):
    alpha = ALPHA_C + math.radians(above_deg)
    sc, tpl, normal = _block_on_incline(alpha)
    sc.add_wall(PlaneWall(normal=tuple(normal)))
    t, x, v = _downhill_track(Simulation(sc), alpha, hold=0.6)
    late = t > 0.1
    measured = np.polyfit(t[late], v[late], 1)[0]
    assert measured == pytest.approx(rs.incline_block_acceleration(alpha, MU_S), rel=0.01)


def test_sliding_non_spinning_sphere_rolls_at_five_sevenths_of_its_speed():
    u0, mu = 1.0, 0.3
    tpl = es.sphere()
    sc = es.scene(restitution=0.5, mu_s=mu)
    sc.add_body(tpl, (0, 0, es.RADIUS - es.equilibrium_overlap(tpl.mass * 9.81)), velocity=(u0, 0, 0))
    sc.add_wall(PlaneWall())
    ref = rs.sliding_sphere_to_rolling(u0, es.RADIUS, mu)
    rows = es.run_recording(Simulation(sc), 3 * ref.time,
                            lambda s: [s.time, s.vel[0, 0], s.omega[0, 1]], every=5)
    t, u, w = rows.T
    sliding = (t > 0.1 * ref.time) & (t < 0.8 * ref.time)
    deceleration = -np.polyfit(t[sliding], u[sliding], 1)[0]
    assert deceleration == pytest.approx(mu * 9.81, rel=0.01)  # kinetic friction μ m g
    assert u[-1] == pytest.approx(ref.velocity, rel=2e-3)  # 5 u0 / 7
    assert w[-1] == pytest.approx(ref.angular_velocity, rel=2e-3)
    # The rigid-body roll time 2u0/(7μg) is where the sliding line meets 5u0/7; the slip itself
    # dies out a few tangential-spring periods (~10 ms here) later and never returns.
    slip = u - es.RADIUS * w
    assert np.all(np.abs(slip[t > 1.5 * ref.time]) < 1e-3 * u0)
