#!/usr/bin/env python3
"""Where one beetdem time step spends its time: each kernel of ``engine/step.py`` timed alone.

Builds the settled-pile scene of ``_beetdem_pile`` (or any ``x y z r`` file),
settles it briefly, then repeats the kernels of one step in the order of
``step.advance`` — kick_drift, update_wall_pose, element_positions, [build_pairs],
pair_forces, wall_forces, reduce_forces, kick — each called from Python and
timed with ``perf_counter`` over ``--steps`` steps (the per-call Python
dispatch, ~1–3 µs, is included and reported as ``empty_call``).  The state
really advances, so the figures are those of the settled pile.  A final
``advance(n)`` of the same length gives the fused in-kernel step for
comparison (the sum of the parts minus it is the dispatch overhead of calling
kernels one by one).  Also times ``build_pairs`` alone (one forced rebuild),
and a serial re-implementation of nothing: the engine is not edited here.

Usage::

    python3 bench/profile_step.py /tmp/pile/settled_10000.txt --threads 1 --steps 300
    python3 bench/profile_step.py --repose quick --lift-seconds 3 --steps 300

The kernels timed are those the Simulation runs (for a small one-thread scene the
serial twins, ``beetdem._jit.serial``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _beetdem_pile as bp  # noqa: E402


def profile(xyzr: np.ndarray, threads: int, steps: int, settle: int) -> dict:
    """Profile the settled sphere pile of ``xyzr`` (the pile benchmark's scene)."""
    from beetdem.engine.simulation import Simulation

    sim = Simulation(bp.pile_scene(xyzr), dt=bp.DT, skin=bp.SKIN, threads=threads)
    sim.advance(1 + settle)
    return profile_simulation(sim, threads, steps)


def repose_mid_lift(fidelity: str, lift_seconds: float):
    """A cylinder-lifting scene (``beetdem.experiments.repose``, paper beet–beet values)
    settled and lifted for ``lift_seconds`` [s] — beets flowing out under the rising
    cylinder, the phase that costs most of a repose run — on one thread."""
    from beetdem.engine.simulation import Simulation
    from beetdem.experiments import repose
    from beetdem.experiments.phases import run_phase

    params = repose.repose_params(fidelity)
    scene, cyl, _ = repose.build_scene(params)
    sim = Simulation(scene, dt_fraction=params.dt_fraction, threads=1)
    run_phase(sim, repose.repose_phases(params, 0.0)[0])
    repose.start_wall_motion_now(sim, cyl, (0.0, 0.0, params.lift_speed), 100.0)
    sim.run(lift_seconds)
    return sim


def profile_simulation(sim, threads: int, steps: int) -> dict:
    """Time each kernel of ``steps`` steps of ``sim`` called one by one, then the fused loop."""
    import numba

    from beetdem.engine import contacts as _c
    from beetdem.engine import integrate as _i
    from beetdem.engine.neighbours import build_pairs
    from beetdem.engine.step import _any_epsd
    from beetdem.engine.wall_candidates import build_wall_candidates, walls_moved
    from beetdem.engine.wall_kernels import update_wall_pose

    from beetdem._jit import serial

    from beetdem.engine.step import advance

    # the kernels the Simulation itself calls (small one-thread scenes: the serial twins)
    pick = serial if sim._k.advance is not advance else (lambda k: k)
    kick_drift, element_positions, kick = (pick(k) for k in (_i.kick_drift, _i.element_positions,
                                                             _i.kick))
    pair_forces, wall_forces, reduce_forces = (pick(k) for k in (_c.pair_forces, _c.wall_forces,
                                                                 _i.reduce_forces))
    build_pairs, build_wall_candidates = pick(build_pairs), pick(build_wall_candidates)
    numba.set_num_threads(threads)
    dt, g, clip, table = sim.dt, sim.gravity, sim.clip_normal, sim.pair_table
    contact_torques = bool(_any_epsd(table))   # as step.compute_forces passes it
    names = ["kick_drift", "update_wall_pose", "element_positions", "build_pairs",
             "pair_forces", "wall_forces", "reduce_forces", "kick"]
    acc = dict.fromkeys(names, 0.0)
    rebuilds = 0
    pc = time.perf_counter
    for _ in range(steps):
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
        t = pc()
        kick_drift(dt, pos, quat, vel, angmom, force, torque, roll, mass, inertia,
                      vel_pred, w_half, w_pred, omega_dir)
        t1 = pc(); acc["kick_drift"] += t1 - t; t = t1  # noqa: E702
        sim._clock[0] += dt
        update_wall_pose(sim._clock[0], kind, geom_ref, motion, tri_start, tri_ref, geom_cur,
                         kin, tri_cur)
        t1 = pc(); acc["update_wall_pose"] += t1 - t; t = t1  # noqa: E702
        n_far = element_positions(pos, quat, elem_body, elem_offset, elem_pos,
                                     elem_pos_build, 0.5 * sim.skin)
        t1 = pc(); acc["element_positions"] += t1 - t; t = t1  # noqa: E702
        if n_far > 0:
            n = build_pairs(elem_pos, elem_radius, elem_body, sim.skin, row_start, pair_i, pair_j,
                            hist, rhist, col_start, col_pair)
            if n < 0:
                raise RuntimeError("pair capacity exceeded while profiling; rerun")
            sim._counters[1] = n
            sim._counters[2] += 1
            elem_pos_build[:, :] = elem_pos
            build_wall_candidates(sim._clock[0], elem_pos, elem_radius, sim.skin, kind, geom_cur,
                                  motion, tri_start, tri_cur, wc_n, wc_wall, wc_tri, wc_tau,
                                  wall_speed)
            rebuilds += 1
        elif walls_moved(sim._clock[0], motion, wall_speed, wc_tau, 0.5 * sim.skin):
            build_wall_candidates(sim._clock[0], elem_pos_build, elem_radius, sim.skin, kind,
                                  geom_cur, motion, tri_start, tri_cur, wc_n, wc_wall, wc_tri,
                                  wc_tau, wall_speed)
        t1 = pc(); acc["build_pairs"] += t1 - t; t = t1  # noqa: E702
        n_pairs = sim._counters[1]
        pair_forces(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel,
                       vel_pred, w_half, w_pred, mass, inertia, body_mat, table, clip, dt,
                       contact_torques, hist, rhist, p_force, p_torque, p_cp, p_roll, p_delta)
        t1 = pc(); acc["pair_forces"] += t1 - t; t = t1  # noqa: E702
        wall_forces(elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half, w_pred, mass,
                       inertia, body_mat, table, clip, dt, contact_torques, kind, wmat, geom_cur,
                       kin, tri_start, tri_cur, tri_vert, tri_edge, tri_key, edge_tris, edge_verts, edge_key,
                       vert_key, vert_tri_start, vert_tris, slot_n, slot_key, slot_wall, slot_hist,
                       slot_rhist, slot_force, slot_torque, slot_cp, slot_roll, slot_delta,
                       cand_f, cand_i, new_f, new_i, overflow, wc_n, wc_wall, wc_tri)
        t1 = pc(); acc["wall_forces"] += t1 - t; t = t1  # noqa: E702
        reduce_forces(body_elem_start, pos, mass, g, row_start, col_start, col_pair,
                         p_force, p_torque, p_cp, p_roll, slot_n, slot_force, slot_torque, slot_cp,
                         slot_roll, force, torque, roll, contact_torques)
        t1 = pc(); acc["reduce_forces"] += t1 - t; t = t1  # noqa: E702
        kick(dt, vel, angmom, quat, force, torque, roll, mass, inertia, omega, omega_dir)
        t1 = pc(); acc["kick"] += t1 - t  # noqa: E702
        sim._counters[0] += 1
    # Python dispatch cost of one kernel call with many arguments, measured on a no-op-sized call
    t = pc()
    for _ in range(steps):
        update_wall_pose(sim._clock[0], kind, geom_ref, motion, tri_start, tri_ref, geom_cur,
                         kin, tri_cur)
    empty = (pc() - t) / steps
    # one forced rebuild, timed alone (the list is rebuilt from the same positions: no change)
    t = pc()
    n = build_pairs(elem_pos, elem_radius, elem_body, sim.skin, row_start, pair_i, pair_j,
                    hist, rhist, col_start, col_pair)
    one_build = pc() - t
    # the fused jitted loop, same number of steps
    r0 = sim.rebuilds
    t = pc()
    sim.advance(steps)
    fused = pc() - t
    fused_rebuilds = sim.rebuilds - r0
    n_elem = len(sim.elem_radius)
    total = sum(acc.values())
    per_step_us = {k: 1e6 * v / steps for k, v in acc.items()}
    pairs, walls = sim.contact_count()
    return {"elements": n_elem, "threads": threads, "steps": steps,
            "candidate_pairs": int(n), "contact_pairs": pairs, "wall_contacts": walls,
            "rebuilds_in_split_loop": rebuilds, "rebuilds_in_fused_loop": fused_rebuilds,
            "per_step_us": per_step_us, "sum_per_step_us": 1e6 * total / steps,
            "share_pct": {k: 100 * v / total for k, v in acc.items()},
            "one_build_pairs_ms": 1e3 * one_build, "empty_call_us": 1e6 * empty,
            "fused_per_step_us": 1e6 * fused / steps,
            "fused_element_steps_per_s": n_elem * steps / fused,
            "ns_per_candidate_pair_in_pair_forces": 1e9 * acc["pair_forces"] / steps / max(n, 1),
            "ns_per_element_in_wall_forces": 1e9 * acc["wall_forces"] / steps / n_elem,
            "loadavg": list(os.getloadavg())}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pile", nargs="?", help="x y z r file (e.g. settled_10000.txt of pile_benchmark.py)")
    p.add_argument("--repose", choices=("quick", "full"),
                   help="profile a cylinder-lifting scene of this fidelity mid-lift instead of a pile")
    p.add_argument("--lift-seconds", type=float, default=3.0,
                   help="simulated lift before profiling a --repose scene [s] (3)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--settle", type=int, default=200)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.steps <= 0 or a.threads <= 0 or a.settle < 0:
        p.error("--steps and --threads must be positive, --settle >= 0")
    if (a.pile is None) == (a.repose is None):
        p.error("give a pile file or --repose, not both")
    if a.repose:
        if a.threads != 1:
            p.error("--repose scenes run on one thread, as the experiments do")
        rec = profile_simulation(repose_mid_lift(a.repose, a.lift_seconds), 1, a.steps)
    else:
        rec = profile(bp.read_xyzr(a.pile), a.threads, a.steps, a.settle)
    if a.json:
        print(json.dumps(rec, indent=1))
        return 0
    print(f"{rec['elements']} elements, {rec['threads']} thread(s), {rec['steps']} steps; "
          f"{rec['candidate_pairs']} candidate pairs, {rec['contact_pairs']} touching, "
          f"{rec['wall_contacts']} wall contacts; load {rec['loadavg']}")
    for k, v in rec["per_step_us"].items():
        print(f"  {k:<18} {v:9.1f} µs/step  {rec['share_pct'][k]:5.1f} %")
    print(f"  {'sum':<18} {rec['sum_per_step_us']:9.1f} µs/step  (Python call of a tiny kernel: "
          f"{rec['empty_call_us']:.1f} µs)")
    print(f"  fused advance(n)   {rec['fused_per_step_us']:9.1f} µs/step  "
          f"= {rec['fused_element_steps_per_s'] / 1e6:.3f} M element-steps/s")
    print(f"  pair_forces {rec['ns_per_candidate_pair_in_pair_forces']:.1f} ns per candidate pair; "
          f"wall_forces {rec['ns_per_element_in_wall_forces']:.1f} ns per element; "
          f"one build_pairs {rec['one_build_pairs_ms']:.2f} ms; rebuilds {rec['rebuilds_in_split_loop']} "
          f"(split) / {rec['rebuilds_in_fused_loop']} (fused)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
