"""Stable time step of the current contacts: a per-body estimate of the largest step the
explicit integration can take with the stiffness and damping of the contacts it has now.

The Rayleigh step (:func:`beetdem.materials.rayleigh_time`) depends on the material only.
Under load the Hertz stiffnesses grow as √δ and a clump pressed into several neighbours
gathers many of them at long lever arms, so a step of 20 % of the Rayleigh time can become
unstable: the 2500-beet unloading column of the fourth unloading study (NOTES.md) blew up
from a rotational oscillation of one bottom beet that doubled its amplitude every few steps.

Per body b and per kind of motion (translation, rotation about the axis of the smallest
principal moment I_min), the contacts act as springs and dashpots in parallel, bounded
from above (after the global-stiffness estimate of Yade's GlobalStiffnessTimeStepper,
Šmilauer et al., *Yade documentation*, "DEM formulation: stability considerations", with
the dashpots added and each contact's partner free to move, :func:`stable_time_step`):

    k = max(Sn, St),  c = max(γn, γt)                                 (translation)
    kr = St |a|² + (Sn − St)⁺ |a × n|²,  cr = γt |a|² + (γn − γt)⁺ |a × n|²   (rotation)

with a = x_c − x_b the lever arm, n the contact normal and x⁺ = max(x, 0): a unit rotation
θ moves the contact point by θ × a, whose normal part θ·(a × n) loads the normal spring
and whose tangential part, of square |θ × a|² − (θ·(a × n))² ≤ |a|² − (θ·(a × n))², the
tangential one, so the stored energy is at most the bound above (for a sphere a ∥ n: its
normal force has no lever).  Sn = 2E*√(R*δ), St = 8G*√(R*δ) and γ = −2√(5/6) β √(S m*) are
the contact law's own stiffnesses and damping coefficients (m* the pair's reduced body mass,
a wall infinitely heavy).  A damped oscillator of natural frequency ω and damping ratio ζ integrated by the
central-difference (velocity-Verlet) scheme is stable
for dt < (2/ω)(√(1 + ζ²) − ζ) (Belytschko, Liu & Moran, *Nonlinear Finite Elements*,
2000, the central-difference method with damping).  The estimate is the smallest of these
over bodies and both motions.  It is conservative: on a beet sphere resting on steel at the
largest allowed step (tests/physics/test_engine_stability.py) a push decays wherever the
estimate allows the step down to 0.69 of it, and diverged below 0.58–0.64 of it; the
Simulation's guard (``simulation.MIN_STABILITY_RATIO`` = 0.67) is set from such runs.

The Simulation evaluates it at its health checks (every ``check_every`` steps), so a
contact that forms and ends between two checks — an impact of a few steps — is not seen;
impacts are covered by the Rayleigh-step rule, and a blow-up by the runaway-speed guard.
"""

import math

import numpy as np

from beetdem._jit import kernel
from beetdem.engine.contact_law import P_BETA, P_ESTAR, P_GSTAR
from beetdem.engine.rotation import cross

_SQRT_5_6 = math.sqrt(5.0 / 6.0)


@kernel
def _levers(sn, st, gn, gt, cpx, cpy, cpz, nx, ny, nz, pos, b):
    """Body b's rotational stiffness and damping of one contact about its centre:
    St |a|² + (Sn − St)⁺ |a × n|² and the same with γt, γn (module docstring)."""
    ax, ay, az = cpx - pos[b, 0], cpy - pos[b, 1], cpz - pos[b, 2]
    a2 = ax * ax + ay * ay + az * az
    mx, my, mz = cross(ax, ay, az, nx, ny, nz)
    an2 = mx * mx + my * my + mz * mz
    return st * a2 + max(sn - st, 0.0) * an2, gt * a2 + max(gn - gt, 0.0) * an2


@kernel
def _springs(delta, rstar, mstar, estar, gstar, beta):
    """(Sn, St, γn, γt) of one contact, as the contact law computes them."""
    sqrt_rd = math.sqrt(rstar * delta)
    sn = 2.0 * estar * sqrt_rd
    st = 8.0 * gstar * sqrt_rd
    return (sn, st, -2.0 * _SQRT_5_6 * beta * math.sqrt(sn * mstar),
            -2.0 * _SQRT_5_6 * beta * math.sqrt(st * mstar))


@kernel
def _unit(x, y, z):
    n = math.sqrt(x * x + y * y + z * z)
    if n == 0.0:
        return 0.0, 0.0, 0.0
    return x / n, y / n, z / n


