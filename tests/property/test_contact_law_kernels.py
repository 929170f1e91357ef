"""Invariants of the Hertz–Mindlin contact law, checked on the kernels themselves.

``resolve_contact`` (the one compositor of normal, tangential and rolling
sub-models), ``normal_hertz`` and the element-pair kernel ``pair_forces`` are
called directly with random inputs drawn by hypothesis; the same invariants are
checked in whole scenes in ``test_contact_law_scenes.py``.
"""

import math

import numpy as np
import pytest
from hypothesis import Phase, example, given, settings
from hypothesis import strategies as st

from beetdem.engine.contact_law import (N_PAIR_PARAMS, P_BETA, P_ESTAR, P_ETA_R, P_GSTAR, P_MUR,
                                        P_MUS, P_ROLL, damping_ratio_beta, normal_hertz,
                                        elastic_energy, pair_parameter_table,
                                        resolve_contact)
from beetdem.engine.contacts import pair_forces
from beetdem.engine.energy import contact_energies
from beetdem.engine.step import _any_epsd
from beetdem.materials import BEET, BEET_BEET, Interaction
from tests.property.property_scenes import rotation_matrix, unit

pytestmark = pytest.mark.property

FAST = settings(max_examples=25, deadline=None)

finite = dict(allow_nan=False, allow_infinity=False)
unit_vectors = st.tuples(*[st.floats(-1, 1, **finite)] * 3).filter(
    lambda v: 0.1 < math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)).map(unit)


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi), **finite).map(lambda x: 10.0 ** x)


def vectors(max_norm, zero_ok=True):
    """3-vectors of magnitude 0 or log-uniform in [1e-12, max_norm]."""
    mag = log_uniform(1e-12, max_norm)
    if zero_ok:
        mag = st.one_of(st.just(0.0), mag)
    return st.tuples(unit_vectors, mag).map(lambda t: t[0] * t[1])


@st.composite
def pair_rows(draw):
    """One row of the pair-parameter table with random but valid material data."""
    row = np.zeros(N_PAIR_PARAMS)
    row[P_ESTAR] = draw(log_uniform(1e5, 2e11))
    row[P_GSTAR] = draw(log_uniform(1e5, 1e11))
    row[P_BETA] = damping_ratio_beta(draw(st.floats(0.01, 1.0, **finite)))
    row[P_MUS] = draw(st.one_of(st.just(0.0), st.floats(0.0, 2.0, **finite)))
    row[P_MUR] = draw(st.floats(0.0, 0.5, **finite))
    row[P_ROLL] = draw(st.sampled_from([0, 1, 2]))
    row[P_ETA_R] = draw(st.floats(0.0, 1.0, **finite))
    return row


@st.composite
def contact_inputs(draw, max_speed=10.0, max_spin=200.0, max_delta=1e-2, min_delta=1e-9):
    """Every argument of ``resolve_contact`` except params/clip (random, valid)."""
    n = draw(unit_vectors)
    return dict(
        dt=draw(log_uniform(1e-7, 1e-3)), n=n,
        delta=draw(log_uniform(min_delta, max_delta)), rstar=draw(log_uniform(1e-3, 0.1)),
        mstar=draw(log_uniform(1e-3, 10.0)), inertia_r=draw(log_uniform(1e-8, 1e-1)),
        uh=draw(vectors(max_speed)), vp=draw(vectors(max_speed)),
        wh=draw(vectors(max_spin)), wp=draw(vectors(max_spin)),
        hist=draw(vectors(1e-2)), st_old=draw(st.one_of(st.just(0.0), log_uniform(1e2, 1e10))),
        rhist=draw(vectors(1.0)),
        arm_i=draw(log_uniform(1e-3, 0.2)), arm_j=draw(st.one_of(st.just(0.0), log_uniform(1e-3, 0.2))))


def call_resolve(params, clip, c):
    """The tangential history is δt plus the stiffness St_old that stored it (4 floats);
    the pair's spin about n is the relative spin's component here (any value is valid)."""
    hist = np.array([*c["hist"], c.get("st_old", 0.0)], float)
    rhist = np.array(c["rhist"], float)
    spin_n = float(np.dot(c["wh"], c["n"]))
    out = resolve_contact(params, clip, c["dt"], *c["n"], c["delta"], c["rstar"], c["mstar"],
                          c["inertia_r"], *c["uh"], *c["vp"], *c["wh"], *c["wp"], spin_n, hist,
                          rhist, c["arm_i"], c["arm_j"])
    return np.array(out), hist[:3], rhist


