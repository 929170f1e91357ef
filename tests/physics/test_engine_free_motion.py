"""Bodies without contacts: free flight under gravity and torque-free rotation of a clump.

References: the parabola x0 + v0 t + ½ g t² (velocity Verlet is exact for a constant force,
so only round-off may differ) and a DOP853 solution of Euler's equations
(tests/physics/reference_solutions.py: free_rigid_body_rotation).
"""

import numpy as np
import pytest

from beetdem.engine.simulation import Simulation
from tests.physics import engine_scenes as es
from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics


def test_free_flight_follows_the_parabola_to_round_off():
    x0, v0, g = np.array([0.1, -0.2, 0.5]), np.array([1.0, 0.3, 3.0]), np.array([0.0, 0.0, -9.81])
    sc = es.scene(gravity=g)
    sc.add_body(es.sphere(), x0, velocity=v0)
    sim = Simulation(sc)
    for _ in range(4):
        sim.advance(250)
        t = sim.step_count * sim.dt
        assert np.allclose(sim.pos[0], x0 + v0 * t + 0.5 * g * t * t, rtol=0, atol=1e-12)
        assert np.allclose(sim.vel[0], v0 + g * t, rtol=0, atol=1e-12)
    assert np.all(sim.omega == 0.0)


def _spinning_clump(omega_body, dt):
    tpl = es.asymmetric_clump()
    sc = es.scene(gravity=(0, 0, 0))
    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.linalg.norm(q0)
    sc.add_body(tpl, (0, 0, 0), orientation=q0,
                angular_velocity=rs.quat_to_matrix(q0) @ np.asarray(omega_body, float))
    return tpl, q0, Simulation(sc, dt=dt)


# Near the intermediate axis: the most demanding torque-free motion (a tumbling flip).
OMEGA_BODY = (0.3, 6.0, 0.4)


def test_torque_free_asymmetric_clump_keeps_its_angular_momentum_and_kinetic_energy():
    tpl, q0, sim = _spinning_clump(OMEGA_BODY, dt=2e-4)
    assert tpl.inertia[0] < tpl.inertia[1] < tpl.inertia[2]
    l0, ke0 = sim.angmom[0].copy(), sim.kinetic_energy()
    ke = es.run_recording(sim, 4.0, lambda s: s.kinetic_energy(), every=50)
    assert np.allclose(sim.angmom[0], l0, rtol=0, atol=1e-13 * np.linalg.norm(l0))
    assert np.max(np.abs(ke / ke0 - 1)) < 1e-6  # bounded O(dt²) oscillation, no drift
    assert np.linalg.norm(sim.vel[0]) == 0.0


def test_torque_free_asymmetric_clump_follows_eulers_equations():
    tpl, q0, sim = _spinning_clump(OMEGA_BODY, dt=1e-4)
    times = np.array([0.5, 1.0, 2.0, 3.0])
    ref = rs.free_rigid_body_rotation(tpl.inertia, OMEGA_BODY, times, quat0=q0)
    scale = np.linalg.norm(OMEGA_BODY)
    for k, t in enumerate(times):
        sim.advance(int(round(t / sim.dt)) - sim.step_count)
        assert np.linalg.norm(es.body_omega_in_body_frame(sim) - ref.omega_body[k]) < 1e-5 * scale
        assert np.linalg.norm(sim.omega[0] - ref.omega_world[k]) < 1e-5 * scale
