"""Mesh walls and moving walls in the engine.

A flat triangle mesh must act exactly like the infinite plane it lies in: an element on a
shared edge or vertex gets one contact, not one per triangle (the issue's incline-to-floor
joint depends on it), while an element in a concave crease touching two faces gets two.
A moving wall's contact uses its own surface velocity v + Ω × (x − pivot); references are
Galilean invariance (a sphere dropped on a belt ends rolling at 2V/7, from the 5u0/7 slip-to-roll
result in the belt's frame) and co-motion of a block that sticks to a slowly moving plate.
"""

import math

import numpy as np
import pytest

from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import MeshWall, Motion, PlaneWall, rectangle
from tests.physics import engine_scenes as es
from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics

R = es.RADIUS


def _grid_plate(half=0.3, n=2):
    """A flat square plate z = 0 of side 2·half split into n×n squares, two triangles each
    (diagonals alternate), so it has interior shared edges and vertices."""
    xs = np.linspace(-half, half, n + 1)
    verts = np.array([[x, y, 0.0] for y in xs for x in xs])
    faces = []
    for j in range(n):
        for i in range(n):
            a, b, c, d = j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i
            faces += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    return MeshWall(vertices=verts, faces=np.array(faces), name="grid plate")


def _resting_on(wall, xy, velocity=(0, 0, 0), spin=(0, 0, 0), **inter):
    tpl = es.sphere()
    sc = es.scene(**inter)
    sc.add_body(tpl, (xy[0], xy[1], R - es.equilibrium_overlap(tpl.mass * 9.81)),
                velocity=velocity, angular_velocity=spin)
    sc.add_wall(wall)
    return Simulation(sc)


@pytest.mark.parametrize("where, xy", [("shared diagonal edge", (0.05, 0.05)),
                                       ("shared straight edge", (0.0, 0.1)),
                                       ("shared vertex of six triangles", (0.0, 0.0))])
def test_sphere_resting_on_a_shared_mesh_feature_gets_one_contact_with_the_plane_force(where, xy):
    mesh, plane = _resting_on(_grid_plate(), xy), _resting_on(PlaneWall(), xy)
    for _ in range(3):
        m, p = mesh.contact_report(), plane.contact_report()
        assert len(m["wall_element"]) == 1, where
        assert np.allclose(m["wall_force"], p["wall_force"], rtol=0, atol=1e-12 * np.abs(p["wall_force"]).max())
        mesh.advance(200)
        plane.advance(200)
    assert np.allclose(mesh.pos, plane.pos, rtol=0, atol=1e-12)


@pytest.mark.parametrize("start, velocity", [((-0.2, -0.05), (1.0, 1 / 6)),   # diagonal, two straight edges
                                             ((-0.2, -0.1), (1.0, 0.5))])   # through the centre vertex
def test_sphere_rolling_over_shared_edges_and_vertices_gets_one_contact_and_the_plane_force(start, velocity):
    """Type-A rolling friction on (so the tangential spring is loaded while rolling): at every
    step the sphere rolling across the grid plate's shared edges and vertex has one contact
    and the force it would get from the infinite plane."""
    kw = dict(velocity=(*velocity, 0), spin=(-velocity[1] / R, velocity[0] / R, 0), restitution=0.508,
              mu_s=0.757, mu_r=0.099, model="cdt")
    mesh, plane = _resting_on(_grid_plate(), start, **kw), _resting_on(PlaneWall(), start, **kw)
    for _ in range(500):
        mesh.advance(2)
        plane.advance(2)
        m, p = mesh.contact_report(), plane.contact_report()
        assert len(m["wall_element"]) == 1
        assert np.allclose(m["wall_force"], p["wall_force"], rtol=0, atol=1e-9 * np.abs(p["wall_force"]).max())
    assert mesh.pos[0, 0] > 0.1  # it crossed the plate's centre lines
    assert np.allclose(mesh.pos, plane.pos, rtol=0, atol=1e-9)