# ----------------------------------------------------------------------------- elastic energy
@FAST
@given(params=pair_rows(), clip=st.booleans(), c=contact_inputs())
def test_elastic_energy_computed_on_demand_is_bitwise_the_energy_of_the_contact_law(params, clip, c):
    """The step does not store contact energies; ``elastic_energy`` recomputes one from the
    overlap and the history the law left behind, and must give exactly the law's value."""
    hist = np.array([*c["hist"], c.get("st_old", 0.0)], float)
    out = resolve_contact(params, clip, c["dt"], *c["n"], c["delta"], c["rstar"], c["mstar"],
                          c["inertia_r"], *c["uh"], *c["vp"], *c["wh"], *c["wp"],
                          float(np.dot(c["wh"], c["n"])), hist, np.array(c["rhist"], float),
                          c["arm_i"], c["arm_j"])
    again = elastic_energy(params[P_ESTAR], c["rstar"], c["delta"], *hist)
    assert again == out[8] and again > 0.0


# ----------------------------------------------------------------------------- Coulomb
@FAST
@given(params=pair_rows(), clip=st.booleans(), c=contact_inputs())
def test_tangential_force_never_exceeds_coulomb_limit(params, clip, c):
    """|Ft| ≤ μs |Fn| for any relative velocity, overlap and (even non-tangent) history.

    Fn is the force component along n, Ft the rest; the only slack allowed is
    round-off of the projection (1e-12 of |F|)."""
    out, hist, _ = call_resolve(params, clip, c)
    force = out[0:3]
    n = np.asarray(c["n"])
    fn = force @ n
    ft = np.linalg.norm(force - fn * n)
    assert ft <= params[P_MUS] * abs(fn) + 1e-12 * np.linalg.norm(force)


# ----------------------------------------------------------------------------- normal law
@FAST
@given(deltas=st.lists(log_uniform(1e-10, 2e-2), min_size=2, max_size=12, unique=True),
       rstar=log_uniform(1e-3, 0.1), mstar=log_uniform(1e-3, 10.0), estar=log_uniform(1e5, 2e11),
       e=st.floats(0.01, 1.0, **finite), clip=st.booleans())
def test_elastic_normal_force_grows_monotonically_with_overlap(deltas, rstar, mstar, estar, e, clip):
    """Fn_el = 4/3 E* √R* δ^{3/2} strictly increases with δ (and is the whole normal
    force at zero normal velocity); the normal stiffness Sn = 2E*√(R*δ) too."""
    deltas = np.sort(np.asarray(deltas))
    beta = damping_ratio_beta(e)
    res = np.array([normal_hertz(d, 0.0, rstar, mstar, estar, beta, clip) for d in deltas])
    fn, f_el, sn = res.T
    distinct = np.diff(deltas) > 1e-9 * deltas[1:]   # f ∝ δ^1.5 may tie only for ulp-close δ
    assert np.all(np.diff(f_el) >= 0)
    assert np.all(np.diff(f_el)[distinct] > 0)
    assert np.all(np.diff(sn)[distinct] > 0)
    assert np.all(f_el > 0)
    np.testing.assert_array_equal(fn, f_el)


# ----------------------------------------------------------------------------- no overlap
R_BEET = 0.04
M_BEET = 4.0 / 3.0 * math.pi * R_BEET**3 * BEET.density
TABLE = pair_parameter_table([BEET], {("beet", "beet"): BEET_BEET})
TABLE_EPSD = pair_parameter_table([BEET], {("beet", "beet"): Interaction(0.534, 0.728, 0.08, "epsd")})


class PairKernel:
    """Two one-element bodies handed straight to the element-pair kernel."""

    def __init__(self, radii=(R_BEET, R_BEET), table=TABLE):
        self.radii = np.asarray(radii, float)
        self.mass = 4.0 / 3.0 * math.pi * self.radii**3 * BEET.density
        self.inertia = np.repeat((0.4 * self.mass * self.radii**2)[:, None], 3, axis=1)
        self.table = table
        self.hist = np.zeros((1, 4))      # δt [m] and the stiffness that stored it [N/m]
        self.rhist = np.zeros((1, 3))
        self.force, self.torque, self.cp = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3))
        self.roll, self.delta, self.energy = np.zeros((1, 2)), np.zeros(1), np.zeros(1)

    def __call__(self, pos, vel, omega, dt):
        pos = np.ascontiguousarray(pos, float)
        vel = np.ascontiguousarray(vel, float)
        omega = np.ascontiguousarray(omega, float)
        pair_forces(1, np.array([0]), np.array([1]), pos, self.radii, np.array([0, 1]), pos,
                    vel, vel, omega, omega, self.mass, self.inertia, np.array([0, 0]), self.table,
                    False, dt, bool(_any_epsd(self.table)), self.hist, self.rhist, self.force,
                    self.torque, self.cp, self.roll, self.delta)
        contact_energies(1, np.array([0]), np.array([1]), self.radii, np.array([0, 1]),
                         np.array([0, 0]), np.zeros(0, np.int64), self.table, self.delta,
                         self.hist, np.zeros(2, np.int64), np.zeros((2, 1), np.int64),
                         np.zeros((2, 1)), np.zeros((2, 1, 4)), self.energy, np.zeros((2, 1)))


