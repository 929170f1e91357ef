#!/usr/bin/env python3
"""What the engine's hot kernels would cost written differently — measured, not guessed.

Experiments only: nothing here is used by beetdem, and ``beetdem/engine/`` is not
edited (another engineer owns it).  Each experiment times the engine's kernel
and a variant on the same data, in CPU time (``process_time``, so a loaded host
inflates both alike), and checks that the variant computes the same thing:

1. ``free_rotation`` (5-stage symplectic splitting, 10 sin/cos pairs) against
   the exact rotation of a spherical top (I1 = I2 = I3: the body turns about
   the constant ω = L/I by |ω|·dt — one sincos), per body;
2. ``_rolling_kick`` against the same impulse with ω̂ᵀI⁻¹ω̂ = 1/I for an
   isotropic body, per body;
3. ``pair_forces`` + the pair part of ``reduce_forces`` (per-pair outputs
   stored, then summed per body in a fixed order — race-free and
   thread-count independent) against a serial loop that adds each pair's force
   and torque to its two bodies at once (LIGGGHTS's half-list pattern: no
   per-pair force arrays, no second pass; deterministic only serially), same
   contact law (the engine's ``resolve_contact``);
4. the parts of ``pair_forces``: the geometry and the four contact-point
   velocities alone (``_pairs_geometry_only``), and the normal + tangential law
   with the elastic energy alone on the same overlaps (``_law_only``, fixed
   normal and relative velocities); the rest of ``pair_forces`` is arms,
   effective quantities, rolling, parameter look-up and the per-pair stores.

Usage::

    python3 bench/kernel_experiments.py /tmp/pile/settled_10000.txt
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _beetdem_pile as bp  # noqa: E402
from beetdem.engine.contact_law import (P_BETA, P_ESTAR, P_GSTAR, P_MUS, normal_hertz,  # noqa: E402
                                        resolve_contact, tangential_mindlin)
from beetdem.engine.integrate import _rolling_kick  # noqa: E402
from beetdem.engine.rotation import cross, free_rotation, quat_mul, world_omega  # noqa: E402

_JIT = dict(cache=False, fastmath=False, error_model="numpy")


@njit(**_JIT)
def _all_free_rotation(quat, angmom, inertia, out, dt):
    for b in range(quat.shape[0]):
        out[b, 0], out[b, 1], out[b, 2], out[b, 3] = free_rotation(
            quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3], angmom[b, 0], angmom[b, 1], angmom[b, 2],
            inertia[b, 0], inertia[b, 1], inertia[b, 2], dt)


@njit(**_JIT)
def _spherical_top(qw, qx, qy, qz, lx, ly, lz, i, dt):
    """Exact torque-free rotation of an isotropic body: q ← (cos θ/2, sin θ/2 ω̂) ⊗ q, θ = |L| dt / I."""
    lm = math.sqrt(lx * lx + ly * ly + lz * lz)
    if lm == 0.0:
        return qw, qx, qy, qz
    half = 0.5 * lm * dt / i
    s = math.sin(half) / lm
    return quat_mul(math.cos(half), s * lx, s * ly, s * lz, qw, qx, qy, qz)


@njit(**_JIT)
def _all_spherical_top(quat, angmom, inertia, out, dt):
    for b in range(quat.shape[0]):
        out[b, 0], out[b, 1], out[b, 2], out[b, 3] = _spherical_top(
            quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3], angmom[b, 0], angmom[b, 1], angmom[b, 2],
            inertia[b, 0], dt)


@njit(**_JIT)
def _all_rolling_kick(h, quat, angmom, inertia, omega_dir, roll):
    for b in range(quat.shape[0]):
        _rolling_kick(b, h, quat, angmom, inertia, omega_dir, roll)


@njit(**_JIT)
def _all_rolling_kick_isotropic(h, angmom, inertia, omega_dir, roll):
    """The same capped impulse −min(M_r h, |L|) ω̂ for I1 = I2 = I3 (ω ∥ L, ω̂ᵀI⁻¹ω̂ = 1/I)."""
    for b in range(angmom.shape[0]):
        m_r = roll[b]
        if m_r <= 0.0:
            continue
        lx, ly, lz = angmom[b, 0], angmom[b, 1], angmom[b, 2]
        lm = math.sqrt(lx * lx + ly * ly + lz * lz)
        if lm <= 0.0:
            continue
        dx, dy, dz = lx / lm, ly / lm, lz / lm
        omega_dir[b, 0], omega_dir[b, 1], omega_dir[b, 2] = dx, dy, dz
        j = min(m_r * h, lm)
        angmom[b, 0] -= j * dx
        angmom[b, 1] -= j * dy
        angmom[b, 2] -= j * dz


@njit(**_JIT)
def _pv(vel, omega, pos, b, px, py, pz):
    ox, oy, oz = cross(omega[b, 0], omega[b, 1], omega[b, 2], px - pos[b, 0], py - pos[b, 1], pz - pos[b, 2])
    return vel[b, 0] + ox, vel[b, 1] + oy, vel[b, 2] + oz


@njit(**_JIT)
def _pairs_accumulate(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel_half,
                      vel_pred, w_half, w_pred, mass, inertia, body_mat, pair_table, clip, dt,
                      hist, rhist, acc, roll):
    """The engine's pair loop with each contact added to its two bodies at once (serial)."""
    for b in range(acc.shape[0]):
        for c in range(6):
            acc[b, c] = 0.0
        roll[b] = 0.0
    for p in range(n_pairs):
        i = pair_i[p]
        j = pair_j[p]
        rx = elem_pos[i, 0] - elem_pos[j, 0]
        ry = elem_pos[i, 1] - elem_pos[j, 1]
        rz = elem_pos[i, 2] - elem_pos[j, 2]
        d = math.sqrt(rx * rx + ry * ry + rz * rz)
        delta = elem_radius[i] + elem_radius[j] - d
        if delta <= 0.0 or d == 0.0:
            hist[p, 3] = 0.0
            for c in range(3):
                hist[p, c] = 0.0
                rhist[p, c] = 0.0
            continue
        nx, ny, nz = rx / d, ry / d, rz / d
        a = elem_radius[i] - 0.5 * delta
        cpx, cpy, cpz = elem_pos[i, 0] - a * nx, elem_pos[i, 1] - a * ny, elem_pos[i, 2] - a * nz
        bi = elem_body[i]
        bj = elem_body[j]
        ux, uy, uz = _pv(vel_half, w_half, pos, bi, cpx, cpy, cpz)
        qx, qy, qz = _pv(vel_half, w_half, pos, bj, cpx, cpy, cpz)
        vx, vy, vz = _pv(vel_pred, w_pred, pos, bi, cpx, cpy, cpz)
        sx, sy, sz = _pv(vel_pred, w_pred, pos, bj, cpx, cpy, cpz)
        rstar = elem_radius[i] * elem_radius[j] / (elem_radius[i] + elem_radius[j])
        mstar = mass[bi] * mass[bj] / (mass[bi] + mass[bj])
        ii = (inertia[bi, 0] + inertia[bi, 1] + inertia[bi, 2]) / 3.0
        ij = (inertia[bj, 0] + inertia[bj, 1] + inertia[bj, 2]) / 3.0
        arm_i = math.sqrt((cpx - pos[bi, 0])**2 + (cpy - pos[bi, 1])**2 + (cpz - pos[bi, 2])**2)
        arm_j = math.sqrt((cpx - pos[bj, 0])**2 + (cpy - pos[bj, 1])**2 + (cpz - pos[bj, 2])**2)
        fx, fy, fz, mx, my, mz, roll_i, roll_j, energy = resolve_contact(
            pair_table[body_mat[bi], body_mat[bj]], clip, dt, nx, ny, nz, delta, rstar, mstar,
            ii * ij / (ii + ij), ux - qx, uy - qy, uz - qz, vx - sx, vy - sy, vz - sz,
            w_half[bi, 0] - w_half[bj, 0], w_half[bi, 1] - w_half[bj, 1],
            w_half[bi, 2] - w_half[bj, 2], w_pred[bi, 0] - w_pred[bj, 0],
            w_pred[bi, 1] - w_pred[bj, 1], w_pred[bi, 2] - w_pred[bj, 2],
            0.5 * ((w_half[bi, 0] + w_half[bj, 0]) * nx + (w_half[bi, 1] + w_half[bj, 1]) * ny
                   + (w_half[bi, 2] + w_half[bj, 2]) * nz),
            hist[p], rhist[p], arm_i, arm_j)
        ti = cross(cpx - pos[bi, 0], cpy - pos[bi, 1], cpz - pos[bi, 2], fx, fy, fz)
        tj = cross(cpx - pos[bj, 0], cpy - pos[bj, 1], cpz - pos[bj, 2], fx, fy, fz)
        acc[bi, 0] += fx
        acc[bi, 1] += fy
        acc[bi, 2] += fz
        acc[bj, 0] -= fx
        acc[bj, 1] -= fy
        acc[bj, 2] -= fz
        acc[bi, 3] += ti[0] + mx
        acc[bi, 4] += ti[1] + my
        acc[bi, 5] += ti[2] + mz
        acc[bj, 3] -= tj[0] + mx
        acc[bj, 4] -= tj[1] + my
        acc[bj, 5] -= tj[2] + mz
        roll[bi] += roll_i
        roll[bj] += roll_j