@kernel
def _oscillator_step(kappa, eta):
    """Largest stable central-difference step [s] of ẍ + η ẋ + κ x = 0 (inf for κ = 0):
    (2/ω)(√(1 + ζ²) − ζ) with ω = √κ, ζ = η / (2ω)."""
    if kappa <= 0.0:
        return np.inf
    omega = math.sqrt(kappa)
    zeta = eta / (2.0 * omega)
    return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)


@kernel
def _min_inertia(inertia, b):
    return min(inertia[b, 0], min(inertia[b, 1], inertia[b, 2]))


@kernel
def stable_time_step(n_pairs, pair_i, pair_j, pair_delta, pair_cp, elem_pos, elem_radius, elem_body,
                     pos, mass, inertia, body_mat, pair_table, slot_n, slot_wall, slot_delta, slot_cp,
                     wall_mat):
    """(dt_stable [s], body): the smallest per-body stable step of the current contacts
    (module docstring) and the body that sets it (−1 and inf without contacts).

    Per body the sums are mass-normalised: κ = Σ k/m*, η = Σ c/m* for translation (m* the
    pair's reduced mass, the body's own mass against a wall) and κr = Σ (kr_b/I_b + kr_p/I_p),
    ηr likewise for rotation (I the smallest principal moments, the partner's term absent
    for a wall): each contact's oscillator with both its bodies free to move."""
    acc = np.zeros((pos.shape[0], 4))
    for p in range(n_pairs):
        delta = pair_delta[p]
        if delta <= 0.0:
            continue
        i, j = pair_i[p], pair_j[p]
        bi, bj = elem_body[i], elem_body[j]
        rstar = elem_radius[i] * elem_radius[j] / (elem_radius[i] + elem_radius[j])
        mstar = mass[bi] * mass[bj] / (mass[bi] + mass[bj])
        mi, mj = body_mat[bi], body_mat[bj]
        sn, st, gn, gt = _springs(delta, rstar, mstar, pair_table[mi, mj, P_ESTAR],
                                  pair_table[mi, mj, P_GSTAR], pair_table[mi, mj, P_BETA])
        cx, cy, cz = pair_cp[p, 0], pair_cp[p, 1], pair_cp[p, 2]
        nx, ny, nz = _unit(elem_pos[i, 0] - elem_pos[j, 0], elem_pos[i, 1] - elem_pos[j, 1],
                           elem_pos[i, 2] - elem_pos[j, 2])
        kri, cri = _levers(sn, st, gn, gt, cx, cy, cz, nx, ny, nz, pos, bi)
        krj, crj = _levers(sn, st, gn, gt, cx, cy, cz, nx, ny, nz, pos, bj)
        ii, ij = _min_inertia(inertia, bi), _min_inertia(inertia, bj)
        kt, ct = max(sn, st) / mstar, max(gn, gt) / mstar
        kr, cr = kri / ii + krj / ij, cri / ii + crj / ij
        for b in (bi, bj):
            acc[b, 0] += kt
            acc[b, 1] += ct
            acc[b, 2] += kr
            acc[b, 3] += cr
    for e in range(slot_n.shape[0]):
        b = elem_body[e]
        for s in range(slot_n[e]):
            mb, mw = body_mat[b], wall_mat[slot_wall[e, s]]
            sn, st, gn, gt = _springs(slot_delta[e, s], elem_radius[e], mass[b],
                                      pair_table[mb, mw, P_ESTAR], pair_table[mb, mw, P_GSTAR],
                                      pair_table[mb, mw, P_BETA])
            cx, cy, cz = slot_cp[e, s, 0], slot_cp[e, s, 1], slot_cp[e, s, 2]
            nx, ny, nz = _unit(elem_pos[e, 0] - cx, elem_pos[e, 1] - cy, elem_pos[e, 2] - cz)
            kr, cr = _levers(sn, st, gn, gt, cx, cy, cz, nx, ny, nz, pos, b)
            ib = _min_inertia(inertia, b)
            acc[b, 0] += max(sn, st) / mass[b]
            acc[b, 1] += max(gn, gt) / mass[b]
            acc[b, 2] += kr / ib
            acc[b, 3] += cr / ib
    best, body = np.inf, -1
    for b in range(pos.shape[0]):
        dt_b = min(_oscillator_step(acc[b, 0], acc[b, 1]), _oscillator_step(acc[b, 2], acc[b, 3]))
        if dt_b < best:
            best, body = dt_b, b
    return best, body
