"""Oblique impacts of a sphere on a rigid plate: the engine against the stick/slip ODE.

Reference: tests/physics/reference_solutions.py ``oblique_impact_thornton`` (a fine-step
scalar integration, 40,000 steps per contact, of the engine's tangential law: Coulomb cap on
spring + dashpot, the spring reset to carry the capped force but never lengthened, and the
Di Renzo & Di Maio / Thornton et al. (2011) loading rule — the spring force is kept, not the
displacement, while the overlap grows), and the rigid-body gross-sliding closed form.  (The
hybrid DOP853 ODE ``oblique_impact_on_plane`` integrates the plain total form Ft = −St(δn)δt,
which the engine no longer uses.)  The three
sweeps are the layouts of Chung & Ooi (2011, Granular Matter 13:643) sphere–plane tests
4–6: constant resultant speed at varying incidence, constant normal speed with varying
tangential speed, and constant normal speed with varying spin.  Results are compared in
Maw's normalised variables θ = (κ/μ) vc/vn (κ = 4G*/E*) and by the rebound velocities in
units of the friction impulse scale μ(1 + e)vn0.  Gravity is off.

The reference takes the lever arm of the friction force as r; the engine's contact point
lies at r − δ/2 from the centre, an O(δ/r) difference (≈1 % of the spin with Table 1's
G = 3 MPa).  The sweeps therefore use a beet 100× stiffer (δ/r six times smaller) so that
what is compared is the tangential law and its integration; the gross-sliding friction
impulse, which does not depend on the arm, is checked with Table 1's beet.
"""

import math

import numpy as np
import pytest

from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from beetdem.materials import BEET, STEEL, Material
from tests.physics import engine_scenes as es
from tests.physics import reference_solutions as rs

pytestmark = pytest.mark.physics

E_REST, MU = 0.508, 0.3
"""The paper's beet–steel restitution (Section 3.1); μ = 0.3 puts the stick/slip transition
mid-range (gross sliding beyond θ1 = 4χ ≈ 3.3)."""
STIFF_BEET = Material("beet", 100 * BEET.shear_modulus, BEET.poisson_ratio, BEET.density)
STEPS_PER_CONTACT = 2000


def _impact(vn0, ut0, omega0, material=STIFF_BEET, clip=False):
    """Engine rebound (vn, u, ω) and the matching ODE reference."""
    e_star = rs.effective_youngs_modulus(material.shear_modulus, material.poisson_ratio,
                                         STEEL.shear_modulus, STEEL.poisson_ratio)
    g_star = rs.effective_shear_modulus(material.shear_modulus, material.poisson_ratio,
                                        STEEL.shear_modulus, STEEL.poisson_ratio)
    tpl, r = es.sphere(), es.RADIUS
    t_c = rs.hertz_elastic_impact(e_star, r, tpl.mass, vn0).duration
    dt = t_c / STEPS_PER_CONTACT
    sc = es.scene(gravity=(0, 0, 0), restitution=E_REST, mu_s=MU)
    sc.materials = {"beet": material, "steel": STEEL}
    sc.add_body(tpl, (0, 0, r + 0.5 * dt * vn0), velocity=(ut0, 0, -vn0),
                angular_velocity=(0, omega0, 0))
    sc.add_wall(PlaneWall())
    sim = Simulation(sc, dt=dt, clip_normal=clip)
    sim.run(3 * t_c)
    assert es.wall_contact_totals(sim)[0] == 0
    ref = rs.oblique_impact_thornton(r, tpl.mass, e_star, g_star, vn0, ut0, omega0, E_REST, MU,
                                     clip_attractive=clip)
    return (sim.vel[0, 2], sim.vel[0, 0], sim.omega[0, 1]), ref, rs.maw_stiffness_ratio(e_star, g_star)


def _assert_follows_reference(vn0, ut0, omega0):
    (vn, u, w), ref, kappa = _impact(vn0, ut0, omega0)
    scale = MU * (1 + E_REST) * vn0  # friction impulse per unit mass, gross sliding
    assert vn == pytest.approx(ref.vn_rebound, rel=1e-3)
    assert abs(u - ref.u_rebound) < 0.01 * scale
    assert abs(es.RADIUS * (w - ref.omega_rebound)) < 0.01 * scale
    theta2 = kappa * (u - es.RADIUS * w) / (MU * vn)
    assert abs(theta2 - ref.theta2) < 0.02 + 0.002 * abs(ref.theta2)


@pytest.mark.parametrize("incidence_deg", [2, 5, 10, 20, 30, 45, 60, 80])
def test_oblique_impact_at_constant_speed_follows_the_normalised_rebound_curve(incidence_deg):
    """Chung & Ooi test 4 layout: |v| = 1 m/s, incidence from the normal, no spin."""
    a = math.radians(incidence_deg)
    _assert_follows_reference(math.cos(a), math.sin(a), 0.0)


@pytest.mark.parametrize("tangential_speed", [0.02, 0.1, 0.3, 0.6, 1.0, 2.0])
def test_oblique_impact_at_constant_normal_speed_follows_the_normalised_rebound_curve(tangential_speed):
    """Chung & Ooi test 5 layout: vn0 = 0.5 m/s, tangential speeds 0.02–2 m/s, no spin."""
    _assert_follows_reference(0.5, tangential_speed, 0.0)


@pytest.mark.parametrize("surface_speed", [0.02, 0.1, 0.3, 1.0])
def test_normal_impact_of_a_spinning_sphere_follows_the_normalised_rebound_curve(surface_speed):
    """Chung & Ooi test 6 layout: vn0 = 0.5 m/s, no tangential velocity, spin r ω0 = 0.02–1 m/s."""
    _assert_follows_reference(0.5, 0.0, surface_speed / es.RADIUS)


@pytest.mark.parametrize("incidence_deg", [70, 85])
def test_gross_sliding_friction_impulse_is_mu_times_the_absolute_normal_impulse(incidence_deg):
    """Table 1's beet, unclipped: the contact slides throughout, so the tangential impulse is
    μ ∫|Fn| dt (the attractive end of the unclipped contact still carries friction)."""
    a = math.radians(incidence_deg)
    vn0, ut0 = math.cos(a), math.sin(a)
    (vn, u, w), ref, _ = _impact(vn0, ut0, 0.0, material=BEET)
    assert ref.n_slip_phases == 1
    assert ut0 - u == pytest.approx(MU * ref.abs_normal_impulse / es.sphere().mass, rel=1e-3)


@pytest.mark.parametrize("incidence_deg", [70, 85])
def test_clipped_gross_sliding_rebound_matches_the_rigid_body_closed_form(incidence_deg):
    """With the normal force clipped at zero the normal impulse is m(1 + e')vn0 (e' the
    achieved restitution), and Δu = −μ(1 + e')vn0, Δω = 5/2 μ(1 + e')vn0/r."""
    a = math.radians(incidence_deg)
    vn0, ut0 = math.cos(a), math.sin(a)
    (vn, u, w), _, _ = _impact(vn0, ut0, 0.0, clip=True)
    u_ref, w_ref = rs.gross_sliding_rebound(vn0, ut0, 0.0, es.RADIUS, MU, vn / vn0)
    scale = MU * (1 + vn / vn0) * vn0
    assert abs(u - u_ref) < 1e-3 * scale
    assert abs(es.RADIUS * (w - w_ref)) < 0.01 * scale
