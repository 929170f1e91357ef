"""Independent references for beetdem's physics tests: closed forms and high-accuracy ODEs.

Written without looking at ``beetdem.engine`` so that the engine is checked against
something it cannot have influenced.  Pure numpy/scipy; SI units throughout (m, kg,
s, rad, Pa).  Every function states the equation it implements and its source.

Sign conventions (single contact of a sphere with a plane or another sphere):

* ``delta`` is the overlap [m] (> 0 in contact), ``delta_dot`` its rate; an
  approaching pair has ``delta_dot > 0``.  ``v0`` [m/s] is the approach speed.
* Oblique impact on the plane z = 0 (outward normal +z): the sphere's centre moves
  with tangential velocity ``u`` along +x and spins with ``omega`` about +y, so the
  contact point slides with ``vc = u - r*omega`` and rolling without slip is
  ``u = r*omega``.  A tangential force ``Ft`` (along x, at the contact point) gives
  ``m u' = Ft`` and ``I omega' = -r Ft``.

Damping coefficients use ``gamma = -beta >= 0`` with EDEM's
``beta = ln e / sqrt(ln^2 e + pi^2)``: EDEM writes ``F^d = -2 sqrt(5/6) beta
sqrt(S m*) v_rel`` with ``v_rel`` the separation velocity; written with the
approach rate this is the dissipative force ``-2 sqrt(5/6) gamma sqrt(S m*) delta_dot``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar
from scipy.special import beta as beta_fn
from scipy.special import ellipj

RTOL = 1e-12
PINNED_EPS = 1e-6
"""Relative sawtooth amplitude c_t|vc|/(μ|Fn|) below which repeated history resets are
treated as one continuous pinned-at-the-cap phase (see :func:`oblique_impact_on_plane`).
Changing it from 1e-4 to 1e-8 moved the beet–steel rebound spin at 10–30° by < 1e-5
relative; a Richardson extrapolation of the per-step algorithm agrees to ~1e-6."""
SQRT_5_6 = math.sqrt(5.0 / 6.0)


def _positive(name: str, value: float, allow_inf: bool = False) -> float:
    value = float(value)
    ok = value > 0 and not math.isnan(value) and (allow_inf or math.isfinite(value))
    if not ok:
        raise ValueError(f"{name} must be a positive{'' if allow_inf else ' finite'} number, got {value!r}")
    return value


def _poisson(name: str, nu: float) -> float:
    nu = float(nu)
    if not -1.0 < nu < 0.5:
        raise ValueError(f"{name} must lie in (-1, 0.5), got {nu!r}")
    return nu


def _restitution(e: float) -> float:
    e = float(e)
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must lie in (0, 1], got {e!r}")
    return e


# ----------------------------------------------------------------------------- effective properties
def youngs_modulus(shear_modulus: float, poisson_ratio: float) -> float:
    """E = 2 G (1 + ν) [Pa] (isotropic elasticity)."""
    return 2.0 * _positive("shear_modulus", shear_modulus, True) * (1.0 + _poisson("poisson_ratio", poisson_ratio))


def effective_youngs_modulus(g1: float, nu1: float, g2: float = math.inf, nu2: float = 0.0) -> float:
    """E* [Pa]: 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2, E = 2G(1+ν); ``g2 = inf`` is a rigid wall.

    Source: EDEM help, "The Hertz-Mindlin (no slip) Model"; Johnson, *Contact
    Mechanics* (1985), eq. (4.22)."""
    inv = (1.0 - nu1**2) / youngs_modulus(g1, nu1)
    if math.isfinite(_positive("g2", g2, True)):
        inv += (1.0 - nu2**2) / youngs_modulus(g2, nu2)
    return 1.0 / inv


def effective_shear_modulus(g1: float, nu1: float, g2: float = math.inf, nu2: float = 0.0) -> float:
    """G* [Pa]: 1/G* = (2−ν1)/G1 + (2−ν2)/G2 (Mindlin 1949; the form used with EDEM's
    St = 8 G* √(R* δn)); ``g2 = inf`` is a rigid wall."""
    inv = (2.0 - _poisson("nu1", nu1)) / _positive("g1", g1)
    if math.isfinite(_positive("g2", g2, True)):
        inv += (2.0 - _poisson("nu2", nu2)) / g2
    return 1.0 / inv


def effective_radius(r1: float, r2: float = math.inf) -> float:
    """R* [m]: 1/R* = 1/R1 + 1/R2 (a plane has R2 = inf). EDEM help, Hertz–Mindlin."""
    return 1.0 / (1.0 / _positive("r1", r1) + 1.0 / _positive("r2", r2, True))


def effective_mass(m1: float, m2: float = math.inf) -> float:
    """m* [kg] = m1 m2 / (m1 + m2) (a wall has m2 = inf). EDEM help, Hertz–Mindlin."""
    return 1.0 / (1.0 / _positive("m1", m1) + 1.0 / _positive("m2", m2, True))


def edem_beta(e: float) -> float:
    """β = ln e / √(ln² e + π²) (≤ 0). EDEM help, Hertz–Mindlin; Tsuji et al. (1992)."""
    le = math.log(_restitution(e))
    return le / math.sqrt(le * le + math.pi**2)


# ----------------------------------------------------------------------------- elastic Hertz impact
HERTZ_DURATION_INTEGRAL = 0.4 * beta_fn(0.4, 0.5)
"""∫₀¹ (1 − x^{5/2})^{-1/2} dx = (2/5) B(2/5, 1/2) ≈ 1.4716, so t_c = 2·1.4716 δmax/v0."""
HERTZ_DURATION_COEFF = 2.0 * HERTZ_DURATION_INTEGRAL * (15.0 / 16.0) ** 0.4
"""t_c = HERTZ_DURATION_COEFF · (m*²/(R* E*² v0))^{1/5}; ≈ 2.868 (Johnson §11.4)."""


@dataclass(frozen=True)
class HertzImpact:
    """Elastic Hertz impact: ``duration`` [s], ``max_overlap`` [m], ``max_force`` [N]."""

    duration: float
    max_overlap: float
    max_force: float


def hertz_elastic_impact(e_star: float, r_star: float, m_star: float, v0: float) -> HertzImpact:
    """Closed-form elastic Hertz impact at approach speed v0 [m/s].

    Energy balance ½ m* v0² = ∫ (4/3) E* √R* δ^{3/2} dδ gives
    δmax = (15 m* v0² / (16 E* √R*))^{2/5}; Fmax = (4/3) E* √R* δmax^{3/2};
    t_c = 2 (δmax/v0) ∫₀¹ (1 − x^{5/2})^{-1/2} dx = 2.9432 δmax/v0
    = 2.868 (m*²/(R* E*² v0))^{1/5}.  Source: Johnson, *Contact Mechanics* (1985),
    §11.4 (impact of elastic bodies); the coefficient is evaluated exactly here from
    the Beta function, not rounded."""
    e_star, r_star = _positive("e_star", e_star), _positive("r_star", r_star)
    m_star, v0 = _positive("m_star", m_star), _positive("v0", v0)
    d_max = (15.0 * m_star * v0**2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4
    f_max = 4.0 / 3.0 * e_star * math.sqrt(r_star) * d_max**1.5
    t_c = HERTZ_DURATION_COEFF * (m_star**2 / (r_star * e_star**2 * v0)) ** 0.2
    return HertzImpact(duration=t_c, max_overlap=d_max, max_force=f_max)


# ----------------------------------------------------------------------------- damped normal impact
@dataclass(frozen=True)
class NormalImpact:
    """Result of :func:`damped_hertz_normal_impact`.

    ``restitution`` −v_end/v0; ``duration`` [s] until the overlap is back to zero;
    ``force_duration`` [s] until the total force first returns to zero going outward
    (equal to ``duration`` without clipping); ``max_overlap`` [m]; ``max_force`` [N]
    (maximum of the total normal force, damping included); ``min_force`` [N] (most
    attractive total force, < 0 only without clipping)."""

    restitution: float
    duration: float
    force_duration: float
    max_overlap: float
    max_force: float
    min_force: float


def _normal_coefficients(e_star, r_star, m_star, e):
    k_n = 4.0 / 3.0 * e_star * math.sqrt(r_star)
    c_n = 2.0 * SQRT_5_6 * (-edem_beta(e)) * math.sqrt(2.0 * e_star * math.sqrt(r_star) * m_star)
    return k_n, c_n  # Fn = k_n δ^{3/2} + c_n δ^{1/4} δ'


def damped_hertz_normal_impact(e_star: float, r_star: float, m_star: float, v0: float, e: float,
                               clip_attractive: bool = False) -> NormalImpact:
    """Normal impact under EDEM's Hertz–Mindlin (no slip) normal law, solved by DOP853.

    m* δ'' = −(4/3) E* √R* δ^{3/2} − 2 √(5/6) γ √(Sn m*) δ',  Sn = 2 E* √(R* δ),
    γ = −β = −ln e/√(ln² e + π²), from δ = 0, δ' = v0 (EDEM help, "The Hertz-Mindlin
    (no slip) Model"; damping after Tsuji et al. 1992).  Integrated with
    ``solve_ivp(method="DOP853", rtol=1e-12)`` and an event at δ = 0 after the start.

    Without clipping the total force becomes attractive near the end (the damping
    term outweighs the spring at small δ); the contact ends at δ = 0 where the force
    is zero again.  Because the damping coefficient scales as δ^{1/4}, the problem is
    self-similar (x = δ/δmax, τ = t v0/δmax turns it into x'' = −(5/4)x^{3/2}
    − (5/2)γ x^{1/4} x'), so the achieved restitution depends on e alone; EDEM
    states it equals e — checked in test_reference_solutions.py, not assumed.

    With ``clip_attractive=True`` the total force is max(0, F).  Once F reaches zero
    on the way out (δ > 0, δ' = v < 0) the particle flies free at constant v: then
    F/δ^{1/4} = k_n δ^{5/4} + c_n v only decreases as δ shrinks, so F stays clipped
    at zero until δ = 0.  The achieved restitution is therefore −δ' at the moment
    the total force first returns to zero going outward (``force_duration``), and the
    geometric contact ends at force_duration + δ/|v| (``duration``)."""
    e_star, r_star = _positive("e_star", e_star), _positive("r_star", r_star)
    m_star, v0 = _positive("m_star", m_star), _positive("v0", v0)
    k_n, c_n = _normal_coefficients(e_star, r_star, m_star, e)
    ref = hertz_elastic_impact(e_star, r_star, m_star, v0)

    def raw_force(d, dd):  # works on scalars and arrays
        d = np.maximum(d, 0.0)
        return k_n * d**1.5 + c_n * d**0.25 * dd

    def force(d, dd):
        f = raw_force(d, dd)
        return np.maximum(f, 0.0) if clip_attractive else f

    def rhs(t, y):
        return [y[1], -force(y[0], y[1]) / m_star]

    def overlap_zero(t, y):
        return y[0]
    overlap_zero.terminal, overlap_zero.direction = True, -1

    def force_zero(t, y):  # only meaningful on the way out
        return raw_force(y[0], y[1]) if y[1] < 0 else 1.0
    force_zero.terminal, force_zero.direction = True, -1

    events = [overlap_zero, force_zero] if clip_attractive else [overlap_zero]
    sol = solve_ivp(rhs, (0.0, 20.0 * ref.duration), [0.0, v0], method="DOP853", rtol=RTOL,
                    atol=[1e-16 * ref.max_overlap, 1e-16 * v0], events=events, dense_output=True)
    hits = [(te[0], ye[0]) for te, ye in zip(sol.t_events, sol.y_events) if len(te)]
    if not hits:
        raise RuntimeError(f"normal impact did not end within {sol.t[-1]} s (e = {e})")
    t_end, y_end = min(hits, key=lambda h: h[0])
    v_end = y_end[1]
    duration = t_end + (max(y_end[0], 0.0) / -v_end if clip_attractive else 0.0)

    def overlap_neg(t):
        return -sol.sol(t)[0]

    def total_force(t):
        d, dd = sol.sol(t)
        return force(d, dd)

    d_max = -_refined_extreme(overlap_neg, t_end)
    f_max = -_refined_extreme(lambda t: -total_force(t), t_end)
    f_min = _refined_extreme(total_force, t_end)
    return NormalImpact(restitution=-v_end / v0, duration=duration, force_duration=t_end,
                        max_overlap=d_max, max_force=f_max, min_force=min(f_min, 0.0))


def _refined_extreme(fun, t_end: float, n: int = 4001) -> float:
    """Minimum of fun on [0, t_end]: grid search, then bounded Brent refinement."""
    ts = np.linspace(0.0, t_end, n)
    vals = np.asarray(fun(ts), dtype=float)  # fun is vectorised
    i = int(np.argmin(vals))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, n - 1)]
    res = minimize_scalar(fun, bounds=(lo, hi), method="bounded", options={"xatol": 1e-14 * t_end})
    return float(min(res.fun, vals[i]))


# ----------------------------------------------------------------------------- oblique impact
@dataclass(frozen=True)
class ObliqueImpact:
    """Rebound of a sphere from a rigid plane (see :func:`oblique_impact_on_plane`).

    Velocities [m/s] (``vn_rebound`` > 0 away from the plane), ``omega_rebound``
    [rad/s]; ``normal_impulse`` ∫Fn dt and ``abs_normal_impulse`` ∫|Fn| dt [N s];
    ``theta1``/``theta2`` the normalised incident and recoil angles of the contact
    point; ``spin_ratio`` = r ω_end / (μ (1 + e_n) vn0), 1/k in gross sliding."""

    vn_rebound: float
    u_rebound: float
    omega_rebound: float
    vc_rebound: float
    duration: float
    normal_impulse: float
    abs_normal_impulse: float
    theta1: float
    theta2: float
    spin_ratio: float
    n_slip_phases: int


def maw_stiffness_ratio(e_star: float, g_star: float) -> float:
    """κ = St/Sn = 4 G*/E*; equals 2(1−ν)/(2−ν) for a sphere on a rigid plane (or two
    identical spheres).  Maw, Barber & Fawcett (1976), Wear 38:101; Chung & Ooi
    (2011), Granular Matter 13:643, normalise incident angles by κ/μ."""
    return 4.0 * _positive("g_star", g_star) / _positive("e_star", e_star)


def oblique_impact_on_plane(radius: float, mass: float, e_star: float, g_star: float, vn0: float,
                            ut0: float, omega0: float, e: float, mu: float,
                            inertia_factor: float = 0.4, coulomb: str = "total",
                            clip_attractive: bool = False, max_phases: int = 20000) -> ObliqueImpact:
    """Oblique impact of a sphere on a rigid plane under Hertz–Mindlin (no slip), solved by DOP853.

    Normal: as :func:`damped_hertz_normal_impact` with R* = r, m* = m.  Tangential
    (EDEM help, Hertz–Mindlin (no slip); Mindlin 1949 no-slip stiffness):
    Ft = −St δt − 2√(5/6) γ √(St m) vc, St = 8 G* √(R* δn), δt' = vc = u − r ω;
    m u' = Ft, I ω' = −r Ft with I = ``inertia_factor`` · m r² (2/5 solid sphere).
    Coulomb cap |Ft| ≤ μ |Fn| (|Fn| as the issue states it; without clipping Fn is
    briefly attractive at the end and still carries friction).  On sliding the history
    is scaled back so that the spring alone carries the capped force, δt = −Ft/St
    (= ∓μ|Fn|/St).  This is the dt → 0 limit of the usual per-step algorithm, solved
    as a hybrid system with events:

    * ``coulomb="total"``: the trial force −St δt − c_t vc (damping included) is capped.
      Stick → slip when it reaches μ|Fn|: if the contact point moves against the force
      (σ vc < 0, σ = sign Ft) sliding starts, Ft = σ μ|Fn|, until vc crosses zero;
      otherwise (σ vc > 0, the cap shrinking onto the spring) δt is reset to −σμ|Fn|/St
      and sticking continues (a jump of c_t|vc| in Ft, exactly as the per-step reset does).
      Where such resets would accumulate (just after sliding stops, vc → 0) the contact
      is held "pinned" at the cap, Ft = σ μ|Fn|, until c_t|vc| exceeds
      ``PINNED_EPS`` · μ|Fn| (then explicit resets), the sticking motion turns inward,
      or vc changes sign (sliding).  Here |Ft| ≤ μ|Fn| always.
    * ``coulomb="spring"`` (LIGGGHTS ``tangential history``): only the spring −St δt is
      compared with μ|Fn| and the damping is dropped while sliding; sliding ends when
      −σ vc < d/dt(μ|Fn|/St) (the would-be sticking motion returns inside the cone).
      While sticking, spring + damping may exceed μ|Fn|.

    Both variants agree with a brute-force per-step integration of the same law to
    first order in the step (checked in test_reference_solutions.py).

    The initial mode (δn → 0) is decided from the leading-order state at a tiny
    overlap, where both sides of the Coulomb test scale alike.  ``theta1`` =
    (κ/μ) vc0/vn0 and ``theta2`` = (κ/μ) vc_end/vn_end with κ = 4G*/E*
    (:func:`maw_stiffness_ratio`): the normalised incident and recoil angles of Maw,
    Barber & Fawcett (1976) as used by Chung & Ooi (2011), with the recoil angle
    taken from the rebound normal speed.  With e = 1 and k = 2/5 gross sliding gives
    θ2 = θ1 − 4χ, χ = (7/2)(1−ν)/(2−ν) (Maw et al.).  The curves are defined by this
    ODE, not by a transcribed formula."""
    r, m = _positive("radius", radius), _positive("mass", mass)
    e_star, g_star, vn0 = _positive("e_star", e_star), _positive("g_star", g_star), _positive("vn0", vn0)
    k_i = _positive("inertia_factor", inertia_factor)
    mu = float(mu)
    if not mu > 0 or not math.isfinite(mu):
        raise ValueError(f"friction coefficient mu must be positive and finite, got {mu!r}")
    if coulomb not in ("total", "spring"):
        raise ValueError(f"coulomb must be 'total' or 'spring', got {coulomb!r}")
    inertia = k_i * m * r * r
    k_n, c_n = _normal_coefficients(e_star, r, m, e)
    s_t0 = 8.0 * g_star * math.sqrt(r)  # St = s_t0 δ^{1/2}
    c_t0 = 2.0 * SQRT_5_6 * (-edem_beta(e)) * math.sqrt(s_t0 * m)  # c_t = c_t0 δ^{1/4}
    damped_cap = coulomb == "total" and c_t0 > 0
    ref = hertz_elastic_impact(e_star, r, m, vn0)

    def normal_force(d, dd):
        f = k_n * d**1.5 + c_n * d**0.25 * dd
        return max(f, 0.0) if clip_attractive else f

    def trial(y):  # tangential force before the Coulomb cap, and the part compared with it
        d = max(y[0], 0.0)
        vc = y[3] - r * y[4]
        spring = -s_t0 * math.sqrt(d) * y[2]
        full = spring - c_t0 * d**0.25 * vc
        return full, (full if coulomb == "total" else spring)

    def cap_rate(y):  # d/dt (μ|Fn|/St) along the motion; Fn/St = (k_n δ + c_n δ^{-1/4} δ')/s_t0
        d, dd = max(y[0], 1e-30 * ref.max_overlap), y[1]
        fn = normal_force(d, dd)
        if clip_attractive and fn <= 0.0:
            return 0.0
        rate = k_n * dd
        if c_n > 0.0:
            rate += c_n * (-0.25 * d**-1.25 * dd * dd - d**-0.25 * fn / m)
        return mu * math.copysign(1.0, fn) * rate / s_t0

    def make_rhs(mode):  # mode 0 stick; ±1 sliding, ±2 pinned at the cap: Ft = σ μ|Fn|
        def rhs(t, y):
            fn = normal_force(max(y[0], 0.0), y[1])
            vc = y[3] - r * y[4]
            ft = trial(y)[0] if mode == 0 else math.copysign(mu * abs(fn), mode)
            return [y[1], -fn / m, vc if mode == 0 else 0.0, ft / m, -r * ft / inertia, fn, abs(fn)]
        return rhs

    def event(fun, direction):
        fun.terminal, fun.direction = True, direction
        return fun

    def cap_gap(y):  # trial force beyond the Coulomb cap (> 0: capped)
        return abs(trial(y)[1]) - mu * abs(normal_force(max(y[0], 0.0), y[1]))

    def pinned_rate(y):  # d/dt of cap_gap under sticking, at the cap, to leading order in vc
        d = max(y[0], 0.0)
        cap = mu * abs(normal_force(d, y[1]))
        return -s_t0 * math.sqrt(d) * cap_rate(y) - c_t0 * d**0.25 * cap * (1.0 / m + r * r / inertia)

    def slaved_history(y, sigma):  # the spring alone carries the capped force σ μ|Fn|
        d = max(y[0], 0.0)
        return -sigma * mu * abs(normal_force(d, y[1])) / (s_t0 * math.sqrt(d))

    def events_for(mode):
        sig = math.copysign(1.0, mode) if mode else 0.0
        vc = lambda y: y[3] - r * y[4]  # noqa: E731
        end = event(lambda t, y: y[0], -1)
        if mode == 0:
            return [end, event(lambda t, y: cap_gap(y), 1)]
        if abs(mode) == 1 and damped_cap:
            return [end, event(lambda t, y: sig * vc(y), 1)]
        if abs(mode) == 1:
            return [end, event(lambda t, y: -sig * vc(y) - cap_rate(y), -1)]
        amp = event(lambda t, y: c_t0 * max(y[0], 0.0) ** 0.25 * sig * vc(y)
                    - PINNED_EPS * mu * abs(normal_force(max(y[0], 0.0), y[1])), 1)
        return [end, amp, event(lambda t, y: pinned_rate(y), -1), event(lambda t, y: sig * vc(y), -1)]

    # initial mode from the leading-order state at a tiny overlap
    vc0 = ut0 - r * omega0
    d_s = 1e-12 * ref.max_overlap
    y_s = [d_s, vn0, vc0 * d_s / vn0, ut0, omega0]
    full, compared = trial(y_s)
    mode = 0
    if vc0 != 0.0 and abs(compared) > mu * abs(normal_force(d_s, vn0)):
        mode = int(math.copysign(1.0, full))
    y = np.array([0.0, vn0, 0.0, ut0, omega0, 0.0, 0.0])
    t0, t_max, phases = 0.0, 20.0 * ref.duration, int(mode != 0)
    atol = np.array([ref.max_overlap, vn0, ref.max_overlap, vn0, vn0 / r, m * vn0, m * vn0]) * 1e-16
    for _ in range(max_phases):
        sol = solve_ivp(make_rhs(mode), (t0, t_max), y, method="DOP853", rtol=RTOL, atol=atol,
                        events=events_for(mode))
        if sol.status != 1:
            raise RuntimeError(f"oblique impact did not end by t = {sol.t[-1]} s")
        t0, y = sol.t[-1], sol.y[:, -1].copy()
        if len(sol.t_events[0]):
            break
        hit = next(i for i, te in enumerate(sol.t_events) if len(te))
        sigma, at_cap = math.copysign(1.0, mode), mode == 0  # a stick phase ends only at the cap
        if abs(mode) == 2 and hit == 3:  # pinned → sliding against the force
            mode, phases = int(sigma), phases + 1
            continue
        if mode != 0:  # sliding or pinned → stick, the spring holding the capped force
            y[2] = slaved_history(y, sigma)
            if abs(mode) == 1 and damped_cap and pinned_rate(y) > 0:
                mode = int(2 * sigma)  # resets would accumulate at once (Zeno): stay pinned
                continue
        for _ in range(3):  # stick, unless the (possibly reset) trial force is beyond the cap
            mode = 0
            if not at_cap and cap_gap(y) <= 1e-9 * mu * abs(normal_force(max(y[0], 0.0), y[1])):
                break
            at_cap = False
            sigma, vc = math.copysign(1.0, trial(y)[1]), y[3] - r * y[4]
            d = max(y[0], 0.0)
            if sigma * vc < 0 or not damped_cap:  # stick → sliding
                mode, phases = int(sigma), phases + 1
                break
            if c_t0 * d**0.25 * abs(vc) <= PINNED_EPS * mu * abs(normal_force(d, y[1])):
                mode = int(2 * sigma)
                break
            y[2] = slaved_history(y, sigma)  # cap shrank onto the spring: reset, a jump of c_t|vc|
    else:
        raise RuntimeError(f"oblique impact: more than {max_phases} stick/slip phases")
    vn_end, u_end, w_end = -y[1], y[3], y[4]
    kappa = maw_stiffness_ratio(e_star, g_star)
    vc_end = u_end - r * w_end
    return ObliqueImpact(vn_rebound=vn_end, u_rebound=u_end, omega_rebound=w_end, vc_rebound=vc_end,
                         duration=t0, normal_impulse=y[5], abs_normal_impulse=y[6],
                         theta1=kappa * vc0 / (mu * vn0), theta2=kappa * vc_end / (mu * vn_end),
                         spin_ratio=r * w_end / (mu * (1.0 + vn_end / vn0) * vn0), n_slip_phases=phases)


def oblique_impact_thornton(radius: float, mass: float, e_star: float, g_star: float, vn0: float,
                            ut0: float, omega0: float, e: float, mu: float,
                            inertia_factor: float = 0.4, clip_attractive: bool = False,
                            steps_per_contact: int = 40000) -> ObliqueImpact:
    """Oblique sphere–plane impact with the tangential spring of Thornton et al. (2011),
    by a fine-step scalar integration (the dt → 0 limit is approached at first order).

    Normal law and damping as :func:`oblique_impact_on_plane`.  Tangential law
    (Di Renzo & Di Maio 2005, Chem. Eng. Sci. 60:1303; Thornton, Cummins & Cleary 2011,
    Powder Technol. 210:189): the spring force Fs = −St δt with St = 8 G* √(R* δn);
    while St rises (loading) the spring force is kept and only incremented,
    dFs = −St vc dt, i.e. δt is shortened by St_old/St before the increment; while it
    falls δt is kept and Fs falls with St.  The trial force Fs − c_t vc is capped at
    μ|Fn|; on sliding the spring is reset to carry the capped force alone,
    δt = −Ft/St, but never lengthened: |δt| ≤ its trial length.  (The hybrid
    stick/slip ODE of :func:`oblique_impact_on_plane` would need two more modes for
    this law — a spring charging while sliding and one pinned at the cap — so the
    law is integrated step by step instead, at ``steps_per_contact`` steps per
    elastic contact time: semi-implicit Euler, forces from the state at the start of
    the step, velocities then position.  Its convergence is checked in
    test_reference_solutions.py.)  One-dimensional: tangential motion along x, spin
    about y, lever arm r.  Fields as :class:`ObliqueImpact`; ``n_slip_phases``
    counts the entries into sliding (a step whose trial force exceeds the cap while
    the contact point moves against the force)."""
    r, m = _positive("radius", radius), _positive("mass", mass)
    e_star, g_star, vn0 = _positive("e_star", e_star), _positive("g_star", g_star), _positive("vn0", vn0)
    k_i = _positive("inertia_factor", inertia_factor)
    mu = float(mu)
    if not mu >= 0 or not math.isfinite(mu):
        raise ValueError(f"friction coefficient mu must be >= 0 and finite, got {mu!r}")
    if int(steps_per_contact) < 100:
        raise ValueError(f"steps_per_contact must be >= 100, got {steps_per_contact!r}")
    inertia = k_i * m * r * r
    k_n, c_n = _normal_coefficients(e_star, r, m, e)
    s_t0 = 8.0 * g_star * math.sqrt(r)
    c_t0 = 2.0 * SQRT_5_6 * (-edem_beta(e)) * math.sqrt(s_t0 * m)
    t_c = hertz_elastic_impact(e_star, r, m, vn0).duration
    dt = t_c / int(steps_per_contact)
    d, dd, u, w = 0.0, vn0, ut0, omega0      # overlap, its rate (approach > 0), u, ω
    dt_hist, st_old = 0.0, 0.0
    imp, abs_imp, t, slips, sliding = 0.0, 0.0, 0.0, 0, False
    d = dd * dt
    while d > 0.0:
        if t > 20.0 * t_c:
            raise RuntimeError("oblique impact did not end within 20 contact times")
        fn = k_n * d**1.5 + c_n * d**0.25 * dd
        if clip_attractive and fn < 0.0:
            fn = 0.0
        st = s_t0 * math.sqrt(d)
        vc = u - r * w
        if st_old > 0.0 and st > st_old:
            dt_hist *= st_old / st
        dt_hist += vc * dt
        ft = -st * dt_hist - c_t0 * d**0.25 * vc
        cap = mu * abs(fn)
        slide_now = False
        if abs(ft) > cap:
            ft = math.copysign(cap, ft)
            slide_now = ft * vc < 0.0
            dt_hist = -math.copysign(min(cap / st, abs(dt_hist)), ft)
        if slide_now and not sliding:
            slips += 1
        sliding = slide_now
        st_old = st
        dd -= fn / m * dt
        u += ft / m * dt
        w -= r * ft / inertia * dt
        imp += fn * dt
        abs_imp += abs(fn) * dt
        d += dd * dt
        t += dt
    vn_end = -dd
    kappa = maw_stiffness_ratio(e_star, g_star)
    vc0, vc_end = ut0 - r * omega0, u - r * w
    return ObliqueImpact(vn_rebound=vn_end, u_rebound=u, omega_rebound=w, vc_rebound=vc_end,
                         duration=t, normal_impulse=imp, abs_normal_impulse=abs_imp,
                         theta1=kappa * vc0 / (mu * vn0) if mu > 0 else math.inf,
                         theta2=kappa * vc_end / (mu * vn_end) if mu > 0 else math.inf,
                         spin_ratio=r * w / (mu * (1.0 + vn_end / vn0) * vn0) if mu > 0 else math.inf,
                         n_slip_phases=slips)


def oblique_impact_sweep(angles_rad, speed: float, **kwargs) -> list[ObliqueImpact]:
    """Chung & Ooi (2011) test 4 layout: constant resultant speed [m/s], no initial spin,
    incident angle θ from the normal: vn0 = v cos θ, ut0 = v sin θ.  ``kwargs`` go to
    :func:`oblique_impact_on_plane` (radius, mass, e_star, g_star, e, mu, ...)."""
    speed = _positive("speed", speed)
    return [oblique_impact_on_plane(vn0=speed * math.cos(a), ut0=speed * math.sin(a), omega0=0.0,
                                    **kwargs) for a in np.asarray(angles_rad, dtype=float)]


def gross_sliding_rebound(vn0: float, ut0: float, omega0: float, radius: float, mu: float,
                          e: float, inertia_factor: float = 0.4) -> tuple[float, float]:
    """Rigid-body gross sliding (contact point slides one way throughout the impact).

    Normal impulse J = m (1 + e) vn0, friction impulse −sign(vc0) μ J, so
    Δu = −sign(vc0) μ (1 + e) vn0 and Δω = sign(vc0) μ (1 + e) vn0 / (k r)
    (= 5/2 μ(1+e)vn0/r for a solid sphere, k = 2/5).  Valid while
    |vc0| ≥ (1 + 1/k) μ (1 + e) vn0.  Source: e.g. Maw, Barber & Fawcett (1976);
    Brach, *Mechanical Impact Dynamics* (1991).  Returns (u_rebound, omega_rebound)."""
    vn0, r, k_i = _positive("vn0", vn0), _positive("radius", radius), _positive("inertia_factor", inertia_factor)
    vc0 = ut0 - r * omega0
    s = math.copysign(1.0, vc0)
    if abs(vc0) < (1.0 + 1.0 / k_i) * mu * (1.0 + e) * vn0:
        raise ValueError(f"not gross sliding: |vc0| = {abs(vc0)} m/s < (1+1/k) mu (1+e) vn0")
    dv = mu * (1.0 + e) * vn0
    return ut0 - s * dv, omega0 + s * dv / (k_i * r)


# ----------------------------------------------------------------------------- closed forms
def bounce_apex_height(h0: float, radius: float, e: float, k: int) -> float:
    """Centre height [m] at the apex after k bounces: h_k = r + e^{2k} (h0 − r).

    h0 is the *centre* height of release from rest (bottom at h0 − r).  Each impact
    returns the speed √(2 g (h − r)) scaled by e (paper Eq. 1 inverted), taking the
    contact as instantaneous (no overlap, no gravity work during contact)."""
    r = _positive("radius", radius)
    if not h0 > r:
        raise ValueError(f"release centre height h0 must exceed the radius {r} m, got {h0!r}")
    if int(k) != k or k < 0:
        raise ValueError(f"number of bounces k must be a non-negative integer, got {k!r}")
    return r + _restitution(e) ** (2 * int(k)) * (h0 - r)


@dataclass(frozen=True)
class SlipToRoll:
    """Sliding sphere on a plane: ``time`` [s] when slip stops, ``velocity`` [m/s] and
    ``angular_velocity`` [rad/s] then (u = r ω), ``distance`` [m] covered while sliding."""

    time: float
    velocity: float
    angular_velocity: float
    distance: float


def sliding_sphere_to_rolling(u0: float, radius: float, mu: float, g: float = 9.81,
                              omega0: float = 0.0, inertia_factor: float = 0.4) -> SlipToRoll:
    """Sphere sliding on a horizontal plane with kinetic friction μ until it rolls.

    Slip velocity s = u − r ω obeys s' = −μ g (1 + 1/k) sign s (m u' = −μ m g sign s,
    k m r² ω' = μ m g r sign s), so t = |s0| / (μ g (1 + 1/k)); angular momentum about
    the contact point, m r u + I ω, is conserved, so u_roll = (u0 + k r ω0)/(1 + k).
    Solid sphere, ω0 = 0: t = 2 u0/(7 μ g), u = 5 u0/7.  Standard rigid-body result
    (e.g. Routh, *Dynamics of a System of Rigid Bodies*; used in LIGGGHTS/MercuryDPM tests)."""
    r, mu, g, k_i = (_positive("radius", radius), _positive("mu", mu), _positive("g", g),
                     _positive("inertia_factor", inertia_factor))
    s0 = u0 - r * omega0
    t = abs(s0) / (mu * g * (1.0 + 1.0 / k_i))
    a = -math.copysign(mu * g, s0) if s0 else 0.0
    u = (u0 + k_i * r * omega0) / (1.0 + k_i)
    return SlipToRoll(time=t, velocity=u, angular_velocity=u / r, distance=u0 * t + 0.5 * a * t * t)


def incline_block_acceleration(alpha: float, mu: float, g: float = 9.81) -> float:
    """Acceleration [m/s²] down an incline of angle α [rad] of a block (no rolling) with
    Coulomb friction μ (static = kinetic, as in Hertz–Mindlin): g (sin α − μ cos α) if
    tan α > μ, else 0 (it stays; paper Eq. 2: sliding starts at tan α = μs)."""
    if not 0.0 <= alpha < math.pi / 2:
        raise ValueError(f"incline angle must lie in [0, pi/2) rad, got {alpha!r}")
    if not mu >= 0:
        raise ValueError(f"friction coefficient must be >= 0, got {mu!r}")
    return g * (math.sin(alpha) - mu * math.cos(alpha)) if math.tan(alpha) > mu else 0.0


def rolling_resistance_spin_down(omega0: float, radius: float, mu_r: float, t, g: float = 9.81,
                                 inertia_factor: float = 0.4, constraint: str = "rolling"):
    """ω(t) [rad/s] of a sphere on a horizontal plane under EDEM type-A rolling friction.

    Type A (EDEM help, "The Standard Rolling Friction Model"; Sakaguchi 1993): torque
    τ = −μr Fn R ω̂ with R the contact-point-to-centre distance (= r, overlap neglected)
    and Fn = m g.  ``constraint="rolling"`` (friction keeps u = r ω): the friction force
    F couples translation, m u' = F, k m r² ω' = −r F − μr m g r, so
    (k + 1) m r² ω' = −μr m g r, ω(t) = ω0 − μr g t / ((1 + k) r) = ω0 − 5 μr g t/(7 r)
    (effective inertia (7/5) m r² about the contact point); the resisting force on the
    centre is μr m g / (1 + k).  Needs μs ≥ k μr/(1 + k).  ``constraint="pinned"``
    (centre held, or frictionless plane): ω' = −μr g/(k r) = −5 μr g/(2 r).  The torque
    never reverses the spin: ω stays at 0 once reached."""
    r, g, k_i = _positive("radius", radius), _positive("g", g), _positive("inertia_factor", inertia_factor)
    if not mu_r >= 0:
        raise ValueError(f"rolling friction must be >= 0, got {mu_r!r}")
    if constraint == "rolling":
        rate = mu_r * g / ((1.0 + k_i) * r)
    elif constraint == "pinned":
        rate = mu_r * g / (k_i * r)
    else:
        raise ValueError(f"constraint must be 'rolling' or 'pinned', got {constraint!r}")
    t = np.asarray(t, dtype=float)
    return np.sign(omega0) * np.maximum(abs(omega0) - rate * t, 0.0)


def rolling_friction_from_distances(s: float, beta: float, length: float) -> float:
    """Paper Eq. 4: μr = S sin β / (S cos β + L) (S on the incline, L on the flat, β [rad])."""
    return _positive("S", s) * math.sin(beta) / (s * math.cos(beta) + _positive("L", length))


def incline_to_flat_rolling_distance(s: float, beta: float, mu_r: float, joint: str = "lossless",
                                     inertia_factor: float = 0.4, mu_s: float | None = None) -> float:
    """Distance L [m] a sphere released from rest rolls on the flat after S [m] down an
    incline of angle β [rad], under EDEM type-A rolling friction μr.

    Why paper Eq. 3 holds for a sphere: the type-A torque μr Fn R (R = r, the contact-
    point-to-centre distance) dissipates μr Fn R dθ = μr Fn ds when rolling without slip
    (ds = r dθ), i.e. it acts like a resisting force μr Fn; friction at a non-slipping
    contact does no work.  With Fn = m g cos β on the incline and m g on the flat and
    zero kinetic energy at start and end, m g S sin β = μr m g (S cos β + L) (Eq. 3),
    whatever the inertia: ``joint="lossless"`` returns L = S sin β/μr − S cos β.
    Assumed: rolling without slip (needs μs ≥ (k tan β + μr)/(1 + k), checked if
    ``mu_s`` is given), no bounce, and no loss at the incline–floor joint.

    ``joint="plastic"``: at the joint the normal velocity component with the floor,
    v sin β, is absorbed (no bounce) and rolling is re-established impulsively with the
    angular momentum about the floor contact point conserved, u' = v (cos β + k)/(1 + k)
    (needs μs ≥ k tan(β/2)/(1 + k)); then L = (1 + k) u'²/(2 μr g), with
    (1 + k) v² = 2 g S (sin β − μr cos β) at the foot of the incline."""
    s, k_i = _positive("S", s), _positive("inertia_factor", inertia_factor)
    mu_r = _positive("mu_r", mu_r)
    if not 0.0 < beta < math.pi / 2:
        raise ValueError(f"incline angle must lie in (0, pi/2) rad, got {beta!r}")
    if math.tan(beta) <= mu_r:
        raise ValueError(f"the sphere does not start rolling: tan(beta) = {math.tan(beta)} <= mu_r = {mu_r}")
    if mu_s is not None and mu_s < (k_i * math.tan(beta) + mu_r) / (1.0 + k_i):
        raise ValueError(f"mu_s = {mu_s} too small for rolling without slip on the incline")
    if joint == "lossless":
        return s * math.sin(beta) / mu_r - s * math.cos(beta)
    if joint != "plastic":
        raise ValueError(f"joint must be 'lossless' or 'plastic', got {joint!r}")
    v2 = 2.0 * 9.81 * s * (math.sin(beta) - mu_r * math.cos(beta)) / (1.0 + k_i)
    u2 = v2 * ((math.cos(beta) + k_i) / (1.0 + k_i)) ** 2
    return (1.0 + k_i) * u2 / (2.0 * mu_r * 9.81)


def incline_to_flat_rolling_distance_type_a(s: float, beta: float, mu_r: float, radius: float,
                                            restitution: float, abs_impulse_ratio: float,
                                            inertia_factor: float = 0.4) -> float:
    """Rest position x [m] of the centre of a sphere (the contact point at rest, measured
    from the incline–floor joint line) that rolls from rest S [m] down an incline of
    angle β [rad] onto a floor under EDEM type-A rolling friction μr, bouncing at the
    joint with restitution e.

    What the type-A definition implies that the plastic joint of
    :func:`incline_to_flat_rolling_distance` leaves out (derivation, R = r, impacts
    treated as impulsive, μs large enough to re-establish rolling):

    1. Geometry of the concave joint: the sphere touches the floor when its centre is
       at height r, i.e. when its incline contact is still r·tan(β/2) short of the
       joint and its centre is at x0 = r·tan(β/2).  So it rolls s = S − r tan(β/2) on
       the incline: (1 + k) v² = 2 g s (sin β − μr cos β).
    2. Angular momentum about the floor contact point, L_P = m r u + k m r² ω, is
       changed neither by the contact forces at P nor, over a flight from floor to
       floor, by gravity; only by the rolling torque μr |Fn| r: each floor impact
       takes μr r ∫|Fn|dt off it.  Over the bouncing phase ∫Fn dt = m v sin β + m g T_b
       (vertical momentum), and the m g T_b part is what a sphere rolling on the floor
       for T_b loses anyway (the resistance μr m g r, to second order in T_b, ~0.1 % of
       the distance here).  Without clipping |Fn| exceeds Fn at the attractive end of
       every impact: ∫|Fn|dt = ρ ∫Fn dt, ρ = ``abs_impulse_ratio`` of one damped Hertz
       impact (self-similar: independent of speed), and the bounces deliver
       ∫Fn dt = m v sin β (1 + e)/(1 − e) in all.  So L_P loses, beyond rolling,
       μr r m v sin β · c with c = 1 + (ρ − 1)(1 + e)/(1 − e).
    3. Then u' = v (cos β + k − c μr sin β)/(1 + k) and the flat roll L = (1 + k) u'²/(2 μr g)
       as in Eq. 3 on the flat; the result is x0 + L.

    Neglected: the contact-point arm r − δ/2 instead of r (less torque: +δ/(2r) ≈ 0.1 %
    of L for Table 1's beet on steel), the finite impact duration (the incline contact
    still acting while the floor impact starts), and the late bounces of a Hertzian
    contact that merge into a persistent one (where |Fn| = Fn, so c overestimates
    the loss by up to (c − 1) μr sin β·2/(cos β + k) of L ≈ 1 % here)."""
    r, k_i = _positive("radius", radius), _positive("inertia_factor", inertia_factor)
    mu_r = _positive("mu_r", mu_r)
    e = _restitution(restitution)
    if not 1.0 <= abs_impulse_ratio < 2.0:
        raise ValueError(f"abs_impulse_ratio must lie in [1, 2), got {abs_impulse_ratio!r}")
    if not 0.0 < beta < math.pi / 2:
        raise ValueError(f"incline angle must lie in (0, pi/2) rad, got {beta!r}")
    x0 = r * math.tan(0.5 * beta)
    s_roll = _positive("S - r tan(beta/2)", s - x0)
    v2 = 2.0 * 9.81 * s_roll * (math.sin(beta) - mu_r * math.cos(beta)) / (1.0 + k_i)
    if v2 <= 0.0:
        raise ValueError(f"the sphere does not start rolling: tan(beta) <= mu_r = {mu_r}")
    c = 1.0 + (abs_impulse_ratio - 1.0) * (1.0 + e) / (1.0 - e) if e < 1.0 else 1.0
    u1 = math.sqrt(v2) * (math.cos(beta) + k_i - c * mu_r * math.sin(beta)) / (1.0 + k_i)
    return x0 + (1.0 + k_i) * u1 * u1 / (2.0 * mu_r * 9.81)


# ----------------------------------------------------------------------------- free rigid rotation
@dataclass(frozen=True)
class FreeRotation:
    """Torque-free rigid body: ``t`` (n,) [s], ``omega_body`` (n, 3) [rad/s], ``quat`` (n, 4)
    body→world (w, x, y, z), ``omega_world`` (n, 3), ``angular_momentum_world`` (n, 3)
    [kg m²/s], ``kinetic_energy`` (n,) [J]."""

    t: np.ndarray
    omega_body: np.ndarray
    quat: np.ndarray
    omega_world: np.ndarray
    angular_momentum_world: np.ndarray
    kinetic_energy: np.ndarray


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrix of the unit quaternion q = (w, x, y, z) (body → world)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def free_rigid_body_rotation(inertia, omega0_body, t_eval, quat0=(1.0, 0.0, 0.0, 0.0)) -> FreeRotation:
    """Torque-free rotation about the centre of mass, solved by DOP853 (rtol 1e-12).

    Euler's equations in the principal body frame, I1 ω1' = (I2 − I3) ω2 ω3 (cyclic),
    and q' = ½ q ⊗ (0, ω_body) for the body→world quaternion (Goldstein, *Classical
    Mechanics*, §5.5–5.6).  World-frame L = R I ω_body and T = ½ Σ Ii ωi² are conserved."""
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3,) or not np.all(np.isfinite(inertia)) or np.any(inertia <= 0):
        raise ValueError(f"principal inertia must be three positive finite numbers, got {inertia!r}")
    i1, i2, i3 = inertia
    t_eval = np.asarray(t_eval, dtype=float)
    w0 = np.asarray(omega0_body, dtype=float)
    scale = max(float(np.linalg.norm(w0)), 1e-300)

    def rhs(t, y):
        w1, w2, w3, qw, qx, qy, qz = y
        return [(i2 - i3) * w2 * w3 / i1, (i3 - i1) * w3 * w1 / i2, (i1 - i2) * w1 * w2 / i3,
                0.5 * (-qx * w1 - qy * w2 - qz * w3), 0.5 * (qw * w1 + qy * w3 - qz * w2),
                0.5 * (qw * w2 + qz * w1 - qx * w3), 0.5 * (qw * w3 + qx * w2 - qy * w1)]

    q0 = np.asarray(quat0, dtype=float) / np.linalg.norm(quat0)
    sol = solve_ivp(rhs, (0.0, float(t_eval[-1])), np.concatenate([w0, q0]), method="DOP853",
                    rtol=RTOL, atol=[1e-15 * scale] * 3 + [1e-15] * 4, t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"free rotation integration failed: {sol.message}")
    omega = sol.y[:3].T
    quat = sol.y[3:].T / np.linalg.norm(sol.y[3:].T, axis=1, keepdims=True)
    rot = np.array([quat_to_matrix(q) for q in quat])
    omega_world = np.einsum("nij,nj->ni", rot, omega)
    ang_mom = np.einsum("nij,nj->ni", rot, omega * inertia)
    energy = 0.5 * np.sum(inertia * omega**2, axis=1)
    return FreeRotation(t=sol.t, omega_body=omega, quat=quat, omega_world=omega_world,
                        angular_momentum_world=ang_mom, kinetic_energy=energy)


def euler_top_jacobi(inertia, omega0_body, t) -> np.ndarray:
    """Closed-form ω_body(t) (n, 3) of a torque-free asymmetric top, I1 < I2 < I3, by Jacobi
    elliptic functions (Landau & Lifshitz, *Mechanics*, §37), for M² > 2 E I2 and the
    phase with ω2(0) = 0, ω1(0) > 0, ω3(0) > 0 (M = |L|, E = T):
    ω1 = √((2EI3 − M²)/(I1(I3 − I1))) cn τ, ω2 = √((2EI3 − M²)/(I2(I3 − I2))) sn τ,
    ω3 = √((M² − 2EI1)/(I3(I3 − I1))) dn τ, τ = t √((I3 − I2)(M² − 2EI1)/(I1I2I3)),
    m = k² = (I2 − I1)(2EI3 − M²)/((I3 − I2)(M² − 2EI1))."""
    i1, i2, i3 = (float(v) for v in inertia)
    w1, w2, w3 = (float(v) for v in omega0_body)
    if not 0 < i1 < i2 < i3:
        raise ValueError(f"need 0 < I1 < I2 < I3, got {inertia!r}")
    m2 = (i1 * w1) ** 2 + (i2 * w2) ** 2 + (i3 * w3) ** 2
    two_e = i1 * w1**2 + i2 * w2**2 + i3 * w3**2
    if w2 != 0.0 or w1 <= 0.0 or w3 <= 0.0 or not m2 > two_e * i2:
        raise ValueError(f"closed form needs w2 = 0, w1 > 0, w3 > 0 and M^2 > 2 E I2, got {omega0_body!r}")
    tau = np.asarray(t, dtype=float) * math.sqrt((i3 - i2) * (m2 - two_e * i1) / (i1 * i2 * i3))
    k2 = (i2 - i1) * (two_e * i3 - m2) / ((i3 - i2) * (m2 - two_e * i1))
    sn, cn, dn, _ = ellipj(tau, k2)
    return np.stack([math.sqrt((two_e * i3 - m2) / (i1 * (i3 - i1))) * cn,
                     math.sqrt((two_e * i3 - m2) / (i2 * (i3 - i2))) * sn,
                     math.sqrt((m2 - two_e * i1) / (i3 * (i3 - i1))) * dn], axis=1)
