"""Contact law: Hertz–Mindlin (no slip) normal and tangential forces and rolling friction.

Composed in one place, :func:`resolve_contact`, from three sub-models with one
signature each (the LIGGGHTS pattern ``hertz tangential history rolling_friction``):

* normal  — Hertz spring with Tsuji-style damping, exactly as the EDEM help
  page "The Hertz-Mindlin (no slip) Model" states it:
  Fn = 4/3 E* √R* δ^{3/2};  Fn^d = −2 √(5/6) β √(Sn m*) vn,  Sn = 2 E* √(R* δ),
  β = ln e / √(ln² e + π²).
* tangential — Mindlin no-slip spring with history: Ft = −St δt, St = 8 G* √(R* δ),
  Ft^d = −2 √(5/6) β √(St m*) vt, Coulomb |Ft| ≤ μs |Fn| with the history scaled
  back on sliding (LAMMPS/LIGGGHTS ``tangential history``).  Beyond the EDEM help
  (which states only Ft = −St δt): the history turns with the pair's spin about n,
  is shortened by St_old/St when St rises (no force jump, no energy from a growing
  overlap; Di Renzo & Di Maio 2005, Thornton et al. 2011), and the Coulomb reset
  never lengthens it — see :func:`tangential_mindlin`.
* rolling — ``cdt`` (EDEM standard, type A, Sakaguchi 1993): τ_i = −μr |Fn| R_i ω̂_i,
  applied per body by the integrator (:mod:`beetdem.engine.integrate`) so that it
  can never reverse a spin within one step; ``epsd`` (type C, Ai et al. 2011,
  LIGGGHTS ``epsd``): rolling spring kr = 2.25 Sn μr² R*², torque capped at
  μr R* |Fn|, viscous damping Cr = 2 ηr √(Ir kr) while below the cap.

The total normal force is not clipped at zero by default (EDEM and LIGGGHTS
default; then a Hertzian impact returns the input restitution exactly); with
``clip`` it is, which raises the achieved restitution, markedly for small e.

Effective quantities (EDEM): 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2, 1/G* = (2−ν1)/G1 +
(2−ν2)/G2, 1/R* = 1/R1 + 1/R2 (a wall has R = ∞), m* = m1 m2/(m1 + m2) with body
masses (a wall has m = ∞).
"""

import math

import numpy as np


from beetdem._jit import kernel
from beetdem.materials import ROLLING_MODELS, Interaction, Material

ROLL_NONE, ROLL_CDT, ROLL_EPSD = 0, 1, 2
_ROLL_CODE = {"none": ROLL_NONE, "cdt": ROLL_CDT, "epsd": ROLL_EPSD}
assert set(_ROLL_CODE) == set(ROLLING_MODELS)

# Columns of the per-material-pair parameter table (built once at set-up).
P_ESTAR, P_GSTAR, P_BETA, P_MUS, P_MUR, P_ROLL, P_ETA_R = range(7)
N_PAIR_PARAMS = 7


# The per-contact law is inlined into its callers (pair_forces, wall_forces) at the
# Numba-IR level: as separate LLVM functions they were called once per contact with
# ~50 stack arguments and an NRT incref/decref pair for each array view passed
# (params, hist, rhist); inlining changes no floating-point operation.
_inlined_kernel = kernel(inline=True)


def damping_ratio_beta(restitution: float) -> float:
    """β = ln e / √(ln² e + π²)  (≤ 0; 0 for e = 1)."""
    ln_e = math.log(restitution)
    return ln_e / math.sqrt(ln_e * ln_e + math.pi * math.pi)