def test_element_in_a_concave_crease_touching_both_faces_gets_two_contacts():
    """A floor and an upright wall meeting at x = 0 (a 90° crease); a sphere pressed into it
    touches both faces: two contacts, each the Hertz force of its own overlap."""
    verts = np.array([[0, -0.2, 0], [0.4, -0.2, 0], [0.4, 0.2, 0], [0, 0.2, 0],
                      [0, -0.2, 0.4], [0, 0.2, 0.4]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]])
    overlap_floor, overlap_wall = 2e-4, 1e-4
    sc = es.scene(gravity=(0, 0, 0))
    sc.add_body(es.sphere(), (R - overlap_wall, 0.0, R - overlap_floor))
    sc.add_wall(MeshWall(vertices=verts, faces=faces, name="crease"))
    rep = Simulation(sc).contact_report()
    assert len(rep["wall_element"]) == 2
    k_n = 4.0 / 3.0 * es.E_BEET_STEEL * math.sqrt(R)
    forces = sorted(map(tuple, rep["wall_force"]))
    assert np.allclose(forces[0], (0.0, 0.0, k_n * overlap_floor**1.5), rtol=1e-9, atol=1e-9)
    assert np.allclose(forces[1], (k_n * overlap_wall**1.5, 0.0, 0.0), rtol=1e-9, atol=1e-9)


def test_sphere_dropped_on_a_moving_belt_ends_rolling_at_two_sevenths_of_the_belt_speed():
    """An infinite plane translating along x at V: in its frame the sphere starts sliding at
    −V without spin and rolls at −5V/7, so in the lab it ends at 2V/7, ω = −5V/(7r)."""
    belt, mu = 0.6, 0.3
    sim = _resting_on(PlaneWall(motion=Motion(velocity=(belt, 0, 0))), (0, 0), restitution=0.5, mu_s=mu)
    ref = rs.sliding_sphere_to_rolling(belt, R, mu)  # speeds relative to the belt, sign flipped
    sim.run(3 * ref.time)
    assert sim.vel[0, 0] == pytest.approx(belt - ref.velocity, rel=2e-3)  # 2V/7
    assert sim.omega[0, 1] == pytest.approx(-ref.angular_velocity, rel=2e-3)  # -5V/(7r)


def _block_on_moving_plate(motion, center):
    tpl = es.square_block()
    sc = es.scene(restitution=0.5, mu_s=0.757)
    overlap = es.equilibrium_overlap(tpl.mass * 9.81 / 4)
    sc.add_body(tpl, (center[0], center[1], R - overlap))
    sc.add_wall(rectangle((0, 0, 0), (0, 0, 1), (1, 0, 0), 0.8, 0.8, motion=motion))
    return Simulation(sc)


def test_block_on_a_turntable_plate_turns_with_its_surface_velocity():
    """A plate spinning at Ω = 1 rad/s about the vertical axis through its centre; a block at
    0.15 m from the axis is dragged up to the surface velocity and then turns with it
    (centripetal Ω²ρ ≪ μs g), ω = Ω."""
    omega = 1.0
    sim = _block_on_moving_plate(Motion(angular_velocity=(0, 0, omega)), (0.15, 0.0))
    sim.run(1.0)
    surface = np.cross([0, 0, omega], sim.pos[0] - [0, 0, sim.pos[0, 2]])
    assert np.linalg.norm(sim.vel[0] - surface) < 0.01 * np.linalg.norm(surface)
    assert sim.omega[0] == pytest.approx([0, 0, omega], abs=0.01 * omega)
    assert np.hypot(*sim.pos[0, :2]) == pytest.approx(0.15, rel=0.01)


def test_block_on_a_slowly_tilting_plate_moves_with_the_plate():
    """The tilting plate of the paper's sliding test: rotation at 0.05 rad/s about the y axis
    through the plate centre; a block at x = 0.2 m sticks and moves with Ω × (x − pivot)."""
    omega = 0.05
    sim = _block_on_moving_plate(Motion(angular_velocity=(0, omega, 0)), (0.2, 0.0))
    sim.run(0.6)
    surface = np.cross([0, omega, 0], sim.pos[0])
    assert np.linalg.norm(sim.vel[0] - surface) < 0.02 * np.linalg.norm(surface)
    # still on the (rotated) plate: centre height above the plate plane unchanged
    normal = np.array([math.sin(omega * sim.time), 0.0, math.cos(omega * sim.time)])
    assert sim.pos[0] @ normal == pytest.approx(R, rel=0.01)
