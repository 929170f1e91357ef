#!/usr/bin/env python3
"""A/B of one step kernel against a variant, in CPU time on the same settled-pile state.

The engine's kernel ("base") and a variant from ``bench/_ab_variants.py`` (``--variant``,
default the kernel's own name) are called on copies of the same state (the pile of
``pile_benchmark.py`` after ``--settle`` steps); every state array they leave behind is
compared bytewise (wall_forces' per-thread scratch rows cand_f, cand_i, new_f, new_i
excepted), then each is timed in ``process_time`` over ``--calls`` calls, base and variant
alternated ``--rounds`` times from the same restored state.  Repeated calls see a warmer
cache than the fused step does.  Prints the µs per call of every round.

Usage::

    python3 bench/ab_kernels.py /tmp/bench-pile/settled_10000.txt pair_forces --variant pair_forces_pf
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _beetdem_pile as bp  # noqa: E402


def _state(sim):
    """Flat list of every state array of ``sim`` (views into the simulation's own)."""
    B, E, P, W, S = sim._tuples()
    return [a for t in (B, E, P, W, S) for a in t if isinstance(a, np.ndarray)]


def _snapshot(sim):
    return [a.copy() for a in _state(sim)]


def _restore(sim, snap):
    for a, s in zip(_state(sim), snap):
        a[...] = s


def _args(sim, name):
    """The kernel's arguments, as engine/step.py passes them."""
    from beetdem.engine.step import _any_epsd
    B, E, P, W, S = sim._tuples()
    (pos, quat, vel, angmom, force, torque, roll, mass, inertia, body_mat, body_elem_start,
     vel_pred, w_half, w_pred, omega, omega_dir) = B
    elem_body, elem_offset, elem_radius, elem_pos, elem_pos_build = E
    (row_start, pair_i, pair_j, hist, rhist, col_start, col_pair, p_force, p_torque, p_cp,
     p_roll, p_delta) = P
    (kind, wmat, geom_ref, motion, tri_start, tri_ref, tri_vert, tri_edge, tri_key, edge_tris,
     edge_verts, edge_key, vert_key, vert_tri_start, vert_tris, geom_cur, kin, tri_cur) = W
    (slot_n, slot_key, slot_wall, slot_hist, slot_rhist, slot_force, slot_torque, slot_cp,
     slot_roll, slot_delta, cand_f, cand_i, new_f, new_i, overflow, wc_n, wc_wall,
     wc_tri, wc_tau, wall_speed) = S
    dt, g, clip, table = sim.dt, sim.gravity, sim.clip_normal, sim.pair_table
    ct = bool(_any_epsd(table))
    if name == "wall_forces":
        return (elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half, w_pred, mass,
                inertia, body_mat, table, clip, dt, ct, kind, wmat, geom_cur, kin, tri_start,
                tri_cur, tri_vert, tri_edge, tri_key, edge_tris, edge_verts, edge_key,
                vert_key, vert_tri_start, vert_tris, slot_n, slot_key, slot_wall, slot_hist,
                slot_rhist, slot_force, slot_torque, slot_cp, slot_roll, slot_delta,
                cand_f, cand_i, new_f, new_i, overflow, wc_n, wc_wall, wc_tri)
    if name == "reduce_forces":
        return (body_elem_start, pos, mass, g, row_start, col_start, col_pair, p_force,
                p_torque, p_cp, p_roll, slot_n, slot_force, slot_torque, slot_cp, slot_roll,
                force, torque, roll, ct)
    if name == "pair_forces":
        return (int(sim._counters[1]), pair_i, pair_j, elem_pos, elem_radius, elem_body, pos,
                vel, vel_pred, w_half, w_pred, mass, inertia, body_mat, table, clip, dt, ct,
                hist, rhist, p_force, p_torque, p_cp, p_roll, p_delta)
    if name == "kick_drift":
        return (dt, pos, quat, vel, angmom, force, torque, roll, mass, inertia, vel_pred,
                w_half, w_pred, omega_dir)
    if name == "kick":
        return (dt, vel, angmom, quat, force, torque, roll, mass, inertia, omega, omega_dir)
    raise ValueError(name)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pile")
    p.add_argument("kernel")
    p.add_argument("--variant", default=None, help="name in _ab_variants (default: the kernel's)")
    p.add_argument("--settle", type=int, default=200)
    p.add_argument("--calls", type=int, default=100)
    p.add_argument("--rounds", type=int, default=5)
    a = p.parse_args(argv)
    import numba

    import _ab_variants as V
    from beetdem.engine import contacts, integrate
    from beetdem.engine.simulation import Simulation
    numba.set_num_threads(1)
    sim = Simulation(bp.pile_scene(bp.read_xyzr(a.pile)), dt=bp.DT, skin=bp.SKIN, threads=1)
    sim.advance(1 + a.settle)
    base = getattr(contacts, a.kernel, None) or getattr(integrate, a.kernel)
    var = getattr(V, a.variant or a.kernel)
    snap = _snapshot(sim)
    base(*_args(sim, a.kernel))
    out_base = _snapshot(sim)
    _restore(sim, snap)
    var(*_args(sim, a.kernel))
    out_var = _snapshot(sim)
    scratch = {id(x) for x in sim._tuples()[4][10:14]}   # cand_f, cand_i, new_f, new_i
    names = [k for k, x in enumerate(_state(sim)) if id(x) in scratch]
    bad = [k for k, (x, y) in enumerate(zip(out_base, out_var))
           if x.tobytes() != y.tobytes() and k not in names]
    print(f"{a.kernel}: outputs {'bitwise identical' if not bad else f'DIFFER in arrays {bad}'}")
    _restore(sim, snap)
    res = {"base": [], "variant": []}
    for _ in range(a.rounds):
        for label, f in (("base", base), ("variant", var)):
            args = _args(sim, a.kernel)
            t = time.process_time()
            for _ in range(a.calls):
                f(*args)
            res[label].append(1e6 * (time.process_time() - t) / a.calls)
            _restore(sim, snap)
    for label, v in res.items():
        print(f"  {label:<8} µs/call " + " ".join(f"{x:7.1f}" for x in v)
              + f"   min {min(v):7.1f} median {np.median(v):7.1f}")
    print(f"  load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