def pair_parameter_table(materials: list[Material],
                         interactions: dict[tuple[str, str], Interaction]) -> np.ndarray:
    """Mix per-material properties and per-pair interactions into a (nm, nm, 7) table.

    Every pair of materials that can meet must have an :class:`Interaction`;
    the key order does not matter.
    """
    nm = len(materials)
    table = np.full((nm, nm, N_PAIR_PARAMS), np.nan)
    for a, ma in enumerate(materials):
        for b, mb in enumerate(materials):
            inter = interactions.get((ma.name, mb.name)) or interactions.get((mb.name, ma.name))
            if inter is None:
                continue
            e_star = 1.0 / ((1 - ma.poisson_ratio**2) / ma.youngs_modulus
                            + (1 - mb.poisson_ratio**2) / mb.youngs_modulus)
            g_star = 1.0 / ((2 - ma.poisson_ratio) / ma.shear_modulus
                            + (2 - mb.poisson_ratio) / mb.shear_modulus)
            table[a, b] = (e_star, g_star, damping_ratio_beta(inter.restitution),
                           inter.static_friction, inter.rolling_friction,
                           _ROLL_CODE[inter.rolling_model], inter.rolling_damping)
    return table


@kernel
def normal_hertz(delta, vn, rstar, mstar, estar, beta, clip):
    """Total normal force along n (positive = repulsive) and normal stiffness Sn.

    vn is the normal relative velocity (v_i − v_j)·n, negative while approaching.
    """
    return _normal_hertz(delta, math.sqrt(rstar * delta), vn, mstar, estar, beta, clip)


@_inlined_kernel
def _normal_hertz(delta, sqrt_rd, vn, mstar, estar, beta, clip):
    """:func:`normal_hertz` with √(R* δ) given (shared with the tangential stiffness)."""
    f_elastic = 4.0 / 3.0 * estar * sqrt_rd * delta
    sn = 2.0 * estar * sqrt_rd
    gamma_n = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(sn * mstar)
    fn = f_elastic - gamma_n * vn
    if clip and fn < 0.0:
        fn = 0.0
    return fn, f_elastic, sn


@kernel
def tangential_mindlin(nx, ny, nz, vtx, vty, vtz, utx, uty, utz, spin_n, hist, delta, rstar,
                       mstar, gstar, beta, mu_s, fn_total, dt):
    """Tangential force with a history spring (see :func:`_tangential_mindlin`)."""
    return _tangential_mindlin(nx, ny, nz, vtx, vty, vtz, utx, uty, utz, spin_n, hist,
                               math.sqrt(rstar * delta), mstar, gstar, beta, mu_s, fn_total, dt)


@_inlined_kernel
def _tangential_mindlin(nx, ny, nz, vtx, vty, vtz, utx, uty, utz, spin_n, hist, sqrt_rd,
                        mstar, gstar, beta, mu_s, fn_total, dt):
    """:func:`_tangential_step` on the history array ``hist`` (4 floats), updated in place.
    Returns (ftx, fty, ftz, elastic_energy)."""
    fx, fy, fz, energy, hx, hy, hz, st = _tangential_step(
        nx, ny, nz, vtx, vty, vtz, utx, uty, utz, spin_n, hist[0], hist[1], hist[2], hist[3],
        sqrt_rd, mstar, gstar, beta, mu_s, fn_total, dt)
    hist[0] = hx
    hist[1] = hy
    hist[2] = hz
    hist[3] = st
    return fx, fy, fz, energy


