"""Simulation.trace records a body inside the jitted loop exactly as Python would read
the state after each single step (beetdem/engine/probe.py)."""

import numpy as np
import pytest

from beetdem.engine.probe import TRACE_COLUMNS
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from beetdem.experiments.common import body_wall_overlap, lowest_point_height
from tests.physics import engine_scenes as es

pytestmark = pytest.mark.physics
COL = {name: k for k, name in enumerate(TRACE_COLUMNS)}


def bouncing_clump():
    """A tilted two-sphere clump 2 cm above a steel plate, so both falling and
    impact steps (one and two elements touching) are traced."""
    sc = es.scene(restitution=0.6, mu_s=0.5)
    tpl = es.clump_template([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.0]], [0.04, 0.03])
    q = np.array([np.cos(0.2), 0.0, np.sin(0.2), 0.0])
    sc.add_body(tpl, (0.0, 0.0, 0.08), q, angular_velocity=(0.0, 3.0, 0.0))
    sc.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0)))
    return sc


def stepwise(sim, n):
    rows = []
    for _ in range(n):
        sim.step()
        contacts = int(sim.slot_n.sum())
        rows.append([sim.time, *sim.pos[0], *sim.vel[0], lowest_point_height(sim), contacts,
                     body_wall_overlap(sim), *(-sim.wall_force(0))])
    return np.array(rows)


def test_trace_rows_are_the_state_after_each_step():
    n = 1500
    traced = Simulation(bouncing_clump(), dt_fraction=0.1, threads=1).trace(n)
    reference = stepwise(Simulation(bouncing_clump(), dt_fraction=0.1, threads=1), n)
    assert traced.shape == (n, len(TRACE_COLUMNS))
    assert traced[:, COL["wall_contacts"]].max() >= 1, "the clump must reach the plate"
    np.testing.assert_array_equal(traced, reference)


def test_trace_leaves_the_simulation_where_advance_would():
    a = Simulation(bouncing_clump(), dt_fraction=0.1, threads=1)
    b = Simulation(bouncing_clump(), dt_fraction=0.1, threads=1)
    a.trace(700)
    b.advance(700)
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.angmom, b.angmom)
    assert a.step_count == b.step_count == 700


def test_trace_of_a_body_that_does_not_exist_is_refused():
    sim = Simulation(bouncing_clump(), threads=1)
    with pytest.raises(ValueError, match="body must lie in 0..0, got 3"):
        sim.trace(10, body=3)