def _kernel_distance(pos):
    r = pos[0] - pos[1]
    return math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])


@FAST
@given(n=unit_vectors, gap=st.one_of(st.just(0.0), log_uniform(1e-12, 0.05)),
       vel=st.tuples(vectors(10.0), vectors(10.0)), omega=st.tuples(vectors(100.0), vectors(100.0)),
       hist=vectors(1e-3), rhist=vectors(1.0), epsd=st.booleans())
def test_no_force_without_overlap(n, gap, vel, omega, hist, rhist, epsd):
    """Two elements that do not overlap (gap ≥ 0, exactly touching included) exert
    no force, torque, rolling resistance or elastic energy on each other, whatever
    their velocities and whatever history the pair carried; the history is cleared.
    The contact torque and the rolling history exist only for the epsd rolling model:
    without an epsd interaction the kernel leaves them as they are (they stay zero in a
    simulation, which never writes them, and nothing reads them)."""
    k = PairKernel(table=TABLE_EPSD if epsd else TABLE)
    k.hist[0, :3], k.rhist[0] = hist, rhist
    k.hist[0, 3] = 1e5
    torque_before, rhist_before = k.torque.copy(), k.rhist.copy()
    pos = np.array([0.5 * (2 * R_BEET + gap) * n, -0.5 * (2 * R_BEET + gap) * n]) + 0.3
    while _kernel_distance(pos) < 2 * R_BEET:     # undo round-off that would make an overlap
        pos[0] = np.nextafter(pos[0], pos[0] + n)
    k(pos, np.array(vel), np.array(omega), 2e-4)
    for arr in (k.force, k.roll, k.delta, k.energy, k.hist):
        assert np.all(arr == 0.0)
    if epsd:
        assert np.all(k.torque == 0.0) and np.all(k.rhist == 0.0)
    else:
        assert np.array_equal(k.torque, torque_before) and np.array_equal(k.rhist, rhist_before)


# ----------------------------------------------------------------------------- objectivity
def _loaded_then_rotated(n0, load_velocity, delta, axis, total_angle, n_steps, dt=2e-4):
    """Load a sphere–sphere contact tangentially, hold it for one step, then rotate the
    pair rigidly about its centre by ``total_angle`` over ``n_steps`` steps.

    In the rigid rotation (angular velocity Ω) every body point moves with
    v = Ω × (x − c) and both spins are Ω, as the kernel receives them.
    Returns (history before, history after, spring force before, after, rotation)."""
    k = PairKernel()
    centre = np.array([0.1, -0.2, 0.3])
    half = R_BEET - 0.5 * delta
    pos0 = np.array([centre + half * n0, centre - half * n0])
    u = np.asarray(load_velocity)
    for _ in range(10):                                  # tangential loading
        k(pos0, np.array([0.5 * u, -0.5 * u]), np.zeros((2, 3)), dt)
    k(pos0, np.zeros((2, 3)), np.zeros((2, 3)), dt)      # at rest: force = spring only
    h0, f0 = k.hist[0, :3].copy(), k.force[0].copy()
    omega = unit(axis) * total_angle / (n_steps * dt)
    for s in range(1, n_steps + 1):
        rot = rotation_matrix(axis, total_angle * s / n_steps)
        pos = centre + (pos0 - centre) @ rot.T
        k(pos, np.cross(omega, pos - centre), np.array([omega, omega]), dt)
    rot = rotation_matrix(axis, total_angle)
    return h0, k.hist[0, :3].copy(), f0, k.force[0].copy(), rot, np.asarray(n0)


def _tangent(n, a):
    """Unit vector of the tangent plane of n, at angle a from a fixed reference."""
    ref = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = unit(np.cross(n, ref))
    e2 = np.cross(n, e1)
    return math.cos(a) * e1 + math.sin(a) * e2


# Magnitude of the carried spring.  Carrying it (projection, rescaling, rotation about n)
# keeps |δt| to round-off, but the loading rule shortens δt by St_old/St whenever St
# rises (tangential_mindlin, step 2), and under a rigid rotation the recomputed overlap
# still jitters by round-off: coordinates |x| ≤ 0.5 m carry ≤ ~4 eps|x| each, so the
# centre distance and δ err by ≤ 8 eps|x|, and St ∝ √δ rises by ≤ 4 eps|x|/δ in a step.
# Over ≤ 200 steps at δ ≥ 5e-4 m that ratchet shortens δt by ≤ 1.8e-10 of its length
# (observed 1.2e-12 after 61 steps at δ = 5e-4 m) — nine orders below the ~θ error of
# a spring left behind.
MAGNITUDE_TOL = 1e-12 + 200 * 4 * np.finfo(float).eps * 0.5 / 5e-4