@_inlined_kernel
def _tangential_step(nx, ny, nz, vtx, vty, vtz, utx, uty, utz, spin_n, hx, hy, hz, st_old,
                     sqrt_rd, mstar, gstar, beta, mu_s, fn_total, dt):
    """Tangential force (3-vector) with a history spring: one step of the spring.

    The history (hx, hy, hz, st_old) holds the tangential displacement δt [m] and the
    tangential stiffness St [N/m] of the step that stored it (0 for a new contact);
    the updated history is returned (scalars in and out, so that the per-pair loop
    creates no array views).

    ``hist`` holds the tangential displacement δt [m] in hist[0:3] and the
    tangential stiffness St [N/m] of the step that stored it in hist[3]
    (0 for a new contact).  One step:

    1. carry δt into the current tangent plane: project it onto the plane and
       restore its magnitude, then rotate it about n by the pair's mean spin,
       δt ← R_n(spin_n·dt) δt with spin_n = ½(ω_i + ω_j)·n [rad/s] (a wall
       contributes its own angular velocity), so that the spring follows a rigid
       rotation of the pair (objectivity; Thornton et al. 2011, §2.3;
       Luding 2008, Granul. Matter 10:235);
    2. if the stiffness rose since the stored step (St > St_old, the overlap grew),
       shorten δt by St_old/St so that the spring force St·δt does not jump; if it
       fell, keep δt, so the force falls with the contact area (Di Renzo & Di Maio
       2005, Chem. Eng. Sci. 60:1303; Thornton et al. 2011, Powder Technol.
       210:189, "loading" vs "unloading" of the tangential spring).  The plain total
       form Ft = −St(δn)·δt of the EDEM help would instead create the energy
       ½|δt|²·ΔSt without work whenever the overlap grows under a loaded spring;
    3. increment δt by u_t·dt with u_t the mid-step tangential velocity; v_t
       (end-of-step prediction) drives the dashpot;
    4. the trial force −St δt − γt v_t (spring plus dashpot) is compared with μs|Fn|;
       on sliding it is scaled to μs|Fn| and the spring is reset towards δt = −Ft/St
       (the spring alone carrying the capped force) but never lengthened: if
       |Ft|/St exceeds the trial |δt| (the dashpot makes up part of the cap, as at
       the start of a frictional impact) δt keeps its trial length and only takes
       the direction of −Ft.  A reset that lengthened the spring would store
       energy that no force did work for.

    (LAMMPS instead keeps the dashpot in the spring, δt = −(Ft + γt v_t)/St; where the
    dashpot exceeds μs|Fn|, as at the start of every impact, that spring points the wrong
    way and the next steps' friction pushes along the slip — gross-sliding impacts then
    lose ~15 % of μ∫|Fn| dt.)
    Returns (ftx, fty, ftz, elastic_energy, hx, hy, hz, st) with elastic energy
    ½ St |δt|² [J] and the new history.
    """
    mag0 = math.sqrt(hx * hx + hy * hy + hz * hz)
    dn = hx * nx + hy * ny + hz * nz
    hx -= dn * nx
    hy -= dn * ny
    hz -= dn * nz
    mag1 = math.sqrt(hx * hx + hy * hy + hz * hz)
    if mag1 > 0.0:
        s = mag0 / mag1
        hx *= s
        hy *= s
        hz *= s
        ang = spin_n * dt
        if ang != 0.0:  # Rodrigues for a vector normal to the axis: h cos a + (n × h) sin a
            ca = math.cos(ang)
            sa = math.sin(ang)
            cx = ny * hz - nz * hy
            cy = nz * hx - nx * hz
            cz = nx * hy - ny * hx
            hx = hx * ca + cx * sa
            hy = hy * ca + cy * sa
            hz = hz * ca + cz * sa
    st = 8.0 * gstar * sqrt_rd
    if st_old > 0.0 and st > st_old:  # loading: keep the spring force, not the displacement
        s = st_old / st
        hx *= s
        hy *= s
        hz *= s
    hx += utx * dt
    hy += uty * dt
    hz += utz * dt
    gamma_t = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(st * mstar)
    fx = -st * hx - gamma_t * vtx
    fy = -st * hy - gamma_t * vty
    fz = -st * hz - gamma_t * vtz
    fmag = math.sqrt(fx * fx + fy * fy + fz * fz)
    fmax = mu_s * abs(fn_total)
    if fmag > fmax:
        ratio = fmax / fmag
        fx *= ratio
        fy *= ratio
        fz *= ratio
        if st > 0.0:  # the spring alone carries the capped force, but is never lengthened
            trial = math.sqrt(hx * hx + hy * hy + hz * hz)
            reset = fmax / st
            s = -1.0 / st
            if reset > trial:
                s *= trial / reset
            hx = s * fx
            hy = s * fy
            hz = s * fz
    energy = 0.5 * st * (hx * hx + hy * hy + hz * hz)
    return fx, fy, fz, energy, hx, hy, hz, st


@_inlined_kernel
def elastic_energy(estar, rstar, delta, hx, hy, hz, st):
    """Energy stored in one contact [J]: the Hertz spring's 8/15 E* √R* δ^{5/2} = (2/5) Fn_el δ
    plus the tangential spring's ½ St |δt|², for the overlap δ [m], the history δt = (hx, hy,
    hz) [m] and stiffness St [N/m] a step left behind — the expressions of :func:`contact_step`
    in the same order, so the value is bitwise the one it returns."""
    f_el = 4.0 / 3.0 * estar * math.sqrt(rstar * delta) * delta
    return 0.4 * f_el * delta + 0.5 * st * (hx * hx + hy * hy + hz * hz)


