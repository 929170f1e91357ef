"""Self-tests of tests/physics/reference_solutions.py: each reference against what must hold
independently of it (closed forms, quadrature, conservation laws, a brute-force per-step
integration, values transcribed from the paper)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp, trapezoid

from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics

# Table 1 of the paper: beet G = 3 MPa, ν = 0.4, ρ = 1100 kg/m³; Q235 G = 77 GPa, ν = 0.3.
G_BEET, NU_BEET, RHO_BEET = 3e6, 0.4, 1100.0
G_STEEL, NU_STEEL = 7.7e10, 0.3
E_BEET_STEEL = rs.effective_youngs_modulus(G_BEET, NU_BEET, G_STEEL, NU_STEEL)
G_BEET_STEEL = rs.effective_shear_modulus(G_BEET, NU_BEET, G_STEEL, NU_STEEL)
R = 0.04
MASS = RHO_BEET * 4.0 / 3.0 * math.pi * R**3
E_VALUES = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]


def _rel(a, b):
    return abs(a - b) / abs(b)


# ----------------------------------------------------------------------------- effective properties
def test_effective_properties_follow_edem_definitions():
    e_beet = 2 * G_BEET * (1 + NU_BEET)
    assert rs.youngs_modulus(G_BEET, NU_BEET) == pytest.approx(8.4e6, rel=1e-12)
    assert rs.effective_youngs_modulus(G_BEET, NU_BEET) == pytest.approx(e_beet / (1 - NU_BEET**2), rel=1e-12)
    assert rs.effective_youngs_modulus(G_BEET, NU_BEET, G_BEET, NU_BEET) == pytest.approx(
        e_beet / (2 * (1 - NU_BEET**2)), rel=1e-12)
    assert rs.effective_shear_modulus(G_BEET, NU_BEET) == pytest.approx(G_BEET / (2 - NU_BEET), rel=1e-12)
    assert rs.effective_radius(0.02, 0.06) == pytest.approx(0.015, rel=1e-12)
    assert rs.effective_radius(0.02) == 0.02
    assert rs.effective_mass(1.0, 3.0) == pytest.approx(0.75, rel=1e-12)
    assert rs.effective_mass(2.0) == 2.0
    assert rs.edem_beta(1.0) == 0.0 and rs.edem_beta(0.5) < 0.0


def test_bad_inputs_are_refused_with_the_value_named():
    with pytest.raises(ValueError, match="-0.1"):
        rs.effective_radius(-0.1)
    with pytest.raises(ValueError, match="1.5"):
        rs.edem_beta(1.5)
    with pytest.raises(ValueError, match="nan"):
        rs.hertz_elastic_impact(E_BEET_STEEL, R, MASS, float("nan"))


# ----------------------------------------------------------------------------- elastic Hertz impact
def test_hertz_duration_coefficient_is_johnsons_2_868():
    integral, _ = quad(lambda x: (1 - x**2.5) ** -0.5, 0, 1, limit=200)
    assert rs.HERTZ_DURATION_INTEGRAL == pytest.approx(integral, rel=1e-9)
    assert rs.HERTZ_DURATION_COEFF == pytest.approx(2.868, abs=5e-4)


@pytest.mark.parametrize("v0", [0.5, 2.97])
def test_elastic_ode_matches_hertz_closed_forms_sphere_plate(v0):
    closed = rs.hertz_elastic_impact(E_BEET_STEEL, R, MASS, v0)
    ode = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, v0, e=1.0)
    assert ode.restitution == pytest.approx(1.0, abs=1e-9)
    assert _rel(ode.duration, closed.duration) < 1e-6
    assert _rel(ode.max_overlap, closed.max_overlap) < 1e-6
    assert _rel(ode.max_force, closed.max_force) < 1e-6


def test_elastic_ode_matches_hertz_closed_forms_sphere_sphere():
    r1, r2 = 0.02, 0.056  # the beet's smallest and largest element (Section 2.1.2)
    m1, m2 = MASS, 3.0 * MASS
    e_star = rs.effective_youngs_modulus(G_BEET, NU_BEET, G_BEET, NU_BEET)
    r_star, m_star = rs.effective_radius(r1, r2), rs.effective_mass(m1, m2)
    closed = rs.hertz_elastic_impact(e_star, r_star, m_star, 1.3)
    ode = rs.damped_hertz_normal_impact(e_star, r_star, m_star, 1.3, e=1.0)
    for got, want in [(ode.duration, closed.duration), (ode.max_overlap, closed.max_overlap),
                      (ode.max_force, closed.max_force)]:
        assert _rel(got, want) < 1e-6


# ----------------------------------------------------------------------------- damped normal impact
@pytest.mark.parametrize("e", E_VALUES)
def test_unclipped_restitution_equals_input_e(e):
    res = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, 2.97, e)
    assert abs(res.restitution - e) < 1e-6
    assert res.min_force < 0.0  # the force turns attractive before the overlap closes


def test_restitution_is_independent_of_impact_speed_and_stiffness():
    slow = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, 0.3, 0.5, clip_attractive=True)
    fast = rs.damped_hertz_normal_impact(1e3 * E_BEET_STEEL, R, 7 * MASS, 5.0, 0.5, clip_attractive=True)
    assert fast.restitution == pytest.approx(slow.restitution, abs=1e-8)


def test_clipping_raises_the_achieved_restitution_markedly_at_small_e():
    gains = []
    for e in E_VALUES:
        res = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, 2.97, e, clip_attractive=True)
        assert res.restitution > e
        assert res.min_force == 0.0
        assert res.force_duration < res.duration
        gains.append(res.restitution - e)
    assert all(a > b for a, b in zip(gains, gains[1:]))  # the gain shrinks as e grows
    assert gains[0] > 0.1 and gains[-1] < 0.01  # e = 0.1: more than doubled; e = 0.9: slight


# ----------------------------------------------------------------------------- oblique impact
def _oblique(theta_deg, e=0.5, mu=0.3, **kw):
    a = math.radians(theta_deg)
    return rs.oblique_impact_on_plane(R, MASS, E_BEET_STEEL, G_BEET_STEEL, 2.0 * math.cos(a),
                                      2.0 * math.sin(a), 0.0, e, mu, **kw)


@pytest.mark.parametrize("coulomb", ["total", "spring"])
def test_oblique_normal_motion_is_the_normal_impact(coulomb):
    res = _oblique(30.0, e=0.5, coulomb=coulomb)
    normal = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, 2.0 * math.cos(math.radians(30)), 0.5)
    assert res.vn_rebound / (2.0 * math.cos(math.radians(30))) == pytest.approx(normal.restitution, abs=1e-9)
    assert res.duration == pytest.approx(normal.duration, rel=1e-8)


@pytest.mark.parametrize("theta", [5.0, 20.0, 45.0, 80.0])
def test_oblique_conserves_angular_momentum_about_the_contact_point(theta):
    res = _oblique(theta)
    u0 = 2.0 * math.sin(math.radians(theta))
    inertia = 0.4 * MASS * R**2
    assert MASS * R * res.u_rebound + inertia * res.omega_rebound == pytest.approx(MASS * R * u0, rel=1e-9)


@pytest.mark.parametrize("e, clip", [(1.0, False), (0.5, True)])
def test_gross_sliding_limit_is_reached_at_large_incident_angle(e, clip):
    res = _oblique(80.0, e=e, clip_attractive=clip)
    e_n = res.vn_rebound / (2.0 * math.cos(math.radians(80)))
    u, w = rs.gross_sliding_rebound(2.0 * math.cos(math.radians(80)), 2.0 * math.sin(math.radians(80)),
                                    0.0, R, 0.3, e_n)
    assert res.u_rebound == pytest.approx(u, rel=1e-8)
    assert res.omega_rebound == pytest.approx(w, rel=1e-8)
    assert res.spin_ratio == pytest.approx(2.5, rel=1e-8)  # ω = 5/2 μ(1+e)vn/r


def test_unclipped_gross_sliding_friction_impulse_is_mu_times_abs_normal_impulse():
    res = _oblique(80.0, e=0.5)
    u0 = 2.0 * math.sin(math.radians(80))
    assert MASS * (u0 - res.u_rebound) == pytest.approx(0.3 * res.abs_normal_impulse, rel=1e-9)
    assert res.abs_normal_impulse > res.normal_impulse  # friction also acts while Fn < 0


def test_elastic_gross_sliding_follows_maws_line_theta2_equals_theta1_minus_4chi():
    chi = 3.5 * (1 - NU_BEET) / (2 - NU_BEET)  # sphere on a (nearly) rigid steel plane
    e_rigid = rs.effective_youngs_modulus(G_BEET, NU_BEET)
    g_rigid = rs.effective_shear_modulus(G_BEET, NU_BEET)
    assert rs.maw_stiffness_ratio(e_rigid, g_rigid) == pytest.approx(2 * (1 - NU_BEET) / (2 - NU_BEET), rel=1e-12)
    for res in rs.oblique_impact_sweep(np.radians([70.0, 80.0, 85.0]), 2.0, radius=R, mass=MASS,
                                       e_star=e_rigid, g_star=g_rigid, e=1.0, mu=0.3):
        assert res.theta1 > 4 * chi
        assert res.theta2 == pytest.approx(res.theta1 - 4 * chi, rel=1e-8)


def _per_step(theta_deg, n_steps, coulomb, e=0.5, mu=0.3):
    """Brute-force per-step Hertz–Mindlin with the history reset, written independently."""
    a = math.radians(theta_deg)
    vn, u, w = 2.0 * math.cos(a), 2.0 * math.sin(a), 0.0
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    inertia = 0.4 * MASS * R**2
    dt = rs.hertz_elastic_impact(E_BEET_STEEL, R, MASS, vn).duration / n_steps
    d = hist = 0.0
    while True:
        d += vn * dt
        if d <= 0.0:
            return u, w
        vc = u - R * w
        hist += vc * dt
        sn, st = 2 * E_BEET_STEEL * math.sqrt(R * d), 8 * G_BEET_STEEL * math.sqrt(R * d)
        fn = 4 / 3 * E_BEET_STEEL * math.sqrt(R) * d**1.5 + 2 * math.sqrt(5 / 6) * beta * math.sqrt(sn * MASS) * -vn
        spring = -st * hist
        ft = spring + 2 * math.sqrt(5 / 6) * beta * math.sqrt(st * MASS) * vc
        compared = ft if coulomb == "total" else spring
        if abs(compared) > mu * abs(fn):
            ft = math.copysign(mu * abs(fn), compared)
            hist = -ft / st
        vn -= fn / MASS * dt
        u += ft / MASS * dt
        w -= R * ft / inertia * dt


@pytest.mark.parametrize("theta, coulomb", [(5.0, "total"), (20.0, "total"), (45.0, "total"),
                                            (20.0, "spring")])
def test_per_step_algorithm_converges_to_the_oblique_ode(theta, coulomb):
    ref = _oblique(theta, coulomb=coulomb)
    errs = []
    for n in (4000, 16000):
        u, w = _per_step(theta, n, coulomb)
        errs.append(max(abs(u - ref.u_rebound) / 2.0, abs(w - ref.omega_rebound) * R / 2.0))
    assert errs[1] < 1e-3
    assert errs[1] < 0.6 * errs[0] or errs[1] < 1e-6  # first-order scheme closing in


# ----------------------------------------------------------------------------- Thornton spring
def _thornton(theta_deg, n=40000, e=0.5, mu=0.3, **kw):
    a = math.radians(theta_deg)
    return rs.oblique_impact_thornton(R, MASS, E_BEET_STEEL, G_BEET_STEEL, 2.0 * math.cos(a),
                                      2.0 * math.sin(a), 0.0, e, mu, steps_per_contact=n, **kw)


@pytest.mark.parametrize("theta", [5.0, 20.0, 45.0])
def test_thornton_per_step_reference_is_settled_at_40000_steps_per_contact(theta):
    """10,000 → 20,000 → 40,000 steps per contact change the rebound by < 1e-4 of the
    friction impulse scale μ(1+e)vn0 (the engine is compared at 1e-2 of it).  The
    change is not cleanly halved per doubling: each slip onset and end is quantised to
    one step, a ~1e-5 jitter."""
    runs = [_thornton(theta, n) for n in (10000, 20000, 40000)]
    scale = 0.3 * 1.5 * 2.0 * math.cos(math.radians(theta))
    for a, b in zip(runs, runs[1:]):
        assert abs(b.u_rebound - a.u_rebound) < 1e-4 * scale
        assert R * abs(b.omega_rebound - a.omega_rebound) < 1e-4 * scale


@pytest.mark.parametrize("theta", [5.0, 45.0])
def test_thornton_reference_normal_motion_is_the_normal_impact(theta):
    a = math.radians(theta)
    res = _thornton(theta)
    normal = rs.damped_hertz_normal_impact(E_BEET_STEEL, R, MASS, 2.0 * math.cos(a), 0.5)
    assert res.vn_rebound / (2.0 * math.cos(a)) == pytest.approx(normal.restitution, rel=1e-4)


@pytest.mark.parametrize("theta", [5.0, 20.0, 80.0])
def test_thornton_reference_conserves_angular_momentum_about_the_contact_point(theta):
    res = _thornton(theta)
    u0 = 2.0 * math.sin(math.radians(theta))
    inertia = 0.4 * MASS * R**2
    assert MASS * R * res.u_rebound + inertia * res.omega_rebound == pytest.approx(MASS * R * u0, rel=1e-9)


def test_thornton_reference_gross_sliding_matches_the_total_form_ode():
    """In gross sliding the spring never holds the force, so both tangential laws give
    the friction impulse μ∫|Fn|dt of the ODE."""
    res, ode = _thornton(80.0), _oblique(80.0)
    assert res.n_slip_phases == 1
    assert res.u_rebound == pytest.approx(ode.u_rebound, rel=1e-4)
    assert res.omega_rebound == pytest.approx(ode.omega_rebound, rel=1e-4)


# ----------------------------------------------------------------------------- closed forms
def test_bounce_heights_reproduce_paper_eq1():
    # Section 2.2.1: H0 = 450 mm gave H1 = 108.84 mm, e = 0.492 (e = sqrt(H1/H0), Eq. 1)
    h1 = rs.bounce_apex_height(0.45 + R, R, 0.492, 1) - R
    assert h1 == pytest.approx(0.10884, rel=2e-3)
    hs = [rs.bounce_apex_height(0.5, R, 0.6, k) for k in range(4)]
    assert hs[0] == 0.5
    assert all((b - R) / (a - R) == pytest.approx(0.36, rel=1e-12) for a, b in zip(hs, hs[1:]))


def test_sliding_sphere_rolls_at_five_sevenths_after_2u0_over_7mug():
    mu, g, u0, w0 = 0.3, 9.81, 1.5, -4.0
    got = rs.sliding_sphere_to_rolling(u0, R, mu, g)
    assert got.velocity == pytest.approx(5 * u0 / 7, rel=1e-12)
    assert got.time == pytest.approx(2 * u0 / (7 * mu * g), rel=1e-12)

    def rhs(t, y):  # u, ω, x under kinetic friction opposing the slip u - rω
        s = math.copysign(1.0, y[0] - R * y[1])
        return [-mu * g * s, mu * g * s / (0.4 * R), y[0]]

    def rolls(t, y):
        return y[0] - R * y[1]
    rolls.terminal = True
    sol = solve_ivp(rhs, (0, 10), [u0, w0, 0.0], events=rolls, rtol=1e-12, atol=1e-14)
    spun = rs.sliding_sphere_to_rolling(u0, R, mu, g, omega0=w0)
    assert spun.time == pytest.approx(sol.t_events[0][0], rel=1e-9)
    assert spun.velocity == pytest.approx(sol.y_events[0][0][0], rel=1e-9)
    assert spun.distance == pytest.approx(sol.y_events[0][0][2], rel=1e-9)


def test_block_on_incline_slides_only_above_arctan_mu():
    mu = 0.757  # beet–steel μs, Section 3.2
    crit = math.atan(mu)
    assert rs.incline_block_acceleration(crit - 1e-6, mu) == 0.0
    assert rs.incline_block_acceleration(crit + 1e-6, mu) > 0.0
    a = math.radians(45)
    assert rs.incline_block_acceleration(a, mu) == pytest.approx(9.81 * (1 - mu) / math.sqrt(2), rel=1e-12)


def test_type_a_rolling_decay_dissipates_the_kinetic_energy_of_a_rolling_sphere():
    # energy balance: (1 + k)/2 m v0² = μr m g s, with s = r ∫ω dt (rolling without slip)
    mu_r, v0 = 0.099, 1.2
    t = np.linspace(0.0, 3.0, 300001)
    omega = rs.rolling_resistance_spin_down(v0 / R, R, mu_r, t)
    assert omega[-1] == 0.0 and np.all(np.diff(omega) <= 0)
    s = R * trapezoid(omega, t)
    assert s == pytest.approx(1.4 * v0**2 / (2 * mu_r * 9.81), rel=1e-6)
    pinned = rs.rolling_resistance_spin_down(10.0, R, mu_r, 0.01, constraint="pinned")
    assert 10.0 - pinned == pytest.approx(5 * mu_r * 9.81 * 0.01 / (2 * R), rel=1e-12)


def test_paper_eq4_gives_the_measured_rolling_friction_0_11():
    # Section 2.2.1: β = 20°, S = 300 mm, L = 656.3 mm → μr = 0.11
    assert rs.rolling_friction_from_distances(0.3, math.radians(20), 0.6563) == pytest.approx(0.11, abs=5e-3)


def test_eq3_lossless_distance_inverts_eq4_and_the_plastic_joint_loses_energy():
    beta, mu_r = math.radians(20), 0.099
    length = rs.incline_to_flat_rolling_distance(0.3, beta, mu_r, mu_s=0.757)
    assert rs.rolling_friction_from_distances(0.3, beta, length) == pytest.approx(mu_r, rel=1e-12)
    plastic = rs.incline_to_flat_rolling_distance(0.3, beta, mu_r, joint="plastic")
    assert plastic / length == pytest.approx(((math.cos(beta) + 0.4) / 1.4) ** 2, rel=1e-12)
    with pytest.raises(ValueError, match="mu_s"):
        rs.incline_to_flat_rolling_distance(0.3, math.radians(60), 0.05, mu_s=0.2)


# ----------------------------------------------------------------------------- free rigid rotation
INERTIA = np.array([0.8, 1.3, 2.1])
OMEGA0 = np.array([3.0, 0.0, 1.5])


def test_type_a_joint_reference_is_the_plastic_joint_less_the_torque_impulse_for_a_point_sphere():
    """As r → 0 (no joint geometry) and with ρ = 1, the type-A joint reference is the plastic
    joint with the rolling speed reduced by μr v sin β/(1 + k)."""
    beta, mu_r, k = math.radians(20.0), 0.099, 0.4
    plastic = rs.incline_to_flat_rolling_distance(0.3, beta, mu_r, joint="plastic")
    shrink = (math.cos(beta) + k - mu_r * math.sin(beta)) / (math.cos(beta) + k)
    got = rs.incline_to_flat_rolling_distance_type_a(0.3, beta, mu_r, 1e-9, 0.5, 1.0)
    assert got == pytest.approx(plastic * shrink**2, rel=1e-7)
    assert rs.incline_to_flat_rolling_distance_type_a(0.3, beta, mu_r, 0.04, 0.5, 1.06) < got


def test_euler_equations_conserve_angular_momentum_and_energy():
    t = np.linspace(0.0, 40.0, 801)
    sol = rs.free_rigid_body_rotation(INERTIA, OMEGA0, t, quat0=(0.9, 0.1, -0.3, 0.3))
    ang = sol.angular_momentum_world
    assert np.max(np.abs(ang - ang[0])) / np.linalg.norm(ang[0]) < 1e-9
    assert np.max(np.abs(sol.kinetic_energy / sol.kinetic_energy[0] - 1)) < 1e-9
    assert np.ptp(sol.omega_body[:, 0]) > 1.0  # the body really tumbles


def test_euler_ode_matches_jacobi_elliptic_solution():
    t = np.linspace(0.0, 40.0, 801)
    sol = rs.free_rigid_body_rotation(INERTIA, OMEGA0, t)
    closed = rs.euler_top_jacobi(INERTIA, OMEGA0, t)
    assert np.max(np.abs(sol.omega_body - closed)) < 1e-8 * np.linalg.norm(OMEGA0)
