"""The per-element wall candidate lists (engine/wall_candidates.py) change nothing.

Random sphere and clump scenes in a box of static walls (a mesh prism, a mesh
floor plate, an analytic plane and a cylinder) plus a moving plane and two moving
mesh plates (one tilting, one sliding; their lists are rebuilt when they may have
moved half the skin): after a few
hundred steps the element–wall kernel is called twice on copies of the same
state — once with the candidate lists built at the last rebuild, once told to
test every wall in full (wc_n = −1) — and must give bitwise identical contacts,
forces and histories.
"""

import copy

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from beetdem.engine import contacts as _c
from beetdem.engine.step import _any_epsd
from beetdem.engine.walls import CylinderWall, MeshWall, Motion, PlaneWall, rectangle
from tests.property.property_scenes import build_scene, cross_clump, sphere

pytestmark = pytest.mark.property


def _prism(n=8, radius=0.22, height=0.6):
    ang = np.arange(n) * 2 * np.pi / n
    ring = np.c_[radius * np.cos(ang), radius * np.sin(ang)]
    verts = np.concatenate([np.c_[ring, np.zeros(n)], np.c_[ring, np.full(n, height)]])
    faces = [f for i in range(n) for f in ([i, (i + 1) % n, n + (i + 1) % n], [i, n + (i + 1) % n, n + i])]
    return MeshWall(vertices=verts, faces=np.array(faces), name="prism")


def _scene(seed):
    from beetdem.engine.simulation import Simulation
    rng = np.random.default_rng(seed)
    sc = build_scene([], [], (0.0, 0.0, -9.81))
    for k in range(12):
        tpl = sphere(rng.uniform(0.02, 0.04)) if k % 3 else cross_clump()
        sc.add_body(tpl, (rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.045 + 0.08 * k),
                    velocity=tuple(rng.normal(scale=0.3, size=3)))
    sc.add_wall(_prism())
    sc.add_wall(rectangle((0, 0, 0.0), (0, 0, 1), (1, 0, 0), 0.6, 0.6))
    sc.add_wall(PlaneWall(point=(0, 0, -0.001)))
    sc.add_wall(CylinderWall(base=(0, 0, 0), axis=(0, 0, 1), radius=0.18, height=0.3))
    sc.add_wall(PlaneWall(point=(0.19, 0, 0), normal=(-1, 0, 0),
                          motion=Motion(velocity=(-0.05, 0, 0), start=0.0, stop=10.0)))
    sc.add_wall(rectangle((0, 0.17, 0.15), (0, -1, 0), (1, 0, 0), 0.4, 0.3,   # a tilting mesh plate
                          motion=Motion(angular_velocity=(0.8, 0, 0), pivot=(0, 0.17, 0.0),
                                        start=0.05, stop=10.0)))
    sc.add_wall(rectangle((-0.17, 0, 0.15), (1, 0, 0), (0, 1, 0), 0.4, 0.3,   # a sliding one
                          motion=Motion(velocity=(0.04, 0, 0.02), start=0.1, stop=10.0)))
    return Simulation(sc, threads=1)


def _wall_call(sim, S):
    B, E, P, W, _ = sim._tuples()
    (pos, quat, vel, angmom, force, torque, roll, mass, inertia, body_mat, body_elem_start,
     vel_pred, w_half, w_pred, omega, omega_dir) = B
    elem_body, elem_offset, elem_radius, elem_pos, elem_pos_build = E
    (kind, wmat, geom_ref, motion, tri_start, tri_ref, tri_vert, tri_edge, tri_key, edge_tris,
     edge_verts, edge_key, vert_key, vert_tri_start, vert_tris, geom_cur, kin, tri_cur) = W
    _c.wall_forces(elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half, w_pred, mass,
                   inertia, body_mat, sim.pair_table, sim.clip_normal, sim.dt,
                   bool(_any_epsd(sim.pair_table)), kind, wmat, geom_cur,
                   kin, tri_start, tri_cur, tri_vert, tri_edge, tri_key, edge_tris, edge_verts,
                   edge_key, vert_key, vert_tri_start, vert_tris, *S[:18])
    return S


def _listed_and_full(seed, steps):
    sim = _scene(seed)
    sim.advance(steps)
    S = sim._tuples()[4]
    listed = _wall_call(sim, copy.deepcopy(S))
    full = list(copy.deepcopy(S))
    full[15][:] = -1                                  # wc_n: test every wall in full
    return sim, listed, _wall_call(sim, full)


