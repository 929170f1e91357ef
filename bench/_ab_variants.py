"""Kernel variants for ``ab_kernels.py`` and ``hot_instructions.py`` (measurement only;
nothing in beetdem uses them).

* ``pair_forces_pf``: the engine's ``pair_forces`` with software prefetches (``llvm.prefetch``
  through :func:`prefetch_row`) of the partner element's rows 16 pairs ahead and of its
  body's rows 8 pairs ahead — bitwise identical, measured slower (bench/README.md, session 11).
"""

import math

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from beetdem._jit import kernel, prange
from beetdem.engine.contact_law import (P_BETA, P_ESTAR, P_ETA_R, P_GSTAR, P_MUR, P_MUS, P_ROLL,
                                        ROLL_CDT, ROLL_EPSD, contact_step)
from beetdem.engine.contacts import _mean_inertia, _point_velocity


@intrinsic
def prefetch_row(typingctx, arr, i):
    """Prefetch (read, high locality) the cache line of row i of a C-contiguous array."""
    def codegen(context, builder, sig, args):
        aryty, idxty = sig.args
        ary = context.make_array(aryty)(context, builder, args[0])
        strides = cgutils.unpack_tuple(builder, ary.strides, aryty.ndim)
        idx = context.cast(builder, args[1], idxty, types.intp)
        base = builder.ptrtoint(ary.data, cgutils.intp_t)
        addr = builder.add(base, builder.mul(idx, strides[0]))
        i8p = ir.IntType(8).as_pointer()
        ptr = builder.inttoptr(addr, i8p)
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, 'llvm.prefetch.p0')
        builder.call(fn, [ptr, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()
    return types.void(arr, i), codegen


@kernel(parallel=True)
def pair_forces_pf(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel_half, vel_pred,
                w_half, w_pred, mass, inertia, body_mat, pair_table, clip, dt, contact_torques,
                hist, rhist, out_force, out_torque, out_cp, out_roll, out_delta):
    """Hertz–Mindlin forces of every candidate element pair (force on element i).

    ``contact_torques`` False (allowed only when no interaction of the table is epsd, the
    one rolling model with a torque of its own and a rolling history): out_torque and
    rhist are then neither written nor needed — :func:`beetdem.engine.integrate.reduce_forces`
    skips the torques on the same condition — which saves six stores per pair.  The
    contacts' elastic energy is not stored here: :mod:`beetdem.engine.energy` computes it
    from the overlap and the history when asked.

    Element, body and material indices are read as unsigned (``np.uint64``): Numba
    then omits the negative-index wrap-around (a sign test and an add per array and
    index) from every gather; the indices and every floating-point operation are
    unchanged."""
    for p in prange(n_pairs):
        if p + 16 < n_pairs:
            jq = np.uint64(pair_j[p + 16])
            prefetch_row(elem_pos, jq)
            prefetch_row(elem_body, jq)
            prefetch_row(elem_radius, jq)
            bq = np.uint64(elem_body[np.uint64(pair_j[p + 8])])
            prefetch_row(pos, bq)
            prefetch_row(vel_half, bq)
            prefetch_row(vel_pred, bq)
            prefetch_row(w_half, bq)
            prefetch_row(w_pred, bq)
            prefetch_row(mass, bq)
            prefetch_row(body_mat, bq)
        i = np.uint64(pair_i[p])
        j = np.uint64(pair_j[p])
        rx = elem_pos[i, 0] - elem_pos[j, 0]
        ry = elem_pos[i, 1] - elem_pos[j, 1]
        rz = elem_pos[i, 2] - elem_pos[j, 2]
        rr = rx * rx + ry * ry + rz * rz
        reach = elem_radius[i] + elem_radius[j]
        # Clearly apart (by 5e-13 of the reach): the exact test below would say so too; this
        # one needs no square root, so the (unpredictable) branch resolves sooner.
        apart = rr > reach * reach * (1.0 + 1e-12)
        d = 0.0 if apart else math.sqrt(rr)
        delta = reach - d
        if apart or delta <= 0.0 or d == 0.0:
            hist[p, 3] = 0.0
            for c in range(3):
                hist[p, c] = 0.0
                out_force[p, c] = 0.0
                if contact_torques:
                    rhist[p, c] = 0.0
                    out_torque[p, c] = 0.0
            out_roll[p, 0] = 0.0
            out_roll[p, 1] = 0.0
            out_delta[p] = 0.0
            continue
        nx, ny, nz = rx / d, ry / d, rz / d
        a = elem_radius[i] - 0.5 * delta
        cpx, cpy, cpz = elem_pos[i, 0] - a * nx, elem_pos[i, 1] - a * ny, elem_pos[i, 2] - a * nz
        bi = np.uint64(elem_body[i])
        bj = np.uint64(elem_body[j])
        ux, uy, uz = _point_velocity(vel_half, w_half, pos, bi, cpx, cpy, cpz)
        qx, qy, qz = _point_velocity(vel_half, w_half, pos, bj, cpx, cpy, cpz)
        vx, vy, vz = _point_velocity(vel_pred, w_pred, pos, bi, cpx, cpy, cpz)
        sx, sy, sz = _point_velocity(vel_pred, w_pred, pos, bj, cpx, cpy, cpz)
        rstar = elem_radius[i] * elem_radius[j] / (elem_radius[i] + elem_radius[j])
        mstar = mass[bi] * mass[bj] / (mass[bi] + mass[bj])
        mi = np.uint64(body_mat[bi])
        mj = np.uint64(body_mat[bj])
        model = int(pair_table[mi, mj, P_ROLL])
        inertia_r = 0.0   # only the epsd rolling model reads it
        arm_i = 0.0       # only cdt reads the arms
        arm_j = 0.0
        if model == ROLL_EPSD:
            ii = _mean_inertia(inertia, bi)
            ij = _mean_inertia(inertia, bj)
            inertia_r = ii * ij / (ii + ij)
        elif model == ROLL_CDT:
            arm_i = math.sqrt((cpx - pos[bi, 0])**2 + (cpy - pos[bi, 1])**2 + (cpz - pos[bi, 2])**2)
            arm_j = math.sqrt((cpx - pos[bj, 0])**2 + (cpy - pos[bj, 1])**2 + (cpz - pos[bj, 2])**2)
        spin_n = 0.5 * ((w_half[bi, 0] + w_half[bj, 0]) * nx + (w_half[bi, 1] + w_half[bj, 1]) * ny
                        + (w_half[bi, 2] + w_half[bj, 2]) * nz)
        (fx, fy, fz, mx, my, mz, roll_i, roll_j, _,
         h0, h1, h2, h3, r0, r1, r2) = contact_step(
            (pair_table[mi, mj, P_ESTAR], pair_table[mi, mj, P_GSTAR],
             pair_table[mi, mj, P_BETA], pair_table[mi, mj, P_MUS], pair_table[mi, mj, P_MUR],
             pair_table[mi, mj, P_ETA_R]), model, clip, dt, nx, ny, nz, delta, rstar, mstar,
            inertia_r, ux - qx, uy - qy, uz - qz, vx - sx, vy - sy, vz - sz,
            w_half[bi, 0] - w_half[bj, 0], w_half[bi, 1] - w_half[bj, 1],
            w_half[bi, 2] - w_half[bj, 2], w_pred[bi, 0] - w_pred[bj, 0],
            w_pred[bi, 1] - w_pred[bj, 1], w_pred[bi, 2] - w_pred[bj, 2], spin_n,
            (hist[p, 0], hist[p, 1], hist[p, 2], hist[p, 3]), (rhist[p, 0], rhist[p, 1],
                                                                 rhist[p, 2]), arm_i, arm_j)
        hist[p, 0] = h0
        hist[p, 1] = h1
        hist[p, 2] = h2
        hist[p, 3] = h3
        if model == ROLL_EPSD:
            rhist[p, 0] = r0
            rhist[p, 1] = r1
            rhist[p, 2] = r2
        out_force[p, 0], out_force[p, 1], out_force[p, 2] = fx, fy, fz
        if contact_torques:
            out_torque[p, 0], out_torque[p, 1], out_torque[p, 2] = mx, my, mz
        out_cp[p, 0], out_cp[p, 1], out_cp[p, 2] = cpx, cpy, cpz
        out_roll[p, 0] = roll_i
        out_roll[p, 1] = roll_j
        out_delta[p] = delta
