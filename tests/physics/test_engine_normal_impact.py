"""Normal impacts in the engine against Hertz theory and the ODE of the same normal law.

References (tests/physics/reference_solutions.py, written independently of the engine):
Hertz's elastic impact in closed form (Johnson 1985, §11.4) and a DOP853 solution of EDEM's
Hertz–Mindlin (no slip) normal law with and without clipping of the attractive force.
Gravity is off in every impact here, so the rebound is the contact's alone.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from tests.physics import engine_scenes as es
from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics

E_VALUES = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
DROP_SPEED = math.sqrt(2 * 9.81 * 0.45)
"""Impact speed [m/s] of the paper's drop from H0 = 450 mm (Section 2.2.1)."""


def _sphere_plate_impact(e, v0, dt, clip=False, gap=0.0):
    """Sphere approaching the plane z = 0 at v0 from a centre height r + gap [m]."""
    sc = es.scene(gravity=(0, 0, 0), restitution=e)
    sc.add_body(es.sphere(), (0, 0, es.RADIUS + gap), velocity=(0, 0, -v0))
    sc.add_wall(PlaneWall())
    return Simulation(sc, dt=dt, clip_normal=clip)


def _hertz_sphere_plate(v0):
    return rs.hertz_elastic_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, v0)


def _contact_history(sim, duration, overlap_force):
    rows = es.run_recording(sim, duration, overlap_force)
    touching = rows[:, 0] > 0
    return touching.sum() * sim.dt, rows[:, 0].max(), rows[:, 1].max()


def test_elastic_sphere_plate_impact_has_hertz_contact_time_peak_overlap_and_peak_force():
    v0 = DROP_SPEED
    hertz = _hertz_sphere_plate(v0)
    sim = _sphere_plate_impact(1.0, v0, hertz.duration / 2000)

    def overlap_force(s):
        n, overlap, force = es.wall_contact_totals(s)
        return overlap, force

    t_c, d_max, f_max = _contact_history(sim, 1.5 * hertz.duration, overlap_force)
    assert t_c == pytest.approx(hertz.duration, rel=0.01)
    assert d_max == pytest.approx(hertz.max_overlap, rel=0.01)
    assert f_max == pytest.approx(hertz.max_force, rel=0.01)


def test_elastic_sphere_sphere_impact_has_hertz_contact_time_peak_overlap_and_peak_force():
    r1, r2, v0 = 0.02, 0.056, 1.3  # the beet's smallest and largest element (Section 2.1.2)
    small, large = es.sphere(r1), es.sphere(r2)
    sc = es.scene(gravity=(0, 0, 0), restitution=1.0)
    sc.add_body(small, (0, 0, 0), velocity=(0.7 * v0, 0, 0))
    sc.add_body(large, (r1 + r2, 0, 0), velocity=(-0.3 * v0, 0, 0))
    hertz = rs.hertz_elastic_impact(es.E_BEET_BEET, rs.effective_radius(r1, r2),
                                    rs.effective_mass(small.mass, large.mass), v0)
    sim = Simulation(sc, dt=hertz.duration / 2000)

    def overlap_force(s):
        rep = s.contact_report()
        if len(rep["pair_overlap"]) == 0:
            return 0.0, 0.0
        return rep["pair_overlap"].max(), np.linalg.norm(rep["pair_force"], axis=1).max()

    t_c, d_max, f_max = _contact_history(sim, 1.5 * hertz.duration, overlap_force)
    assert t_c == pytest.approx(hertz.duration, rel=0.01)
    assert d_max == pytest.approx(hertz.max_overlap, rel=0.01)
    assert f_max == pytest.approx(hertz.max_force, rel=0.01)


def _rebound_ratio(e, v0, dt, clip=False, gap=0.0):
    hertz = _hertz_sphere_plate(v0)
    sim = _sphere_plate_impact(e, v0, dt, clip=clip, gap=gap)
    sim.run(gap / v0 + 3.0 * hertz.duration)
    assert es.wall_contact_totals(sim)[0] == 0, "still in contact: run longer"
    return sim.vel[0, 2] / v0


@pytest.mark.parametrize("e", E_VALUES)
def test_unclipped_achieved_restitution_equals_the_ode_of_the_same_law(e):
    v0 = DROP_SPEED
    ode = rs.damped_hertz_normal_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, v0, e)
    achieved = _rebound_ratio(e, v0, _hertz_sphere_plate(v0).duration / 1000)
    assert achieved == pytest.approx(ode.restitution, abs=5e-4)


@pytest.mark.parametrize("e", E_VALUES)
def test_clipped_achieved_restitution_equals_the_clipped_ode_of_the_same_law(e):
    v0 = DROP_SPEED
    ode = rs.damped_hertz_normal_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, v0, e,
                                        clip_attractive=True)
    achieved = _rebound_ratio(e, v0, _hertz_sphere_plate(v0).duration / 1000, clip=True)
    assert achieved == pytest.approx(ode.restitution, abs=5e-4)


