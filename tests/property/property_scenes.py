"""Tiny scenes and rigid-motion helpers shared by the property tests (tests/property).

Scenes are described as plain data (:class:`BodySpec` list, wall list, gravity) so
that a test can build the same scene twice: rigidly moved, with bodies reordered,
or on another thread count.  All units SI; beet and steel are the paper's Table 1
materials (``beetdem.materials``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from beetdem.bodies import BodyTemplate, sphere_template
from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from beetdem.materials import BEET, BEET_BEET, BEET_STEEL, Interaction

RADIUS = 0.04
"""Element radius of the tiny scenes [m] (a mid-sized beet element)."""


# ---------------------------------------------------------------------------- templates
def sphere(radius: float = RADIUS) -> BodyTemplate:
    """A one-element beet body."""
    return sphere_template(radius, BEET.density)


def _element_mass(radius: float) -> float:
    return 4.0 / 3.0 * math.pi * radius**3 * BEET.density


def cross_clump(a: float = 0.035, b: float = 0.025, radius: float = 0.03) -> BodyTemplate:
    """Four equal spheres at (±a, 0, 0) and (0, ±b, 0): an asymmetric clump whose body
    frame is its principal frame (mirror symmetric about all three axes).

    Mass and inertia are those of four separate solid spheres (overlaps counted
    twice): any positive values make a valid rigid body for these tests.
    """
    m = _element_mass(radius)
    i0 = 0.4 * m * radius**2
    offsets = np.array([[a, 0, 0], [-a, 0, 0], [0, b, 0], [0, -b, 0]], float)
    inertia = np.array([4 * i0 + 2 * m * b * b, 4 * i0 + 2 * m * a * a,
                        4 * i0 + 2 * m * (a * a + b * b)])
    return BodyTemplate(offsets=offsets, radii=np.full(4, radius), mass=4 * m, inertia=inertia,
                        material="beet", name="cross clump")


def dumbbell(a: float = 0.03, radius: float = 0.035) -> BodyTemplate:
    """Two equal spheres at (±a, 0, 0) (mass and inertia as two separate spheres)."""
    m = _element_mass(radius)
    i0 = 0.4 * m * radius**2
    inertia = np.array([2 * i0, 2 * i0 + 2 * m * a * a, 2 * i0 + 2 * m * a * a])
    return BodyTemplate(offsets=np.array([[a, 0, 0], [-a, 0, 0]], float), radii=np.full(2, radius),
                        mass=2 * m, inertia=inertia, material="beet", name="dumbbell")


# ---------------------------------------------------------------------------- rotations
def rotation_matrix(axis, angle: float) -> np.ndarray:
    """Rodrigues rotation matrix about ``axis`` (any non-zero 3-vector) by ``angle`` [rad]."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def quat_from_axis_angle(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * a])