@njit(**_JIT)
def _pairs_geometry_only(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel_half,
                         vel_pred, w_half, w_pred, out, out_delta):
    for p in range(n_pairs):
        i = pair_i[p]
        j = pair_j[p]
        rx = elem_pos[i, 0] - elem_pos[j, 0]
        ry = elem_pos[i, 1] - elem_pos[j, 1]
        rz = elem_pos[i, 2] - elem_pos[j, 2]
        d = math.sqrt(rx * rx + ry * ry + rz * rz)
        delta = elem_radius[i] + elem_radius[j] - d
        if delta <= 0.0:
            out_delta[p] = 0.0
            continue
        nx, ny, nz = rx / d, ry / d, rz / d
        a = elem_radius[i] - 0.5 * delta
        cpx, cpy, cpz = elem_pos[i, 0] - a * nx, elem_pos[i, 1] - a * ny, elem_pos[i, 2] - a * nz
        bi = elem_body[i]
        bj = elem_body[j]
        ux, uy, uz = _pv(vel_half, w_half, pos, bi, cpx, cpy, cpz)
        qx, qy, qz = _pv(vel_half, w_half, pos, bj, cpx, cpy, cpz)
        vx, vy, vz = _pv(vel_pred, w_pred, pos, bi, cpx, cpy, cpz)
        sx, sy, sz = _pv(vel_pred, w_pred, pos, bj, cpx, cpy, cpz)
        out[p, 0] = ux - qx + vx - sx
        out[p, 1] = uy - qy + vy - sy
        out[p, 2] = uz - qz + vz - sz
        out_delta[p] = delta


