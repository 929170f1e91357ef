"""The time step, as one jitted loop over ``n_steps`` (no Python inside a step).

Order of one step (see ARCHITECTURE.md):
1. first half kick of v and L with the previous forces, drift of x and q;
2. t += dt; wall poses from their prescribed motions;
3. element world positions; the neighbour list and the per-element wall
   candidates are rebuilt if any element moved more than half the skin since the
   last build (the wall candidates alone if a listed moving wall may have);
4. element–element and element–wall contact forces (history updated);
5. per-body reduction of forces and torques in a fixed order, plus gravity;
6. second half kick.

The state lives in tuples of arrays (bodies, elements, pairs, walls, wall
slots) owned by :class:`beetdem.engine.simulation.Simulation`.  If a rebuild
needs more pair capacity than allocated, the loop returns after step 3 with
status ``NEEDS_CAPACITY``; Python grows the arrays and resumes the step.
"""

from beetdem._jit import kernel
from beetdem.engine.contacts import pair_forces, wall_forces
from beetdem.engine.integrate import element_positions, kick, kick_drift, reduce_forces
from beetdem.engine.contact_law import P_ROLL, ROLL_EPSD
from beetdem.engine.neighbours import build_pairs
from beetdem.engine.probe import record_body
from beetdem.engine.wall_candidates import build_wall_candidates, walls_moved
from beetdem.engine.wall_kernels import update_wall_pose

DONE, NEEDS_CAPACITY = 0, 1


@kernel(borrow=True)
def compute_forces(dt, gravity, clip, pair_table, n_pairs, B, E, P, W, S):
    """Steps 4–5: contact forces and their per-body sums (dt = 0: no history increment)."""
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
    contact_torques = _any_epsd(pair_table)
    pair_forces(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel, vel_pred,
                w_half, w_pred, mass, inertia, body_mat, pair_table, clip, dt, contact_torques,
                hist, rhist, p_force, p_torque, p_cp, p_roll, p_delta)
    wall_forces(elem_pos, elem_radius, elem_body, pos, vel, vel_pred, w_half, w_pred, mass,
                inertia, body_mat, pair_table, clip, dt, contact_torques, kind, wmat, geom_cur, kin, tri_start,
                tri_cur, tri_vert, tri_edge, tri_key, edge_tris, edge_verts, edge_key, vert_key,
                vert_tri_start, vert_tris, slot_n, slot_key, slot_wall, slot_hist, slot_rhist,
                slot_force, slot_torque, slot_cp, slot_roll, slot_delta, cand_f,
                cand_i, new_f, new_i, overflow, wc_n, wc_wall, wc_tri)
    reduce_forces(body_elem_start, pos, mass, gravity, row_start, col_start, col_pair,
                  p_force, p_torque, p_cp, p_roll, slot_n, slot_force, slot_torque, slot_cp,
                  slot_roll, force, torque, roll, contact_torques)


@kernel(borrow=True)
def _any_epsd(pair_table):
    """True if some material pair uses the epsd rolling model — the only sub-model that
    gives a contact its own torque and a rolling history (with none, every pair/slot torque
    is +0.0: pair_forces need not write them nor reduce_forces read them, bitwise
    neutrally)."""
    for a in range(pair_table.shape[0]):
        for b in range(pair_table.shape[1]):
            if pair_table[a, b, P_ROLL] == ROLL_EPSD:
                return True
    return False


@kernel(borrow=True)
def advance(n_steps, resume, dt, clock, gravity, clip, skin, pair_table, counters, B, E, P, W, S,
            trace_body, trace):
    """Advance up to ``n_steps`` steps.  clock[0] is the time [s]; counters =
    [steps taken, n_pairs, rebuilds, pairs needed].  With ``trace_body`` >= 0 each step
    writes that body's probe into the next row of ``trace`` (engine/probe.py; at least
    ``n_steps`` rows).  Returns (steps done, status)."""
    (pos, quat, vel, angmom, force, torque, roll, mass, inertia, body_mat, body_elem_start,
     vel_pred, w_half, w_pred, omega, omega_dir) = B
    elem_body, elem_offset, elem_radius, elem_pos, elem_pos_build = E
    (row_start, pair_i, pair_j, hist, rhist, col_start, col_pair, p_force, p_torque, p_cp,
     p_roll, p_delta) = P
    (kind, wmat, geom_ref, motion, tri_start, tri_ref, tri_vert, tri_edge, tri_key, edge_tris,
     edge_verts, edge_key, vert_key, vert_tri_start, vert_tris, geom_cur, kin, tri_cur) = W
    done = 0
    while done < n_steps:
        if not resume:
            kick_drift(dt, pos, quat, vel, angmom, force, torque, roll, mass, inertia,
                       vel_pred, w_half, w_pred, omega_dir)
            clock[0] += dt
            update_wall_pose(clock[0], kind, geom_ref, motion, tri_start, tri_ref, geom_cur, kin,
                             tri_cur)
            n_far = element_positions(pos, quat, elem_body, elem_offset, elem_pos,
                                      elem_pos_build, 0.5 * skin)
            if n_far > 0:
                n_pairs = build_pairs(elem_pos, elem_radius, elem_body, skin, row_start, pair_i,
                                      pair_j, hist, rhist, col_start, col_pair)
                if n_pairs < 0:
                    counters[3] = -n_pairs
                    return done, NEEDS_CAPACITY
                counters[1] = n_pairs
                counters[2] += 1
                for e in range(elem_pos.shape[0]):   # a loop: a slice assignment would compile
                    for c in range(3):                 # Numba's shape-error machinery (≈ 3 s)
                        elem_pos_build[e, c] = elem_pos[e, c]
                build_wall_candidates(clock[0], elem_pos, elem_radius, skin, kind, geom_cur, motion,
                                      tri_start, tri_cur, S[15], S[16], S[17], S[18], S[19])
            elif walls_moved(clock[0], motion, S[19], S[18], 0.5 * skin):
                build_wall_candidates(clock[0], elem_pos_build, elem_radius, skin, kind, geom_cur,
                                      motion, tri_start, tri_cur, S[15], S[16], S[17], S[18],
                                      S[19])
        resume = False
        compute_forces(dt, gravity, clip, pair_table, counters[1], B, E, P, W, S)
        kick(dt, vel, angmom, quat, force, torque, roll, mass, inertia, omega, omega_dir)
        if trace_body >= 0:
            record_body(trace, done, clock[0], trace_body, pos, vel, body_elem_start, elem_pos,
                        elem_radius, S[0], S[9], S[5])
        counters[0] += 1
        done += 1
    return done, DONE
