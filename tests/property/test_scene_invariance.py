"""Whole-scene invariants: rigid motion of the scene, body order, thread count and
repetition, and the energy balance of a bouncing multi-body run.

Every example runs a tiny scene (three clumps of 1, 2 and 4 elements falling onto
a floor and into each other, :func:`property_scenes.clumps_over_floor`) for a few
hundred steps at the default step (0.2 Rayleigh times of the smallest element).
"""

import numba
import numpy as np
import pytest
from hypothesis import Phase, example, given, settings
from hypothesis import strategies as st

from beetdem.engine.simulation import Simulation
from tests.property.property_scenes import (build_scene, clumps_over_floor, interactions, moved,
                                            quat_mul, rotation_matrix, simulate)

pytestmark = pytest.mark.property

finite = dict(allow_nan=False, allow_infinity=False)
seeds = st.lists(st.floats(0.0, 1.0, exclude_max=True, **finite), min_size=21, max_size=21)
axes = st.tuples(*[st.floats(-1, 1, **finite)] * 3).filter(lambda v: sum(x * x for x in v) > 0.01)
GRAVITY = (0.0, 0.0, -9.81)
STEPS = 500          # 0.19 s: every body hits the floor, and usually another body, once or twice

# Round-off tolerance of the two "changes nothing" invariants.  Both runs are the
# same mathematics in a different floating-point order (rotated coordinates, other
# neighbour cells and pair order; or i/j of a pair exchanged), so they differ only by
# round-off (~1e-16 relative) amplified by the collisions; observed ≤ 1e-13 m after
# 500 steps.  1e-10 m is a millionth of a typical overlap (0.1–1 mm): any physical
# asymmetry (a wall normal, gravity or history frame not transformed, an order-
# dependent force) shows at the micrometre level or above.
POS_TOL = 1e-10      # [m]
VEL_TOL = 1e-8       # [m/s] (velocities ~1 m/s, amplified more by stiff contacts)
QUAT_TOL = 1e-9      # [-]


def quat_close(q1, q2):
    """Distance of two unit quaternions modulo sign (q and −q are one rotation)."""
    return np.minimum(np.abs(q1 - q2).max(axis=1), np.abs(q1 + q2).max(axis=1))


# ----------------------------------------------------------------------------- rigid motion
@settings(max_examples=8, deadline=None)
@given(u=seeds, axis=axes, angle=st.floats(0.0, 2 * np.pi, **finite),
       shift=st.tuples(*[st.floats(-2.0, 2.0, **finite)] * 3))
def test_scene_result_is_invariant_under_rigid_rotation_and_translation(u, axis, angle, shift):
    """Rotating and translating everything (bodies, their velocities and spins, the
    floor, gravity) gives final states that map back onto the original run."""
    bodies, walls = clumps_over_floor(u)
    rot = rotation_matrix(axis, angle)
    ref = simulate(bodies, walls, GRAVITY, steps=STEPS)
    b2, w2, g2 = moved(bodies, walls, GRAVITY, rot, shift)
    sim = simulate(b2, w2, g2, steps=STEPS)
    np.testing.assert_allclose((sim.pos - np.asarray(shift)) @ rot, ref.pos, rtol=0, atol=POS_TOL)
    np.testing.assert_allclose(sim.vel @ rot, ref.vel, rtol=0, atol=VEL_TOL)
    q_rot_inv = np.array([np.cos(angle / 2), *(-np.sin(angle / 2) * np.asarray(axis) / np.linalg.norm(axis))])
    back = np.array([quat_mul(q_rot_inv, q) for q in sim.quat])
    assert quat_close(back, ref.quat).max() <= QUAT_TOL


# ----------------------------------------------------------------------------- body order
@settings(max_examples=8, deadline=None)
@given(u=seeds, pair=st.sampled_from([(0, 1), (0, 2), (1, 2)]))
def test_swapping_the_order_of_two_bodies_changes_nothing(u, pair):
    """Listing two bodies in the other order gives the same motion to round-off (not
    bitwise: element–element pairs are stored with i < j, so exchanging the bodies
    exchanges i and j of their pairs — the normal flips, the contact point is
    computed from the other element, and the per-body sums run in another order)."""
    bodies, walls = clumps_over_floor(u)
    order = list(range(len(bodies)))
    order[pair[0]], order[pair[1]] = order[pair[1]], order[pair[0]]
    ref = simulate(bodies, walls, GRAVITY, steps=STEPS)
    sim = simulate([bodies[k] for k in order], walls, GRAVITY, steps=STEPS)
    np.testing.assert_allclose(sim.pos[order], ref.pos, rtol=0, atol=POS_TOL)
    np.testing.assert_allclose(sim.vel[order], ref.vel, rtol=0, atol=VEL_TOL)
    assert quat_close(sim.quat[order], ref.quat).max() <= QUAT_TOL


