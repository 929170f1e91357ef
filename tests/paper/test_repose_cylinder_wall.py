"""The repose cylinder is the engine's analytic CylinderWall: beets stay on the side they
start on, the lift moves it, and the experiments build it (issue 6, item 1)."""

import numpy as np
import pytest

from beetdem.bodies import sphere_template
from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import CylinderWall, MeshWall, Motion, PlaneWall
from beetdem.experiments.repose import (ReposeParams, build_scene, cylinder_wall, repose_params,
                                        retained_bodies, start_wall_motion_now, stop_wall_motion_now)
from beetdem.experiments.unloading import build_scene as build_unloading_scene
from beetdem.experiments.unloading import unloading_params
from beetdem.materials import BEET

pytestmark = pytest.mark.physics

R_CYL, R_SPHERE = 0.20, 0.03


def _spheres_in_cylinder(speed: float, outward: float, cylinder_height: float = 0.5, motion=None):
    """Spheres on a floor at 3/4 of the cylinder radius, thrown radially outwards at
    ``outward`` [m/s], one more sphere just outside the shell thrown inwards."""
    scene = Scene()
    scene.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), name="floor"))
    cyl = scene.add_wall(CylinderWall(radius=R_CYL, height=cylinder_height, motion=motion or Motion()))
    t = sphere_template(R_SPHERE, BEET.density)
    for k in range(6):
        a = 2 * np.pi * k / 6
        u = np.array([np.cos(a), np.sin(a), 0.0])
        scene.add_body(t, 0.75 * R_CYL * u + (0, 0, R_SPHERE), velocity=outward * u)
    scene.add_body(t, (R_CYL + R_SPHERE + 0.005, 0.0, R_SPHERE + 0.1), velocity=(-outward, 0.0, 0.0))
    return Simulation(scene, threads=1), cyl


def test_elements_thrown_at_the_cylinder_from_inside_stay_inside():
    sim, _ = _spheres_in_cylinder(0.0, 2.0)
    sim.run(0.5)
    q = np.hypot(sim.pos[:6, 0], sim.pos[:6, 1])
    assert np.all(q + R_SPHERE < R_CYL + 0.1 * R_SPHERE)
    # the one outside, thrown inwards, is kept outside
    assert np.hypot(sim.pos[6, 0], sim.pos[6, 1]) - R_SPHERE > R_CYL - 0.1 * R_SPHERE


def test_a_lifted_cylinder_moves_at_its_speed_and_releases_the_elements_below_its_edge():
    speed = 0.5
    sim, cyl = _spheres_in_cylinder(speed, 0.0)
    sim.run(0.2)  # settle on the floor
    t0 = sim.time
    start_wall_motion_now(sim, cyl, (0.0, 0.0, speed), 10.0)
    sim.run(0.4)
    assert sim.wall_geom_cur[cyl, 2] == pytest.approx(speed * (sim.time - t0), rel=1e-9)
    stop_wall_motion_now(sim, cyl)
    z_stop = sim.wall_geom_cur[cyl, 2]
    sim.run(0.3)
    assert sim.wall_geom_cur[cyl, 2] == pytest.approx(z_stop, abs=1e-12)
    # lower edge (0.2 m) is above the spheres (tops at 0.06 m): they push the shell no more,
    # they are still where they settled (a lift must not throw them) and none is "retained"
    assert z_stop > 2 * R_SPHERE
    assert sim.contact_count()[1] <= 7  # floor contacts only
    assert np.allclose(np.hypot(sim.pos[:6, 0], sim.pos[:6, 1]), 0.75 * R_CYL, atol=2e-3)
    assert not retained_bodies(sim, z_stop, R_CYL).any()


def test_a_motion_given_at_build_lifts_the_cylinder_the_same_way():
    sim, cyl = _spheres_in_cylinder(0.0, 0.0, motion=Motion(velocity=(0.0, 0.0, 0.3), start=0.1))
    sim.run(0.1)
    assert sim.wall_geom_cur[cyl, 2] == pytest.approx(0.0, abs=0.3 * 1.01 * sim.dt)
    sim.run(0.5)
    assert sim.wall_geom_cur[cyl, 2] == pytest.approx(0.3 * (sim.time - 0.1), rel=1e-9)


def test_beets_filled_into_the_analytic_cylinder_stay_within_its_radius_while_settling():
    p = repose_params("quick", n_beets=20, cylinder_radius=0.25, seed=4)
    scene, cyl, fill = build_scene(p)
    assert isinstance(scene.walls[cyl], CylinderWall)
    sim = Simulation(scene, dt_fraction=p.dt_fraction, threads=1)
    sim.run(0.6)
    q = np.hypot(sim.elem_pos[:, 0], sim.elem_pos[:, 1]) + sim.elem_radius
    assert q.max() < p.cylinder_radius + 0.2 * sim.elem_radius.min()


def test_the_experiments_default_to_the_analytic_cylinder_and_keep_the_mesh_as_an_option():
    assert ReposeParams().cylinder_wall == "analytic" and unloading_params().cylinder_wall == "analytic"
    assert isinstance(cylinder_wall("analytic", 0.3, 1.0), CylinderWall)
    m = cylinder_wall("mesh", 0.3, 1.0, 12, base_z=0.5)
    assert isinstance(m, MeshWall) and m.vertices[:, 2].min() == 0.5 and len(m.faces) == 24
    scene, _, _ = build_unloading_scene(unloading_params("quick", n_beets=12, container_radius=0.25))
    container = scene.walls[1]
    assert isinstance(container, CylinderWall) and container.base[2] == pytest.approx(0.8)
    with pytest.raises(ValueError, match="cylinder_wall"):
        ReposeParams(cylinder_wall="prism")
    with pytest.raises(ValueError, match="cylinder wall"):
        cylinder_wall("prism", 0.3, 1.0)