@settings(max_examples=5, deadline=None)
@example(seed=0, steps=2000)
@given(seed=st.integers(0, 2**31), steps=st.integers(800, 2000))
def test_wall_candidate_lists_give_the_contacts_of_testing_every_wall(seed, steps):
    sim, listed, full = _listed_and_full(seed, steps)
    for a, b in zip(listed[:10], full[:10]):         # slot_n … slot_delta
        np.testing.assert_array_equal(a, b)
    assert (sim._wc_n >= 0).all()                    # no element overflowed its list
    # a draw caught with every body airborne (seed 0 at step 893: none touches a wall)
    # compares nothing; hypothesis draws another instead
    assume(np.asarray(full[0]).sum() > 0)


def test_the_wall_candidate_scene_has_wall_contacts_to_compare():
    """The explicit example above is not vacuous: 6 element–wall contacts at step 2000."""
    _, listed, full = _listed_and_full(0, 2000)
    assert np.asarray(full[0]).sum() > 0 and np.asarray(listed[0]).sum() == np.asarray(full[0]).sum()


def _rescheduled_press(seed):
    """Spheres resting on a floor; a plane above them, static as built, is then set to
    press down on them with Simulation.set_wall_motion (the path of the lifted cylinder
    and the unloading door, whose motions are scheduled during the run)."""
    from beetdem.engine.simulation import Simulation
    rng = np.random.default_rng(seed)
    sc = build_scene([], [], (0.0, 0.0, -9.81))
    for k in range(6):
        sc.add_body(sphere(rng.uniform(0.02, 0.04)), (0.1 * k - 0.25, rng.uniform(-0.05, 0.05), 0.045))
    sc.add_wall(PlaneWall(point=(0, 0, 0.0)))
    press = sc.add_wall(PlaneWall(point=(0, 0, 0.12), normal=(0, 0, -1)))
    return Simulation(sc, threads=1), press


@settings(max_examples=3, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_a_wall_set_moving_during_the_run_keeps_complete_lists(seed):
    sim, press = _rescheduled_press(seed)
    sim.advance(200)
    sim.set_wall_motion(press, velocity=(0.0, 0.0, -0.4), start=sim.time, stop=sim.time + 1.0)
    sim.advance(800)                                 # 0.2 s: the plane has reached the spheres
    S = sim._tuples()[4]
    listed = _wall_call(sim, copy.deepcopy(S))
    full = list(copy.deepcopy(S))
    full[15][:] = -1
    full = _wall_call(sim, full)
    for a, b in zip(listed[:10], full[:10]):         # slot_n … slot_delta (not the scratch rows)
        np.testing.assert_array_equal(a, b)
    assert (sim.slot_wall[sim.slot_n > 0] == press).any(), "the press must touch a sphere"


def test_wall_speed_bounds_list_translating_walls_and_test_rotating_ones_whole():
    from beetdem.engine.wall_arrays import pack_walls
    from beetdem.engine.wall_candidates import wall_speed_bounds
    walls = [PlaneWall(), PlaneWall(motion=Motion(velocity=(0.3, 0.4, 0.0))),
             PlaneWall(motion=Motion(angular_velocity=(0.0, 0.1, 0.0))),
             CylinderWall(base=(0, 0, 0), axis=(0, 0, 1), radius=0.2, height=0.3,
                          motion=Motion(velocity=(0.0, 0.0, 0.05))),
             rectangle((0, 0, 0), (0, 0, 1), (1, 0, 0), 0.6, 0.6,
                       motion=Motion(angular_velocity=(0.0, 2.0, 0.0), pivot=(0.3, 0.0, 0.0)))]
    w = pack_walls(walls, {"steel": 0})
    bounds = wall_speed_bounds(w.kind, w.motion, w.tri_start, w.tri_ref)
    np.testing.assert_allclose(bounds[:2], [0.0, 0.5])
    assert bounds[2] == np.inf
    assert bounds[3] == pytest.approx(0.05)
    assert bounds[4] == pytest.approx(2.0 * np.hypot(0.6, 0.3))   # the far corner from the pivot


def test_set_wall_motion_refuses_bad_input():
    sim, press = _rescheduled_press(0)
    with pytest.raises(ValueError, match="wall must lie in 0..1, got 5"):
        sim.set_wall_motion(5, velocity=(0, 0, 1))
    with pytest.raises(ValueError, match="must not precede start"):
        sim.set_wall_motion(press, start=2.0, stop=1.0)
    with pytest.raises(ValueError, match="velocity must be finite"):
        sim.set_wall_motion(press, velocity=(0, float("nan"), 0))
