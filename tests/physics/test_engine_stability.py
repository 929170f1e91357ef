"""The stable time step of the current contacts (beetdem.engine.stability) and the health
check built on it: the estimate is the damped-oscillator limit of the contacts' own
stiffness and damping, it is conservative where the integration really diverges, and a run
whose step exceeds it is stopped before its contacts blow up (issue 3: no silent blow-up;
the 2500-beet unloading column of NOTES.md)."""

import math

import numpy as np
import pytest

from beetdem.engine import simulation as simulation_module
from beetdem.engine.contact_law import damping_ratio_beta
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from tests.physics import engine_scenes as es

pytestmark = pytest.mark.physics

R = es.RADIUS


def resting_sphere(gravity: float, restitution: float, dt_fraction: float = 1.0) -> Simulation:
    """A beet sphere settled on a steel plate under ``gravity`` [m/s²]."""
    sc = es.scene(gravity=(0.0, 0.0, -gravity), restitution=restitution)
    sc.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material="steel"))
    sc.add_body(es.sphere(), (0.0, 0.0, R))
    sim = Simulation(sc, dt_fraction=dt_fraction)
    sim.run(0.5, check_every=50)
    return sim


def amplitude_growth(sim: Simulation, steps: int = 400) -> float:
    """Ratio of the height oscillation's range over the last and the first 50 of ``steps``
    steps after a 0.1 mm/s push."""
    sim.vel[0, 2] += 1e-4
    z = []
    for _ in range(steps):
        sim.advance(1)
        z.append(sim.pos[0, 2])
    return float(np.ptp(z[-50:]) / np.ptp(z[:50]))


def damped_limit(k, c, m):
    omega = math.sqrt(k / m)
    zeta = c / (2.0 * math.sqrt(k * m))
    return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)


def test_stable_step_of_a_resting_sphere_is_the_limit_of_its_damped_contact_oscillators():
    sim = resting_sphere(9.81, 0.5, dt_fraction=0.2)
    delta = float(sim.slot_delta[0, 0])
    m, a = float(sim.mass[0]), R - 0.5 * delta
    sqrt_rd = math.sqrt(R * delta)
    sn, st = 2.0 * es.E_BEET_STEEL * sqrt_rd, 8.0 * es.G_BEET_STEEL * sqrt_rd
    g = -2.0 * math.sqrt(5.0 / 6.0) * damping_ratio_beta(0.5)
    gn, gt = g * math.sqrt(sn * m), g * math.sqrt(st * m)
    translation = damped_limit(max(sn, st), max(gn, gt), m)
    rotation = damped_limit(st * a * a, gt * a * a, 0.4 * m * R * R)   # a ∥ n: no normal lever
    dt_stable, body = sim.stable_time_step()
    assert body == 0
    assert dt_stable == pytest.approx(min(translation, rotation), rel=1e-12)


def test_without_contacts_every_step_is_stable():
    sc = es.scene()
    sc.add_body(es.sphere(), (0.0, 0.0, 1.0))
    assert Simulation(sc).stable_time_step() == (math.inf, -1)


@pytest.mark.parametrize("restitution", [0.1, 0.5, 0.9])
def test_a_pushed_resting_sphere_settles_again_wherever_the_estimate_allows_the_step(restitution,
                                                                                    monkeypatch):
    guard = simulation_module.MIN_STABILITY_RATIO
    monkeypatch.setattr(simulation_module, "MIN_STABILITY_RATIO", 0.0)   # measure, do not stop
    allowed = 0
    for gravity in (0.5, 2.0, 5.0, 9.81, 20.0, 40.0):
        sim = resting_sphere(gravity, restitution)      # dt = the Rayleigh time: the largest step
        # the estimate allowed the step at every check that saw the contact (at 40 m/s² and
        # e = 0.1 the first impact already diverges between two checks: never seen, excluded)
        if guard <= sim.min_stability_ratio < math.inf:
            allowed += 1
            assert sim.slot_n[0] == 1 and amplitude_growth(sim) < 1.0
    assert allowed >= 1


def test_the_health_check_stops_a_run_whose_contact_oscillation_would_diverge(monkeypatch):
    sc_args = (9.81, 0.1)   # strongly damped contact at the largest step: beyond the estimate
    with pytest.raises(RuntimeError, match=r"stable step of body 0's current contacts"):
        resting_sphere(*sc_args)
    guard = simulation_module.MIN_STABILITY_RATIO
    monkeypatch.setattr(simulation_module, "MIN_STABILITY_RATIO", 0.0)
    sim = resting_sphere(*sc_args)
    assert sim.min_stability_ratio < guard
    assert amplitude_growth(sim) > 1.0   # unchecked, the push grows: the stop was needed


def test_a_default_step_leaves_a_wide_margin_under_normal_load():
    sim = resting_sphere(9.81, 0.5, dt_fraction=0.2)
    assert sim.min_stability_ratio > 4.0


def test_the_estimate_uses_the_contact_laws_own_stiffnesses_and_damping():
    """stability._springs restates Sn, St and γ of the contact law for the estimate; they
    must stay the law's (Sn from normal_hertz, St from the stored tangential history)."""
    from beetdem.engine.contact_law import normal_hertz
    from beetdem.engine.stability import _springs

    sim = resting_sphere(9.81, 0.5, dt_fraction=0.2)
    delta, m = float(sim.slot_delta[0, 0]), float(sim.mass[0])
    beta = damping_ratio_beta(0.5)
    sn, st, gn, gt = _springs(delta, R, m, es.E_BEET_STEEL, es.G_BEET_STEEL, beta)
    assert sn == normal_hertz(delta, 0.0, R, m, es.E_BEET_STEEL, beta, False)[2]
    assert st == pytest.approx(float(sim.slot_hist[0, 0, 3]), rel=1e-6)   # St of the last step
    assert gn == -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(sn * m)
