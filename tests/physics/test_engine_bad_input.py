"""Bad input is refused with a ValueError whose message names the bad value (issue 3,
"Done when"): a body with a NaN position, a negative radius or mass, a restitution
outside (0, 1], negative friction, a time step above the Rayleigh time."""

import math

import numpy as np
import pytest

from beetdem.bodies import BodyTemplate
from beetdem.engine.simulation import Simulation
from beetdem.materials import BEET, Interaction, rayleigh_time
from tests.physics import engine_scenes as es

pytestmark = pytest.mark.physics


def test_body_with_a_nan_position_is_refused_naming_the_nan():
    sc = es.scene()
    with pytest.raises(ValueError, match=r"position.*nan"):
        sc.add_body(es.sphere(), (0.0, float("nan"), 0.1))


def test_template_with_a_negative_radius_is_refused_naming_the_radius():
    with pytest.raises(ValueError, match=r"radi.*-0\.02"):
        BodyTemplate(offsets=np.zeros((1, 3)), radii=np.array([-0.02]), mass=0.3,
                     inertia=np.full(3, 1e-4))


def test_template_with_a_negative_mass_is_refused_naming_the_mass():
    with pytest.raises(ValueError, match=r"mass.*-0\.3"):
        BodyTemplate(offsets=np.zeros((1, 3)), radii=np.array([0.02]), mass=-0.3,
                     inertia=np.full(3, 1e-4))


@pytest.mark.parametrize("e, shown", [(0.0, r"0\.0"), (1.2, r"1\.2"), (-0.5, r"-0\.5"),
                                      (float("nan"), "nan")])
def test_restitution_outside_zero_one_is_refused_naming_the_value(e, shown):
    with pytest.raises(ValueError, match=rf"restitution.*{shown}"):
        Interaction(restitution=e, static_friction=0.5)


@pytest.mark.parametrize("field", ["static_friction", "rolling_friction"])
def test_negative_friction_is_refused_naming_the_value(field):
    kwargs = {"restitution": 0.5, "static_friction": 0.5, field: -0.1}
    with pytest.raises(ValueError, match=rf"{field.replace('_', ' ')}.*-0\.1"):
        Interaction(**kwargs)


def test_time_step_above_the_rayleigh_time_is_refused_naming_both():
    sc = es.scene()
    sc.add_body(es.sphere(), (0, 0, 1.0))
    t_r = rayleigh_time(es.RADIUS, BEET)
    dt = 1.01 * t_r
    with pytest.raises(ValueError, match=rf"{dt:.3e}.*Rayleigh.*{t_r:.3e}"):
        Simulation(sc, dt=dt)
    assert Simulation(sc, dt=0.99 * t_r).dt == pytest.approx(0.99 * t_r)  # the limit is T_R itself
    assert math.isclose(Simulation(sc).dt, 0.2 * t_r)  # default: 20 % of T_R


def _two_spheres():
    sc = es.scene()
    sc.add_body(es.sphere(), (0.0, 0.0, 0.5))
    sc.add_body(es.sphere(), (1.0, 0.0, 0.5))
    return Simulation(sc, threads=1)


def test_a_state_gone_non_finite_stops_the_run_naming_the_body():
    sim = _two_spheres()
    sim.vel[1, 2] = float("inf")
    with pytest.raises(FloatingPointError, match=r"body 1 has a non-finite"):
        sim.run(10 * sim.dt, check_every=1)


def test_a_runaway_body_stops_the_run_naming_it():
    """A body at thousands of m/s is a numerical blow-up (a 2500-beet unloading run threw one
    ~700 km); the run stops at the next check instead of carrying on."""
    sim = _two_spheres()
    sim.vel[0] = (0.0, 3000.0, 0.0)
    with pytest.raises(RuntimeError, match=r"body 0 moves at 3000 m/s \(> 1000 m/s\)"):
        sim.run(10 * sim.dt, check_every=1)


def test_a_finite_state_runs_on():
    sim = _two_spheres()
    sim.run(10 * sim.dt, check_every=1)
    assert sim.step_count == 10


def test_an_element_with_too_many_wall_features_stops_the_run_naming_it():
    sim = _two_spheres()
    sim.advance(1)
    sim._overflow[1] = 1      # what the wall kernel flags when an element exceeds its slots
    with pytest.raises(RuntimeError, match=r"element 1 touches more than"):
        sim._check_health()