@njit(**_JIT)
def _law_only(deltas, params, hist, dt):
    """Normal + tangential sub-models and the elastic energy on each overlap (fixed velocities)."""
    from_sum = 0.0
    for p in range(deltas.shape[0]):
        delta = deltas[p]
        if delta <= 0.0:
            continue
        fn, f_el, sn = normal_hertz(delta, -1e-3, 0.02, 0.1, params[P_ESTAR], params[P_BETA], False)
        fx, fy, fz, e_t = tangential_mindlin(0.0, 0.0, 1.0, 1e-3, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, hist[p],
                                             delta, 0.02, 0.1, params[P_GSTAR], params[P_BETA],
                                             params[P_MUS], fn, dt)
        from_sum += fx + fn + 8.0 / 15.0 * params[P_ESTAR] * math.sqrt(0.02) * delta**2.5 + e_t
    return from_sum


def _cpu_per_call(fn, args_fn, repeats: int) -> float:
    """Mean CPU seconds of ``fn(*args_fn())`` (arguments rebuilt untimed before each call)."""
    fn(*args_fn())
    total = 0.0
    for _ in range(repeats):
        args = args_fn()
        t0 = time.process_time()
        fn(*args)
        total += time.process_time() - t0
    return total / repeats


def run(pile: str, repeats: int, settle: int) -> dict:
    from beetdem.engine import contacts as _c
    from beetdem.engine import integrate as _i
    from beetdem.engine.simulation import Simulation

    sim = Simulation(bp.pile_scene(bp.read_xyzr(pile)), dt=bp.DT, skin=bp.SKIN, threads=1)
    sim.advance(settle)
    nb, n_pairs, dt = len(sim.mass), sim.n_pairs, sim.dt
    out = {"bodies": nb, "candidate_pairs": n_pairs, "repeats": repeats}

    # 1. rotation update
    q_a, q_b = np.zeros((nb, 4)), np.zeros((nb, 4))
    t_fr = _cpu_per_call(_all_free_rotation, lambda: (sim.quat, sim.angmom, sim.inertia, q_a, dt), repeats)
    t_st = _cpu_per_call(_all_spherical_top, lambda: (sim.quat, sim.angmom, sim.inertia, q_b, dt), repeats)
    same_rot = float(np.max(np.abs(np.abs(np.sum(q_a * q_b, axis=1)) - 1.0)))
    out["rotation_ns_per_body"] = {"free_rotation": 1e9 * t_fr / nb, "spherical_top": 1e9 * t_st / nb,
                                   "max_1_minus_abs_dot": same_rot}

    # 2. rolling kick (roll = the settled pile's current rolling torque magnitudes)
    roll = sim.roll.copy()
    def args_rk():  # noqa: E306
        return (0.5 * dt, sim.quat, sim.angmom.copy(), sim.inertia, np.zeros((nb, 3)), roll)
    def args_rki():  # noqa: E306
        return (0.5 * dt, sim.angmom.copy(), sim.inertia, np.zeros((nb, 3)), roll)
    t_rk = _cpu_per_call(_all_rolling_kick, args_rk, repeats)
    t_rki = _cpu_per_call(_all_rolling_kick_isotropic, args_rki, repeats)
    a1, a2 = args_rk(), args_rki()
    _all_rolling_kick(*a1)
    _all_rolling_kick_isotropic(*a2)
    scale = float(np.abs(sim.angmom).max()) or 1.0
    out["rolling_kick_ns_per_body"] = {"engine": 1e9 * t_rk / nb, "isotropic": 1e9 * t_rki / nb,
                                       "max_rel_diff_angmom": float(np.abs(a1[2] - a2[1]).max() / scale)}

    # 3. per-pair storage + fixed-order reduction vs direct accumulation
    B, E, P, W, S = sim._tuples()
    (pos, quat, vel, angmom, force, torque, rollb, mass, inertia, body_mat, body_elem_start,
     vel_pred, w_half, w_pred, omega, omega_dir) = B
    elem_body, elem_offset, elem_radius, elem_pos, elem_pos_build = E
    (row_start, pair_i, pair_j, hist, rhist, col_start, col_pair, p_force, p_torque, p_cp,
     p_roll, p_delta) = P
    slot_n0 = np.zeros_like(S[0])   # pairs only: no wall slots in the reduction
    hist0, rhist0 = hist.copy(), rhist.copy()

    def args_pf():
        return (n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half,
                w_pred, mass, inertia, body_mat, sim.pair_table, False, dt, False, hist0.copy(),
                rhist0.copy(), p_force, p_torque, p_cp, p_roll, p_delta)
    f_r, t_r, r_r = np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros(nb)
    zero_g = np.zeros(3)

    def args_rf():
        return (body_elem_start, pos, mass, zero_g, row_start, col_start, col_pair, p_force, p_torque,
                p_cp, p_roll, slot_n0, S[5], S[6], S[7], S[8], f_r, t_r, r_r)
    acc2, roll2 = np.zeros((nb, 6)), np.zeros(nb)

    def args_acc():
        return (n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half,
                w_pred, mass, inertia, body_mat, sim.pair_table, False, dt, hist0.copy(), rhist0.copy(),
                acc2, roll2)
    t_pf = _cpu_per_call(_c.pair_forces, args_pf, repeats)
    t_rf = _cpu_per_call(_i.reduce_forces, args_rf, repeats)
    t_acc = _cpu_per_call(_pairs_accumulate, args_acc, repeats)
    _c.pair_forces(*args_pf())
    _i.reduce_forces(*args_rf())
    _pairs_accumulate(*args_acc())
    fscale = float(np.abs(f_r).max()) or 1.0
    out["pairs_us_per_step"] = {
        "engine_pair_forces": 1e6 * t_pf, "engine_reduce_forces_pairs_only": 1e6 * t_rf,
        "engine_total": 1e6 * (t_pf + t_rf), "direct_accumulation": 1e6 * t_acc,
        "max_rel_diff_force": float(np.abs(f_r - acc2[:, :3]).max() / fscale),
        "ns_per_candidate_pair_engine": 1e9 * (t_pf + t_rf) / n_pairs,
        "ns_per_candidate_pair_direct": 1e9 * t_acc / n_pairs}
    # 4. parts of pair_forces
    g_out, g_delta = np.zeros((n_pairs, 3)), np.zeros(n_pairs)
    t_geo = _cpu_per_call(_pairs_geometry_only, lambda: (n_pairs, pair_i, pair_j, elem_pos, elem_radius,
                                                          elem_body, pos, vel, vel_pred, w_half, w_pred,
                                                          g_out, g_delta), repeats)
    t_law = _cpu_per_call(_law_only, lambda: (g_delta, sim.pair_table[0, 0], np.zeros((n_pairs, 4)), dt),
                          repeats)
    out["pair_forces_parts_us"] = {"geometry_and_point_velocities": 1e6 * t_geo,
                                   "normal_tangential_energy": 1e6 * t_law,
                                   "rest": 1e6 * (t_pf - t_geo - t_law),
                                   "touching": int(np.count_nonzero(g_delta > 0))}
    out["loadavg"] = list(os.getloadavg())
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pile", help="x y z r file, e.g. settled_10000.txt of pile_benchmark.py")
    p.add_argument("--repeats", type=int, default=50)
    p.add_argument("--settle", type=int, default=300)
    a = p.parse_args(argv)
    if a.repeats <= 0 or a.settle < 1:
        p.error("--repeats must be positive and --settle >= 1")
    r = run(a.pile, a.repeats, a.settle)
    print(f"{r['bodies']} bodies, {r['candidate_pairs']} candidate pairs, CPU time, mean of {r['repeats']} "
          f"calls; load {r['loadavg']}")
    rot = r["rotation_ns_per_body"]
    print(f"  rotation   free_rotation {rot['free_rotation']:6.1f} ns/body   spherical top "
          f"{rot['spherical_top']:6.1f} ns/body   (max |1-|q1.q2|| = {rot['max_1_minus_abs_dot']:.1e})")
    rk = r["rolling_kick_ns_per_body"]
    print(f"  rolling    engine        {rk['engine']:6.1f} ns/body   isotropic     {rk['isotropic']:6.1f} "
          f"ns/body   (max rel. diff of L {rk['max_rel_diff_angmom']:.1e})")
    pp = r["pairs_us_per_step"]
    print(f"  pairs      pair_forces {pp['engine_pair_forces']:.0f} µs + reduce (pairs) "
          f"{pp['engine_reduce_forces_pairs_only']:.0f} µs = {pp['engine_total']:.0f} µs "
          f"({pp['ns_per_candidate_pair_engine']:.1f} ns/pair);  direct accumulation "
          f"{pp['direct_accumulation']:.0f} µs ({pp['ns_per_candidate_pair_direct']:.1f} ns/pair); "
          f"max rel. diff of body forces {pp['max_rel_diff_force']:.1e}")
    pa = r["pair_forces_parts_us"]
    print(f"  pair_forces parts ({pa['touching']} touching): geometry + 4 point velocities "
          f"{pa['geometry_and_point_velocities']:.0f} µs, normal + tangential + energy "
          f"{pa['normal_tangential_energy']:.0f} µs, rest (arms, m*, R*, rolling, look-up, stores) "
          f"{pa['rest']:.0f} µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