# ----------------------------------------------------------------------------- determinism
STATE = ("pos", "quat", "vel", "angmom", "omega", "force", "torque")


def _state(sim):
    out = {k: getattr(sim, k).copy() for k in STATE}
    out["pair_hist"] = sim.pair_hist[:sim.n_pairs].copy()
    out["slot_hist"] = sim.slot_hist.copy()
    return out


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
@settings(max_examples=4, deadline=None)
@given(u=seeds)
def test_results_are_bitwise_identical_on_one_and_two_threads(u):
    """threads=1 (the kernels' serial twins, beetdem/_jit.py) and threads=2 (the
    parallel kernels) give bitwise identical states (parallel loops write per-contact
    rows; per-body sums run in a fixed order)."""
    bodies, walls = clumps_over_floor(u)
    one = _state(simulate(bodies, walls, GRAVITY, steps=STEPS, threads=1))
    two = _state(simulate(bodies, walls, GRAVITY, steps=STEPS, threads=2))
    for key in one:
        np.testing.assert_array_equal(two[key], one[key], err_msg=key)


@settings(max_examples=4, deadline=None)
@given(u=seeds)
def test_two_runs_of_one_scene_are_bitwise_identical(u):
    bodies, walls = clumps_over_floor(u)
    first = _state(simulate(bodies, walls, GRAVITY, steps=STEPS))
    second = _state(simulate(bodies, walls, GRAVITY, steps=STEPS))
    for key in first:
        np.testing.assert_array_equal(second[key], first[key], err_msg=key)


# ----------------------------------------------------------------------------- energy
# Integration tolerance of the energy balance: with e < 1, Coulomb friction, no
# rolling resistance and a static floor, the model's exact dynamics only dissipate;
# what may add energy is the integrator.  Velocity Verlet's energy error over a
# contact resolved by ≥ 10 steps is O((dt/t_c)²) of the contact's energy and mostly
# returns when the contact ends; frictionless runs at this step rise by at most
# ~3e-7 of the initial energy.  Bound: 1e-5 of the initial mechanical energy above
# the floor — 30× that, and ~10⁴× below the loss of a single bounce (1 − e² ≥ 10 %).
ENERGY_TOL = 1e-5
ENERGY_STEPS = 1000   # 0.38 s: two to four bounces of each body


def _bouncing_run(u, e, mu, dt_fraction=0.2):
    """The bouncing run over the same simulated time (ENERGY_STEPS steps at 0.2 T_R)."""
    bodies, walls = clumps_over_floor(u)
    inter = interactions(e[0], e[1], mu[0], mu[1], rolling_model="none", mu_r_bb=0.0, mu_r_bs=0.0)
    sim = Simulation(build_scene(bodies, walls, GRAVITY, inter), dt_fraction=dt_fraction)
    scale = sim.kinetic_energy() + float(np.sum(sim.mass * 9.81 * sim.pos[:, 2]))
    total, contact_free, touching = [], [], []
    for _ in range(int(round(ENERGY_STEPS * 0.2 / dt_fraction))):
        sim.advance(1)
        mech = sim.kinetic_energy() + sim.potential_energy()
        total.append(mech + sim.elastic_energy())
        n_contacts = sum(sim.contact_count())
        touching.append(n_contacts > 0)
        if n_contacts == 0:
            contact_free.append((len(total), mech))
    return scale, np.array(total), contact_free, np.array(touching)


def _largest_rise(energy):
    """max over t2 of E(t2) − min_{t1 ≤ t2} E(t1)."""
    return float(np.max(energy - np.minimum.accumulate(energy)))


restitutions = st.tuples(st.floats(0.05, 0.95, **finite), st.floats(0.05, 0.95, **finite))
frictions = st.tuples(st.floats(0.0, 1.2, **finite), st.floats(0.0, 1.2, **finite))