def _check_followed(h0, h1, f0, f1, rot, n0, step_angle, total_angle):
    # The spring is carried by projection onto the new tangent plane and rescaling
    # (magnitude exact up to MAGNITUDE_TOL); the projection shortens the component rotated out of the
    # plane by cos(α) per step of angle α, a direction error ≤ α²/4 per step, so
    # ≤ θα/4 after the whole rotation θ: the bound θα/2 has a factor 2 of margin and
    # vanishes as the step is refined.  A spring left behind errs by ~θ.
    bound = 0.5 * total_angle * step_angle
    assert abs(np.linalg.norm(h1) / np.linalg.norm(h0) - 1.0) < MAGNITUDE_TOL
    assert np.linalg.norm(h1 - rot @ h0) <= bound * np.linalg.norm(h0)
    n1 = rot @ n0
    ft0 = f0 - (f0 @ n0) * n0
    ft1 = f1 - (f1 @ n1) * n1
    assert abs(f1 @ n1 - f0 @ n0) <= 1e-12 * abs(f0 @ n0)
    assert np.linalg.norm(ft1 - rot @ ft0) <= bound * np.linalg.norm(ft0) + 1e-12 * np.linalg.norm(f0)


@settings(max_examples=20, deadline=None)
@given(n0=unit_vectors, load_dir=st.floats(0, 2 * math.pi), load=log_uniform(1e-3, 2e-2),
       delta=log_uniform(5e-4, 2e-3), axis_dir=st.floats(0, 2 * math.pi),
       total_angle=st.floats(0.05, 1.5), n_steps=st.integers(10, 200))
def test_tangential_spring_follows_rigid_rotation_about_a_tangent_axis(
        n0, load_dir, load, delta, axis_dir, total_angle, n_steps):
    """Objectivity for a rigid rotation of the pair about any axis in the contact's
    tangent plane (the pair 'rolls over' as a whole): the history vector turns with
    the pair, its magnitude is kept, and so the tangential force turns with it."""
    h0, h1, f0, f1, rot, n0 = _loaded_then_rotated(n0, load * _tangent(n0, load_dir), delta,
                                               _tangent(n0, axis_dir), total_angle, n_steps)
    _check_followed(h0, h1, f0, f1, rot, n0, total_angle / n_steps, total_angle)


@settings(max_examples=10, deadline=None, phases=[Phase.explicit, Phase.generate])
@example(n0=np.array([0.0, 0.0, 1.0]), load_dir=0.3, load=1e-2, delta=1e-3, axis=np.array([0.0, 0.0, 1.0]),
         total_angle=0.5, n_steps=50)
@given(n0=unit_vectors, load_dir=st.floats(0, 2 * math.pi), load=log_uniform(1e-3, 2e-2),
       delta=log_uniform(5e-4, 2e-3), axis=unit_vectors, total_angle=st.floats(0.05, 1.5),
       n_steps=st.integers(10, 200))
def test_tangential_spring_follows_rigid_rotation_of_the_pair(
        n0, load_dir, load, delta, axis, total_angle, n_steps):
    """Objectivity: after a rigid rotation R of the whole loaded pair about any axis,
    the history vector is R·δt0 (magnitude kept) and the tangential force R·Ft0."""
    h0, h1, f0, f1, rot, n0 = _loaded_then_rotated(n0, load * _tangent(n0, load_dir), delta, axis,
                                               total_angle, n_steps)
    _check_followed(h0, h1, f0, f1, rot, n0, total_angle / n_steps, total_angle)


# ----------------------------------------------------------------------------- finiteness
@settings(max_examples=60, deadline=None)
@given(params=pair_rows(), clip=st.booleans(),
       c=contact_inputs(max_speed=1e3, max_spin=1e4, max_delta=5e-2, min_delta=5e-324),
       zero=st.sets(st.sampled_from(["uh", "vp", "wh", "wp", "hist", "rhist", "tangential"])))
def test_contact_law_stays_finite_for_extreme_valid_inputs(params, clip, c, zero):
    """Forces, torques, energy and histories stay finite for tiny to huge overlaps
    (down to the smallest subnormal), velocities and spins, exactly zero tangential
    velocity or spin, and zero or large histories."""
    n = np.asarray(c["n"])
    for key in zero - {"tangential"}:
        c[key] = np.zeros(3)
    if "tangential" in zero:                 # purely normal relative motion
        c["uh"] = (np.asarray(c["uh"]) @ n) * n
        c["vp"] = (np.asarray(c["vp"]) @ n) * n
    out, hist, rhist = call_resolve(params, clip, c)
    assert np.all(np.isfinite(out)) and np.all(np.isfinite(hist)) and np.all(np.isfinite(rhist))
    assert out[8] >= 0.0                      # stored elastic energy