def _observed_orders(errors):
    errors = np.abs(np.asarray(errors))
    return np.log2(errors[:-1] / errors[1:])


PHASES = 16


def _rebound_error_envelope(e, steps_per_contact):
    """Largest |rebound speed ratio − ODE| over PHASES onset phases, at dt = t_c/n for each n.

    Where δ = 0 falls inside a step changes the error's size and sign from one dt to the next
    (the law is not smooth at δ = 0), so the pairwise ratio of single runs is not an order; the
    envelope over onset phases (the contact starting (j + ½)/PHASES of a step after t = 0) is
    the error bound, whose decay with dt is the observed order."""
    v0 = DROP_SPEED
    t_c = _hertz_sphere_plate(v0).duration
    ode = rs.damped_hertz_normal_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, v0, e)
    envelope = []
    for n in steps_per_contact:
        dt = t_c / n
        envelope.append(max(abs(_rebound_ratio(e, v0, dt, gap=(j + 0.5) / PHASES * v0 * dt)
                                - ode.restitution) for j in range(PHASES)))
    return envelope


def test_elastic_impact_rebound_speed_converges_at_second_order_in_the_time_step():
    """e = 1 (Hertz spring only, force ∝ δ^{3/2}) at dt = t_c/10, t_c/20, t_c/40."""
    envelope = _rebound_error_envelope(1.0, (10, 20, 40))
    assert min(_observed_orders(envelope)) >= 1.8, envelope


@pytest.mark.xfail(strict=True, reason=(
    "Known, precisely located, not an engine defect: EDEM's normal dashpot coefficient is "
    "2 sqrt(5/6) beta sqrt(Sn m*) with Sn = 2E* sqrt(R* delta), i.e. it scales as delta^(1/4), "
    "so the total force is not smooth where the contact starts and ends inside a step; a fixed-step "
    "scheme then has a rebound error O(dt^(1+1/4)) (observed order 1.1-1.55 for e = 0.1, 0.508, 0.9). "
    "A separately written velocity Verlet (explicit predictor as in the engine, or implicit in the "
    "dashpot velocity) reproduces the engine's rebound to 1e-15. Away from delta = 0 the damped "
    "scheme is second order (test below); the elastic impact converges at order 2.5. LIGGGHTS 3.8 with "
    "the same law, same impact and same 16-phase envelope (bench/impact_order.py, 2026-12-13): damped "
    "orders 1.07, 1.07 (beetdem 1.55, 1.22); elastic 2.63, 2.56, its errors equal to beetdem's."))
def test_damped_impact_rebound_speed_converges_at_second_order_in_the_time_step():
    """e = 0.508 (the paper's beet-steel value, Section 3.1) at dt = t_c/10, t_c/20, t_c/40."""
    envelope = _rebound_error_envelope(0.508, (10, 20, 40))
    assert min(_observed_orders(envelope)) >= 1.8, envelope


def test_damped_contact_that_never_separates_converges_at_second_order_in_the_time_step():
    """A sphere released at rest from 1.5x its static overlap oscillates on the plate under
    gravity without leaving it (the overlap stays above 0.7x static), so the damped law is smooth
    along the path: the velocity after 20 ms against DOP853 at dt, dt/2, dt/4."""
    e, g = 0.508, 9.81
    tpl = es.sphere()
    m, r = tpl.mass, es.RADIUS
    k_n = 4.0 / 3.0 * es.E_BEET_STEEL * math.sqrt(r)
    c_n = 2.0 * math.sqrt(5.0 / 6.0) * (-rs.edem_beta(e)) * math.sqrt(2.0 * es.E_BEET_STEEL * math.sqrt(r) * m)
    d0, t_end = 1.5 * es.equilibrium_overlap(m * g), 0.02

    def rhs(t, y):  # overlap d, its rate d' (approach positive); EDEM normal law plus gravity
        return [y[1], g - (k_n * y[0] ** 1.5 + c_n * y[0] ** 0.25 * y[1]) / m]

    sol = solve_ivp(rhs, (0, t_end), [d0, 0.0], method="DOP853", rtol=1e-13, atol=[1e-18, 1e-15],
                    dense_output=True)
    assert sol.sol(np.linspace(0, t_end, 4001))[0].min() > 0.7 * d0 / 1.5
    errors = []
    for k in (1, 2, 4):
        sc = es.scene(restitution=e)
        sc.add_body(tpl, (0, 0, r - d0))
        sc.add_wall(PlaneWall())
        sim = Simulation(sc, dt=t_end / (40 * k))
        sim.advance(40 * k)
        errors.append(-sim.vel[0, 2] - sol.y[1, -1])
    assert min(_observed_orders(errors)) >= 1.8, errors
