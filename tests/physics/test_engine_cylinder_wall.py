"""The open cylinder wall acts on its lateral surface from both sides (thin shell)."""

import numpy as np
import pytest

from beetdem.bodies import sphere_template
from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import CylinderWall
from beetdem.materials import BEET

pytestmark = pytest.mark.physics

R_CYL, R_SPHERE, OVERLAP = 0.30, 0.04, 0.001


def _radial_force(centre_distance: float) -> tuple[float, int]:
    scene = Scene(gravity=(0.0, 0.0, 0.0))
    scene.add_body(sphere_template(R_SPHERE, BEET.density), (centre_distance, 0.0, 0.5))
    scene.add_wall(CylinderWall(radius=R_CYL, height=1.0))
    sim = Simulation(scene)
    return float(sim.force[0, 0]), sim.contact_count()[1]


def test_a_sphere_touching_the_inside_is_pushed_towards_the_axis():
    fx, n = _radial_force(R_CYL - R_SPHERE + OVERLAP)
    assert n == 1 and fx < 0


def test_a_sphere_touching_the_outside_is_pushed_away_from_the_axis():
    fx, n = _radial_force(R_CYL + R_SPHERE - OVERLAP)
    assert n == 1 and fx > 0


def test_inside_and_outside_contacts_of_equal_overlap_have_equal_force():
    inside, _ = _radial_force(R_CYL - R_SPHERE + OVERLAP)
    outside, _ = _radial_force(R_CYL + R_SPHERE - OVERLAP)
    assert np.isclose(-inside, outside, rtol=1e-12)


def test_a_sphere_well_outside_the_cylinder_feels_nothing():
    fx, n = _radial_force(0.5)
    assert n == 0 and fx == 0.0