@_inlined_kernel
def rolling_epsd(nx, ny, nz, wx, wy, wz, px, py, pz, rhist, sn, rstar, mu_r, eta_r,
                 inertia_r, fn_total, dt):
    """:func:`_rolling_epsd_step` on the rolling history array ``rhist`` (3 floats),
    updated in place.  Returns (mx, my, mz)."""
    mx, my, mz, hx, hy, hz = _rolling_epsd_step(nx, ny, nz, wx, wy, wz, px, py, pz, rhist[0],
                                                rhist[1], rhist[2], sn, rstar, mu_r, eta_r,
                                                inertia_r, fn_total, dt)
    rhist[0] = hx
    rhist[1] = hy
    rhist[2] = hz
    return mx, my, mz


@_inlined_kernel
def _rolling_epsd_step(nx, ny, nz, wx, wy, wz, px, py, pz, hx, hy, hz, sn, rstar, mu_r, eta_r,
                       inertia_r, fn_total, dt):
    """Type C elastic–plastic spring–dashpot rolling torque on body i (Ai et al. 2011).

    w: mid-step relative angular velocity ω_i − ω_j; p: its end-of-step
    prediction (for the dashpot).  (hx, hy, hz) is the rolling spring's angle
    vector [rad], kept in the tangent plane.  kr = 2.25 Sn μr² R*², |M| ≤ μr R* |Fn|.
    Returns (mx, my, mz, hx, hy, hz): the torque and the new angle vector.
    """
    wn = wx * nx + wy * ny + wz * nz
    wx -= wn * nx
    wy -= wn * ny
    wz -= wn * nz
    pn = px * nx + py * ny + pz * nz
    px -= pn * nx
    py -= pn * ny
    pz -= pn * nz
    dn = hx * nx + hy * ny + hz * nz
    hx = hx - dn * nx + wx * dt
    hy = hy - dn * ny + wy * dt
    hz = hz - dn * nz + wz * dt
    kr = 2.25 * sn * mu_r * mu_r * rstar * rstar
    mx = -kr * hx
    my = -kr * hy
    mz = -kr * hz
    mmax = mu_r * rstar * abs(fn_total)
    mmag = math.sqrt(mx * mx + my * my + mz * mz)
    if mmag > mmax:
        s = mmax / mmag
        mx *= s
        my *= s
        mz *= s
        if kr > 0.0:
            hx = -mx / kr
            hy = -my / kr
            hz = -mz / kr
    else:
        cr = 2.0 * eta_r * math.sqrt(inertia_r * kr)
        mx -= cr * px
        my -= cr * py
        mz -= cr * pz
    return mx, my, mz, hx, hy, hz