@settings(max_examples=6, deadline=None)
@given(u=seeds, e=restitutions, mu=frictions)
def test_energy_between_contacts_never_increases(u, e, mu):
    """Kinetic plus gravitational energy, read whenever no contact is active (so no
    stored elastic energy to account for), never rises by more than ENERGY_TOL of
    the initial energy, and has fallen after the bounces."""
    scale, _, free, touching = _bouncing_run(u, e, mu)
    steps, energy = np.array([s for s, _ in free]), np.array([m for _, m in free])
    assert len(energy) >= 2 and touching.any()
    assert _largest_rise(energy) <= ENERGY_TOL * scale
    if touching[steps[0]:steps[-1]].any():
        assert energy[-1] < energy[0] - ENERGY_TOL * scale


@settings(max_examples=6, deadline=None, phases=[Phase.explicit, Phase.generate])
@example(u=[0.5] * 21, e=(0.5, 0.5), mu=(0.7, 0.7))
@given(u=seeds, e=restitutions, mu=frictions)
def test_total_energy_never_increases_without_driven_walls(u, e, mu):
    """With e < 1, a static floor and rolling friction off, kinetic + gravitational
    + elastic_energy() never rises by more than ENERGY_TOL of the initial energy at
    any step of a bouncing multi-body run.

    Run at 0.05 T_R, not the default 0.2: the claim is about the contact law, and at
    the default step velocity Verlet's own sampled-energy error of a weakly damped
    (e ≈ 0.94) impact resolved by ~12 steps exceeds ENERGY_TOL even without friction
    (the strict xfail below documents it); a quarter of the step brings that error
    to ~1e-9 of the energy, so what remains is the tangential law's."""
    scale, total, _, _ = _bouncing_run(u, e, mu, dt_fraction=0.05)
    assert _largest_rise(total) <= ENERGY_TOL * scale


# A frictionless counterexample to the ENERGY_TOL premise, found by the test above
# (rounded to 6 digits): beet–steel e = 0.942, a 1.35 m/s wall impact resolved by
# ~12 steps at the default step.  Velocity Verlet's sampled energy error near peak
# compression, ~(ω dt)²/8 of the contact's energy, is not masked by the weak damping.
FAST_BOUNCE_U = [0.993895, 0.524223, 0.488963, 0.284417, 0.580783, 0.151065, 0.649702, 0.289453,
                 0.569773, 0.026478, 0.196465, 0.955318, 0.764247, 0.752468, 0.596304, 0.252232,
                 0.230403, 0.574616, 0.358137, 0.781723, 0.784918]
FAST_BOUNCE_E = (0.08401, 0.942151)


def _frictionless_rise(dt_fraction):
    bodies, walls = clumps_over_floor(FAST_BOUNCE_U)
    inter = interactions(*FAST_BOUNCE_E, 0.0, 0.0, rolling_model="none", mu_r_bb=0.0, mu_r_bs=0.0)
    sim = Simulation(build_scene(bodies, walls, GRAVITY, inter), dt_fraction=dt_fraction)
    scale = sim.kinetic_energy() + float(np.sum(sim.mass * 9.81 * sim.pos[:, 2]))
    total = []
    for _ in range(int(round(ENERGY_STEPS * 0.2 / dt_fraction))):
        sim.advance(1)
        total.append(sim.kinetic_energy() + sim.potential_energy() + sim.elastic_energy())
    return _largest_rise(np.array(total)) / scale


def test_energy_rise_of_a_fast_frictionless_bounce_is_integration_error_that_vanishes_with_the_step():
    """Without friction nothing in the model can add energy; the rise of the counterexample
    is the integrator's: at a quarter of the default step it is below ENERGY_TOL."""
    assert _frictionless_rise(0.05) <= ENERGY_TOL


@pytest.mark.xfail(strict=True, reason=(
    "velocity Verlet at the default step (0.2 T_R): a weakly damped (e = 0.94) 1.35 m/s wall "
    "impact lasts ~12 steps and the sampled KE + PE + elastic energy rises by 2.3e-4 of the "
    "initial energy near peak compression (frictionless, so not the contact law); "
    "test_total_energy_never_increases_without_driven_walls meets such draws in ~2 % of "
    "its examples"))
def test_frictionless_fast_bounce_energy_stays_within_energy_tol_at_the_default_step():
    assert _frictionless_rise(0.2) <= ENERGY_TOL