def quat_mul(p, q) -> np.ndarray:
    """Hamilton product p ⊗ q of (w, x, y, z) quaternions."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array([pw * qw - px * qx - py * qy - pz * qz,
                     pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx,
                     pw * qz + px * qy - py * qx + pz * qw])


def quat_to_matrix(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


# ---------------------------------------------------------------------------- scenes
@dataclass(frozen=True)
class BodySpec:
    template: BodyTemplate
    position: tuple
    orientation: tuple = (1.0, 0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    angular_velocity: tuple = (0.0, 0.0, 0.0)


def interactions(restitution_bb: float = BEET_BEET.restitution,
                 restitution_bs: float = BEET_STEEL.restitution,
                 mu_bb: float = BEET_BEET.static_friction, mu_bs: float = BEET_STEEL.static_friction,
                 rolling_model: str = "cdt", mu_r_bb: float = BEET_BEET.rolling_friction,
                 mu_r_bs: float = BEET_STEEL.rolling_friction) -> dict:
    """Beet–beet and beet–steel interactions (defaults: the paper's calibrated sets)."""
    return {("beet", "beet"): Interaction(restitution_bb, mu_bb, mu_r_bb, rolling_model),
            ("beet", "steel"): Interaction(restitution_bs, mu_bs, mu_r_bs, rolling_model)}


def build_scene(bodies, walls=(), gravity=(0.0, 0.0, -9.81), inter=None) -> Scene:
    scene = Scene(gravity=tuple(float(g) for g in gravity))
    if inter is not None:
        scene.interactions = dict(inter)
    for b in bodies:
        scene.add_body(b.template, b.position, b.orientation, b.velocity, b.angular_velocity)
    for w in walls:
        scene.add_wall(w)
    return scene


def moved(bodies, walls, gravity, rot: np.ndarray, shift) -> tuple[list, list, np.ndarray]:
    """The same scene after the rigid motion x → rot·x + shift (bodies, plane walls, gravity)."""
    shift = np.asarray(shift, float)
    q_rot = matrix_to_quat(rot)
    new_bodies = [replace(b, position=tuple(rot @ np.asarray(b.position) + shift),
                          orientation=tuple(quat_mul(q_rot, b.orientation)),
                          velocity=tuple(rot @ np.asarray(b.velocity)),
                          angular_velocity=tuple(rot @ np.asarray(b.angular_velocity)))
                  for b in bodies]
    new_walls = []
    for w in walls:
        if not isinstance(w, PlaneWall):
            raise TypeError("moved() supports plane walls only")
        new_walls.append(replace(w, point=tuple(rot @ np.asarray(w.point) + shift),
                                 normal=tuple(rot @ np.asarray(w.normal))))
    return new_bodies, new_walls, rot @ np.asarray(gravity, float)


def matrix_to_quat(rot: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (Shepperd's method)."""
    m = np.asarray(rot, float)
    tr = np.trace(m)
    cand = [tr, m[0, 0], m[1, 1], m[2, 2]]
    k = int(np.argmax(cand))
    if k == 0:
        w = 0.5 * math.sqrt(1 + tr)
        q = [w, (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w)]
    elif k == 1:
        x = 0.5 * math.sqrt(1 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / (4 * x), x, (m[0, 1] + m[1, 0]) / (4 * x), (m[0, 2] + m[2, 0]) / (4 * x)]
    elif k == 2:
        y = 0.5 * math.sqrt(1 - m[0, 0] + m[1, 1] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / (4 * y), (m[0, 1] + m[1, 0]) / (4 * y), y, (m[1, 2] + m[2, 1]) / (4 * y)]
    else:
        z = 0.5 * math.sqrt(1 - m[0, 0] - m[1, 1] + m[2, 2])
        q = [(m[1, 0] - m[0, 1]) / (4 * z), (m[0, 2] + m[2, 0]) / (4 * z), (m[1, 2] + m[2, 1]) / (4 * z), z]
    q = np.array(q)
    return q / np.linalg.norm(q)


def clumps_over_floor(seed_values, templates=None) -> tuple[list, list]:
    """Three clumps just above a floor plane z = 0, falling and moving towards each
    other so that they hit the floor and, usually, each other within ~0.2 s.

    ``seed_values``: 3 × 7 numbers in [0, 1) (from hypothesis) setting each body's
    orientation (axis, angle), its sideways velocity and its spin.
    """
    templates = templates or [cross_clump(), dumbbell(), sphere()]
    u = np.asarray(seed_values, float).reshape(len(templates), 7)
    centres = [(-0.075, 0.0, 0.09), (0.075, 0.01, 0.11), (0.0, 0.085, 0.10)]
    bodies = []
    for k, tpl in enumerate(templates):
        axis = unit(u[k, 0:3] - 0.5 + np.array([1e-3, 0, 0]))
        angle = 2 * math.pi * u[k, 3]
        towards = -np.asarray(centres[k][:2]) / np.linalg.norm(centres[k][:2])
        vel = np.array([*(0.4 + 0.6 * u[k, 4]) * towards, -0.5 - 0.5 * u[k, 5]])
        omega = (u[k, 6] - 0.5) * 20.0 * axis[::-1]
        bodies.append(BodySpec(tpl, centres[k], tuple(quat_from_axis_angle(axis, angle)),
                               tuple(vel), tuple(omega)))
    return bodies, [PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0))]


def simulate(bodies, walls, gravity=(0.0, 0.0, -9.81), inter=None, steps: int = 400,
             **sim_kw) -> Simulation:
    """Build, run ``steps`` steps and return the simulation."""
    sim = Simulation(build_scene(bodies, walls, gravity, inter), **sim_kw)
    sim.advance(steps)
    return sim