@_inlined_kernel
def resolve_contact(params, clip, dt, nx, ny, nz, delta, rstar, mstar, inertia_r,
                    uhx, uhy, uhz, vpx, vpy, vpz, whx, why, whz, wpx, wpy, wpz, spin_n,
                    hist, rhist, arm_i, arm_j):
    """The one compositor: normal, then tangential, then rolling sub-model.

    params: one row of the pair table; n points from partner j to body i;
    uh* / vp*: relative velocity of i's contact point w.r.t. j's, mid-step and
    predicted end-of-step; wh* / wp*: the same for relative angular
    velocity; spin_n: the pair's mean spin about n, ½(ω_i + ω_j)·n [rad/s] (a wall
    counts with its own angular velocity), which turns the tangential spring;
    hist: δt and the stiffness that stored it (4 floats), rhist: the epsd rolling
    spring's angle (3 floats), both updated in place.  arm_i / arm_j:
    distance contact point → centre of mass of each body (arm_j = 0 for a wall).
    Returns (fx, fy, fz, mx, my, mz, roll_i, roll_j, energy): force on i, epsd
    rolling torque on i (j gets −M), cdt rolling torque magnitudes of each body,
    elastic energy stored in the contact.  (:func:`contact_step` with the parameter
    row and the history arrays unpacked.)
    """
    model = int(params[P_ROLL])
    (fx, fy, fz, mx, my, mz, roll_i, roll_j, energy, h0, h1, h2, h3, r0, r1, r2) = contact_step(
        (params[P_ESTAR], params[P_GSTAR], params[P_BETA], params[P_MUS], params[P_MUR],
         params[P_ETA_R]), model, clip, dt, nx, ny, nz, delta, rstar, mstar, inertia_r,
        uhx, uhy, uhz, vpx, vpy, vpz, whx, why, whz, wpx, wpy, wpz, spin_n,
        (hist[0], hist[1], hist[2], hist[3]), (rhist[0], rhist[1], rhist[2]), arm_i, arm_j)
    hist[0] = h0
    hist[1] = h1
    hist[2] = h2
    hist[3] = h3
    if model == ROLL_EPSD:
        rhist[0] = r0
        rhist[1] = r1
        rhist[2] = r2
    return fx, fy, fz, mx, my, mz, roll_i, roll_j, energy


@_inlined_kernel
def contact_step(par, model, clip, dt, nx, ny, nz, delta, rstar, mstar, inertia_r,
                 uhx, uhy, uhz, vpx, vpy, vpz, whx, why, whz, wpx, wpy, wpz, spin_n,
                 hist, rhist, arm_i, arm_j):
    """:func:`resolve_contact` on scalars and tuples: par = the pair-table entries
    (E*, G*, β, μs, μr, ηr), model = the rolling model code, hist = the tangential
    history (h0, h1, h2) = δt [m] and h3 = St of the step that stored it [N/m],
    rhist = the epsd rolling angle (r0, r1, r2) [rad].  (Fewer than 30 arguments:
    CPython passes longer calls as *args, which Numba cannot inline.)

    Returns (fx, fy, fz, mx, my, mz, roll_i, roll_j, energy, h0, h1, h2, h3, r0, r1, r2):
    the outputs of :func:`resolve_contact` and the new history (the rolling angle is
    returned unchanged unless the model is epsd).  The kernels' per-contact loops call
    this form so that they create no array views (each view cost an NRT reference
    count increment and decrement per contact).
    """
    estar, gstar, beta, mu_s, mu_r, eta_r = par
    h0, h1, h2, h3 = hist
    r0, r1, r2 = rhist
    vn_p = vpx * nx + vpy * ny + vpz * nz
    sqrt_rd = math.sqrt(rstar * delta)
    fn, f_el, sn = _normal_hertz(delta, sqrt_rd, vn_p, mstar, estar, beta, clip)
    un_h = uhx * nx + uhy * ny + uhz * nz
    ftx, fty, ftz, e_t, h0, h1, h2, h3 = _tangential_step(
        nx, ny, nz, vpx - vn_p * nx, vpy - vn_p * ny, vpz - vn_p * nz,
        uhx - un_h * nx, uhy - un_h * ny, uhz - un_h * nz, spin_n, h0, h1, h2, h3, sqrt_rd,
        mstar, gstar, beta, mu_s, fn, dt)
    mx = 0.0
    my = 0.0
    mz = 0.0
    roll_i = 0.0
    roll_j = 0.0
    if model == ROLL_CDT:
        roll_i = mu_r * abs(fn) * arm_i
        roll_j = mu_r * abs(fn) * arm_j
    elif model == ROLL_EPSD:
        mx, my, mz, r0, r1, r2 = _rolling_epsd_step(nx, ny, nz, whx, why, whz, wpx, wpy, wpz,
                                                    r0, r1, r2, sn, rstar, mu_r, eta_r,
                                                    inertia_r, fn, dt)
    energy = 0.4 * f_el * delta + e_t   # 8/15 E* √R* δ^{5/2} = (2/5) Fn_el δ
    return (fn * nx + ftx, fn * ny + fty, fn * nz + ftz, mx, my, mz, roll_i, roll_j, energy,
            h0, h1, h2, h3, r0, r1, r2)
