"""Time series of chosen quantities (beetdem.output.series) against closed forms: free fall
(velocity Verlet is exact under a constant force) and a sphere at rest on a plate (the plate
carries its weight; the Hertz spring stores 2/5 F δ)."""

import numpy as np
import pandas as pd
import pytest

from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from beetdem.output import QUANTITIES, TimeSeries, body_position, body_velocity, wall_force
from tests.physics import engine_scenes as es

pytestmark = pytest.mark.physics

G = 9.81
Z0 = 2.0


def _falling():
    sc = es.scene()
    sc.add_body(es.sphere(), (0.0, 0.0, Z0))
    return Simulation(sc, dt=1e-4)


def _resting():
    sc = es.scene(restitution=0.3)
    tpl = es.sphere()
    sc.add_body(tpl, (0.0, 0.0, es.RADIUS - es.equilibrium_overlap(tpl.mass * G)))
    sc.add_wall(PlaneWall())
    return Simulation(sc), tpl


def test_free_fall_records_kinetic_energy_and_height_of_the_closed_form():
    sim = _falling()
    series = TimeSeries(50, "kinetic_energy", "potential_energy", z=body_position(0), v=body_velocity(0))
    sim.run(0.3, observers=[series])
    f = series.frame()
    assert list(f.step) == list(range(50, 3001, 50)) and len(f) == 60
    m = es.sphere().mass
    assert f.kinetic_energy.to_numpy() == pytest.approx(0.5 * m * (G * f.time) ** 2, rel=1e-12)
    assert f.z_z.to_numpy() == pytest.approx(Z0 - 0.5 * G * f.time**2, rel=1e-12)
    assert f.v_z.to_numpy() == pytest.approx(-G * f.time, rel=1e-12)
    total = f.kinetic_energy + f.potential_energy
    assert np.ptp(total) < 1e-12 * abs(total.iloc[0])


def test_a_resting_sphere_loads_the_plate_with_its_weight_and_stores_two_fifths_f_delta():
    sim, tpl = _resting()
    series = TimeSeries(100, "elastic_energy", "wall_contacts", "pair_contacts", floor=wall_force(0))
    sim.run(0.2, observers=[series])
    last = series.frame().iloc[-1]
    weight = tpl.mass * G
    assert (last.wall_contacts, last.pair_contacts) == (1, 0)
    assert last.floor_z == pytest.approx(-weight, rel=1e-6)       # the elements push the plate down
    assert abs(last.floor_x) + abs(last.floor_y) < 1e-9 * weight
    delta = es.RADIUS - sim.pos[0, 2]
    assert last.elastic_energy == pytest.approx(0.4 * weight * delta, rel=1e-5)


def test_recording_leaves_the_run_bit_for_bit_unchanged():
    plain, _ = _resting()
    plain.run(0.05)
    watched, _ = _resting()
    watched.run(0.05, observers=[TimeSeries(3, *sorted(QUANTITIES))])
    for a in ("pos", "quat", "vel", "angmom", "slot_hist", "slot_force"):
        assert np.array_equal(getattr(plain, a), getattr(watched, a)), a


def test_the_table_reads_back_exactly_from_csv(tmp_path):
    sim = _falling()
    series = TimeSeries(7, "kinetic_energy", z=body_position(0))
    sim.run(0.01, observers=[series])
    series.write(sim)                 # the final state, unless already recorded
    back = pd.read_csv(series.write_csv(tmp_path / "s.csv"))
    pd.testing.assert_frame_equal(back, series.frame(), check_exact=True)
    assert back.step.iloc[-1] == sim.step_count


def test_bad_quantities_are_refused_with_their_name():
    with pytest.raises(ValueError, match="unknown quantities"):
        TimeSeries(10, "kinetic")
    with pytest.raises(ValueError, match="interval"):
        TimeSeries(0, "kinetic_energy")
    with pytest.raises(ValueError, match="reserved"):
        TimeSeries(10, time=lambda s: s.time)
    with pytest.raises(TypeError, match="'height' must be callable"):
        TimeSeries(10, height=3.0)
    sim = _falling()
    with pytest.raises(FloatingPointError, match="'bad' is not finite"):
        sim.run(0.01, observers=[TimeSeries(10, bad=lambda s: float("nan"))])
    with pytest.raises(ValueError, match="shape"):
        sim.run(0.01, observers=[TimeSeries(10, pair=lambda s: (1.0, 2.0))])
