"""Invariants of the contact law in whole (tiny) scenes run by :class:`Simulation`.

The per-body force and torque arrays ``sim.force`` / ``sim.torque`` (contact
sums plus gravity m·g) are compared with :meth:`Simulation.contact_report`; each
example builds a scene of one to a few bodies and runs a few hundred steps.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from beetdem.engine.contact_law import P_ESTAR
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from tests.property.property_scenes import (RADIUS, BodySpec, build_scene, clumps_over_floor,
                                            cross_clump, interactions, quat_from_axis_angle,
                                            sphere, unit)

pytestmark = pytest.mark.property

finite = dict(allow_nan=False, allow_infinity=False)
seeds = st.lists(st.floats(0.0, 1.0, exclude_max=True, **finite), min_size=21, max_size=21)
GRAVITY = np.array([0.0, 0.0, -9.81])


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi), **finite).map(lambda x: 10.0 ** x)


def contact_normals(sim, rep):
    """Unit normals (partner → element i) of the reported pair and wall contacts."""
    d = sim.elem_pos[rep["pair_i"]] - sim.elem_pos[rep["pair_j"]]
    n_pair = d / np.linalg.norm(d, axis=1)[:, None]
    n_wall = sim.wall_geom_cur[rep["wall_index"], 3:6]      # plane walls: current normal
    return n_pair, n_wall


def contact_sums(sim, rep):
    """Per-body contact force and torque about the centre of mass rebuilt from the
    report: +f on element i's body, −f on element j's body, both at the contact point."""
    nb = len(sim.mass)
    force, torque = np.zeros((nb, 3)), np.zeros((nb, 3))
    eb = sim.elem_body
    bi, bj, bw = eb[rep["pair_i"]], eb[rep["pair_j"]], eb[rep["wall_element"]]
    f, cp = rep["pair_force"], rep["pair_point"]
    np.add.at(force, bi, f)
    np.add.at(force, bj, -f)
    np.add.at(torque, bi, np.cross(cp - sim.pos[bi], f))
    np.add.at(torque, bj, np.cross(cp - sim.pos[bj], -f))
    np.add.at(force, bw, rep["wall_force"])
    np.add.at(torque, bw, np.cross(rep["wall_point"] - sim.pos[bw], rep["wall_force"]))
    return force, torque


# ----------------------------------------------------------------------------- action = reaction
@settings(max_examples=8, deadline=None)
@given(u=seeds, floor=st.booleans(), model=st.sampled_from(["none", "cdt", "epsd"]),
       mu=st.floats(0.0, 1.2, **finite))
def test_contact_forces_are_equal_and_opposite_and_torques_follow_lever_arms(u, floor, model, mu):
    """Each body's force minus m·g is the sum of its contacts' forces (+f on i, −f on j),
    its torque the sum of (contact point − centre of mass) × force; without walls the
    contact forces sum to zero and so do the torques about a fixed point
    (Σ x_b × F_b + τ_b = 0).  The epsd rolling couples (±M, not in the report) enter
    only the last check.  Slack: round-off, 1e-12 of the summed contact force magnitudes."""
    bodies, walls = clumps_over_floor(u)
    inter = interactions(mu_bb=mu, mu_bs=mu, rolling_model=model)
    sim = Simulation(build_scene(bodies, walls if floor else [], GRAVITY, inter))
    seen_pairs = 0
    for _ in range(250):
        sim.advance(1)
        rep = sim.contact_report()
        if len(rep["pair_i"]) == 0 and len(rep["wall_element"]) == 0:
            continue
        seen_pairs += len(rep["pair_i"])
        contact_force = sim.force - sim.mass[:, None] * GRAVITY
        scale = np.abs(rep["pair_force"]).sum() + np.abs(rep["wall_force"]).sum()
        f_rep, t_rep = contact_sums(sim, rep)
        assert np.abs(contact_force - f_rep).max() <= 1e-12 * scale
        if model != "epsd":
            assert np.abs(sim.torque - t_rep).max() <= 1e-12 * scale * 0.2
        if not floor:
            assert np.abs(contact_force.sum(axis=0)).max() <= 1e-12 * scale
            moment = np.cross(sim.pos, contact_force).sum(axis=0) + sim.torque.sum(axis=0)
            assert np.abs(moment).max() <= 1e-12 * scale * (0.2 + np.abs(sim.pos).max())
    assume(seen_pairs > 0)


# ----------------------------------------------------------------------------- no overlap
@settings(max_examples=10, deadline=None)
@given(gaps=st.lists(st.one_of(st.just(0.0), log_uniform(1e-9, 0.014)), min_size=3, max_size=3),
       direction=st.tuples(*[st.floats(-1, 1, **finite)] * 2).filter(lambda v: abs(v[0]) + abs(v[1]) > 0.1),
       spin=st.floats(-30.0, 30.0, **finite))
def test_no_force_without_overlap_in_a_scene(gaps, direction, spin):
    """Bodies that approach each other and the floor without ever touching (gaps
    from 1 nm to just inside the 15 mm Verlet skin, or exactly touching at rest —
    a zero overlap is no contact) feel no contact force,
    torque or rolling resistance and keep their velocities bit for bit; no gravity."""
    r = RADIUS
    g_floor, g_pair, g_clump = gaps
    steps = 100
    dt = 0.2 * min(Simulation(build_scene([BodySpec(sphere(), (0, 0, 1))], [], (0, 0, 0))).rayleigh_time,
                   Simulation(build_scene([BodySpec(cross_clump(), (0, 0, 1))], [], (0, 0, 0))).rayleigh_time)
    closing = lambda gap: 0.4 * gap / (steps * dt)   # closes at most 40 % of the gap  # noqa: E731
    if g_pair == 0.0:
        d = np.array([1.0, 0.0, 0.0])               # axis-aligned: exactly 2r apart in floats
    else:
        d = unit([direction[0], direction[1], 0.0])
    a = np.array([0.0, 0.0, r + g_floor])
    b = a + (2 * r + g_pair) * d
    c_clump = np.array([-0.3, 0.0, 0.3])
    # the last sphere sits beside the clump's +x element (offset 0.035, radius 0.03)
    elem_x = c_clump[0] + 0.035
    c_sph = c_clump + np.array([0.035 + 0.03 + r + g_clump, 0.0, 0.0])
    while (0.03 + r) - abs(c_sph[0] - elem_x) > 0.0:      # undo a round-off overlap
        c_sph[0] = np.nextafter(c_sph[0], 1.0)
    bodies = [BodySpec(sphere(), tuple(a), velocity=(0, 0, -closing(g_floor))),
              BodySpec(sphere(), tuple(b), velocity=tuple(-closing(g_pair) * d)),
              # a spin about x (the clump's stable principal axis) keeps the +x element in place
              BodySpec(cross_clump(), tuple(c_clump), velocity=(closing(g_clump), 0, 0),
                       angular_velocity=(spin if g_clump else 0.0, 0, 0)),
              BodySpec(sphere(), tuple(c_sph))]
    sim = Simulation(build_scene(bodies, [PlaneWall()], (0.0, 0.0, 0.0)), dt=dt)
    v0 = sim.vel.copy()
    for _ in range(steps):
        sim.advance(1)
        assert np.all(sim.force == 0.0) and np.all(sim.torque == 0.0) and np.all(sim.roll == 0.0)
        assert sim.contact_count() == (0, 0) and sim.elastic_energy() == 0.0
    np.testing.assert_array_equal(sim.vel, v0)
    assert sim.n_pairs > 0        # the gaps were inside the skin: the pairs were candidates


# ----------------------------------------------------------------------------- normal law
@settings(max_examples=8, deadline=None)
@given(deltas=st.lists(log_uniform(1e-7, 4e-3), min_size=2, max_size=8, unique=True))
def test_elastic_normal_force_grows_monotonically_with_overlap_in_a_scene(deltas):
    """At rest (no damping), the normal force of a sphere pressed into the floor, and
    of two spheres pressed together, strictly increases with the overlap."""
    r = RADIUS
    bodies = []
    for k, d in enumerate(deltas):
        bodies.append(BodySpec(sphere(), (0.2 * k, 0.0, r - d)))
        bodies.append(BodySpec(sphere(), (0.3 * k, 1.0, 1.0)))
        bodies.append(BodySpec(sphere(), (0.3 * k + 2 * r - d, 1.0, 1.0)))
    sim = Simulation(build_scene(bodies, [PlaneWall()], GRAVITY))   # forces of t = 0
    rep = sim.contact_report()
    assert len(rep["wall_overlap"]) == len(deltas) and len(rep["pair_overlap"]) == len(deltas)
    n_pair, n_wall = contact_normals(sim, rep)
    for overlap, fn in ((rep["wall_overlap"], np.einsum("ij,ij->i", rep["wall_force"], n_wall)),
                        (rep["pair_overlap"], np.einsum("ij,ij->i", rep["pair_force"], n_pair))):
        order = np.argsort(overlap)
        ov, f = overlap[order], fn[order]
        distinct = np.diff(ov) > 1e-9 * ov[1:]
        assert np.all(f > 0)
        assert np.all(np.diff(f) >= 0) and np.all(np.diff(f)[distinct] > 0)


# ----------------------------------------------------------------------------- Coulomb
@settings(max_examples=8, deadline=None)
@given(u=seeds, mu_bb=st.one_of(st.just(0.0), st.floats(0.0, 1.5, **finite)),
       mu_bs=st.one_of(st.just(0.0), st.floats(0.0, 1.5, **finite)),
       e=st.tuples(st.floats(0.05, 1.0, **finite), st.floats(0.05, 1.0, **finite)),
       model=st.sampled_from(["none", "cdt", "epsd"]), clip=st.booleans())
def test_tangential_force_never_exceeds_coulomb_limit_in_random_scenes(u, mu_bb, mu_bs, e, model, clip):
    """|Ft| ≤ μs |Fn| at every contact and every step of clumps colliding with each
    other and the floor (slack: round-off, 1e-12 of |F|)."""
    bodies, walls = clumps_over_floor(u)
    inter = interactions(e[0], e[1], mu_bb, mu_bs, rolling_model=model)
    sim = Simulation(build_scene(bodies, walls, GRAVITY, inter), clip_normal=clip)
    checked = 0
    for _ in range(300):
        sim.advance(1)
        rep = sim.contact_report()
        n_pair, n_wall = contact_normals(sim, rep)
        for f, n, mu in ((rep["pair_force"], n_pair, mu_bb), (rep["wall_force"], n_wall, mu_bs)):
            fn = np.einsum("ij,ij->i", f, n)
            ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
            assert np.all(ft <= mu * np.abs(fn) + 1e-12 * np.linalg.norm(f, axis=1))
            checked += len(fn)
    assert checked > 0


# ----------------------------------------------------------------------------- finiteness
def max_valid_speed(mstar, rstar, estar, dt, radius, steps_per_contact=6, max_strain=0.5):
    """Largest impact speed the step still resolves, by two criteria:

    * the Hertz contact time t_H = 2.87 (m*² / (R* E*² v))^{1/5} (LIGGGHTS
      ``fix check/timestep/gran``) spans at least ``steps_per_contact`` steps — the
      low end of EDEM's guidance of 6–10 steps per contact;
    * the peak Hertz overlap δ_max = (15 m* v² / (16 E* √R*))^{2/5} stays below
      ``max_strain`` of the smaller element ``radius`` (beyond that the element
      sphere is no longer a contact model of anything).
    """
    v_time = 2.87**5 * mstar**2 / (rstar * estar**2 * (steps_per_contact * dt) ** 5)
    v_overlap = math.sqrt(16.0 * estar * math.sqrt(rstar) * (max_strain * radius) ** 2.5 / (15.0 * mstar))
    return min(v_time, v_overlap)


@settings(max_examples=10, deadline=None)
@example(speed=1.0, spin=1.0, axis=(0.0, 1.0, 0.0))       # fastest resolvable impact and spin
@example(speed=1.0, spin=0.0, axis=(1.0, 0.0, 0.0))
@example(speed=1e-300, spin=1e-300, axis=(0.0, 0.0, 1.0))  # 1e-12 m/s, spin ~1e-298 rad/s
@example(speed=0.0, spin=0.0, axis=(1.0, 1.0, 0.0))        # everything at rest
@given(speed=st.one_of(st.just(0.0), st.floats(0.0, 1.0, **finite)),
       spin=st.one_of(st.just(0.0), st.floats(-1.0, 1.0, **finite)),
       axis=st.tuples(*[st.floats(-1, 1, **finite)] * 3).filter(
           lambda v: sum(x * x for x in v) > 0.01))
def test_state_stays_finite_for_extreme_valid_scenes(speed, spin, axis):
    """Positions, velocities, forces and energies stay finite for impacts from
    1e-12 m/s up to the fastest speed the step resolves (:func:`max_valid_speed`,
    ≈ 10 m/s here), spins up to that speed at the bounding radius, zero velocity and
    spin, and spheres that exactly touch each other and the floor at rest."""
    r = RADIUS
    probe = Simulation(build_scene([BodySpec(sphere(), (0, 0, 1)), BodySpec(cross_clump(), (1, 0, 1))]))
    e_bs = probe.pair_table[probe.material_index["beet"], probe.material_index["steel"], P_ESTAR]
    e_bb = probe.pair_table[probe.material_index["beet"], probe.material_index["beet"], P_ESTAR]
    m_s, m_c, r_c = sphere().mass, cross_clump().mass, 0.03
    v_max = min(max_valid_speed(m_s, r, e_bs, probe.dt, r),                     # sphere–floor
                max_valid_speed(m_c, r_c, e_bs, probe.dt, r_c),                 # clump–floor
                max_valid_speed(0.5 * m_s, 0.5 * r, e_bb, probe.dt, r),         # sphere–sphere
                max_valid_speed(m_s * m_c / (m_s + m_c), r * r_c / (r + r_c), e_bb, probe.dt, r_c))
    assert 3.0 < v_max < 20.0       # above the paper's 450 mm drop (3 m/s)
    v = (1e-12 * (v_max / 1e-12) ** speed) if speed else 0.0   # log-uniform 1e-12 … v_max
    w = spin * v_max / cross_clump().bounding_radius
    ax = unit(axis)
    bodies = [
        BodySpec(sphere(), (0.0, 0.0, r)),                        # exactly on the floor, at rest
        BodySpec(sphere(), (2 * r, 0.0, r)),                      # exactly touching the first
        BodySpec(sphere(), (0.5, 0.0, r + 0.002), velocity=(0.3 * v, 0, -v), angular_velocity=tuple(w * ax)),
        BodySpec(cross_clump(), (-0.5, 0.0, 0.07), quat_from_axis_angle(ax, 1.0),
                 velocity=(0, 0, -v), angular_velocity=tuple(w * ax[::-1])),
        BodySpec(sphere(), (-0.5, 0.0, 0.07 + 0.065 + r + 0.002), velocity=(0, 0, -2 * v)),
    ]
    sim = Simulation(build_scene(bodies, [PlaneWall()], GRAVITY))
    for _ in range(6):
        sim.advance(50)
        for arr in (sim.pos, sim.quat, sim.vel, sim.angmom, sim.omega, sim.force, sim.torque):
            assert np.all(np.isfinite(arr))
        assert math.isfinite(sim.elastic_energy()) and math.isfinite(sim.kinetic_energy())
