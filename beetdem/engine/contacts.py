"""Per-step contact kernels: element–element pairs and element–wall slots.

Each contact writes only its own output row (race-free); the per-body sums are
formed afterwards in a fixed order by :mod:`beetdem.engine.integrate`.
"""

import math

import numpy as np
from numba import get_thread_id

from beetdem._jit import kernel, prange
from beetdem.engine.contact_law import (P_BETA, P_ESTAR, P_ETA_R, P_GSTAR, P_MUR, P_MUS, P_ROLL,
                                        ROLL_CDT, ROLL_EPSD, contact_step)
from beetdem.engine.rotation import cross
from beetdem.engine.wall_kernels import (FEATURE_EDGE, FEATURE_FACE, FEATURE_VERTEX,
                                         closest_point_triangle, cylinder_contact,
                                         plane_contact)
from beetdem.engine.walls import WALL_CYLINDER, WALL_MESH, WALL_PLANE

EMPTY_KEY = -(2**62)
MAX_WALL_CONTACTS = 8   # contact slots per element (all walls together)
MAX_MESH_CANDIDATES = 16


@kernel
def _point_velocity(vel, omega, pos, b, px, py, pz):
    ox, oy, oz = cross(omega[b, 0], omega[b, 1], omega[b, 2],
                       px - pos[b, 0], py - pos[b, 1], pz - pos[b, 2])
    return vel[b, 0] + ox, vel[b, 1] + oy, vel[b, 2] + oz


@kernel
def _mean_inertia(inertia, b):
    return (inertia[b, 0] + inertia[b, 1] + inertia[b, 2]) / 3.0


@kernel(parallel=True, borrow=True)
def pair_forces(n_pairs, pair_i, pair_j, elem_pos, elem_radius, elem_body, pos, vel_half, vel_pred,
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


@kernel(borrow=True)
def _outside_along(cx, cy, cz, ox, oy, oz, px, py, pz, ux, uy, uz, tol):
    """True if c − o has no component beyond ``tol`` [m] along the unit part of
    (p − o) perpendicular to the unit vector u (u = 0: along p − o itself)."""
    mx, my, mz = px - ox, py - oy, pz - oz
    s = mx * ux + my * uy + mz * uz
    mx, my, mz = mx - s * ux, my - s * uy, mz - s * uz
    mm = math.sqrt(mx * mx + my * my + mz * mz)
    if mm == 0.0:
        return True
    return ((cx - ox) * mx + (cy - oy) * my + (cz - oz) * mz) / mm <= tol


@kernel(borrow=True)
def _edge_in_voronoi(cx, cy, cz, gid, edge_tris, edge_verts, tri_vert, tri_cur, tol):
    """An edge contact is genuine only if the centre lies in the edge's Voronoi region:
    on neither adjacent triangle's side of the edge line (else that triangle, or one
    beyond it, is closer and represents the contact)."""
    for s in range(2):
        t = edge_tris[gid, s]
        if t < 0:
            continue
        ia, ib, ic = -1, -1, -1
        for a in range(3):
            v = tri_vert[t, a]
            if v == edge_verts[gid, 0]:
                ia = a
            elif v == edge_verts[gid, 1]:
                ib = a
            else:
                ic = a
        tri = tri_cur[t]
        ex, ey, ez = tri[ib, 0] - tri[ia, 0], tri[ib, 1] - tri[ia, 1], tri[ib, 2] - tri[ia, 2]
        el = math.sqrt(ex * ex + ey * ey + ez * ez)
        if not _outside_along(cx, cy, cz, tri[ia, 0], tri[ia, 1], tri[ia, 2], tri[ic, 0], tri[ic, 1],
                              tri[ic, 2], ex / el, ey / el, ez / el, tol):
            return False
    return True


@kernel(borrow=True)
def _vertex_in_voronoi(cx, cy, cz, gid, vert_tri_start, vert_tris, tri_vert, tri_cur, tol):
    """A vertex contact is genuine only if the centre lies in the vertex's Voronoi region:
    no edge leaving the vertex points towards it (else that edge is closer)."""
    for k in range(vert_tri_start[gid], vert_tri_start[gid + 1]):
        t = vert_tris[k]
        iv = 0
        for a in range(3):
            if tri_vert[t, a] == gid:
                iv = a
        tri = tri_cur[t]
        for a in range(3):
            if a != iv and not _outside_along(cx, cy, cz, tri[iv, 0], tri[iv, 1], tri[iv, 2],
                                              tri[a, 0], tri[a, 1], tri[a, 2], 0.0, 0.0, 0.0, tol):
                return False
    return True


@kernel(borrow=True)
def _mesh_candidates(e, cx, cy, cz, r, t0, t1, tri_list, k0, k1, use_list, tri_cur, tri_vert,
                     tri_edge, tri_key, edge_tris, edge_verts, edge_key, vert_key, vert_tri_start,
                     vert_tris, cand_f, cand_i):
    """Contacts of one element with one mesh wall, one per touched feature.

    The triangles tested are t0..t1−1 (the whole mesh), or with ``use_list``
    tri_list[k0:k1] (the element's candidate triangles, ascending).

    A face contact always counts; an edge contact only if neither triangle on
    that edge has a face contact and the edge was not counted yet; a vertex
    contact only if no triangle around it has a face contact, no edge through it
    an edge contact, and it was not counted yet.  So an element on the shared
    edge of two triangles gets one contact, not two, while an element in a
    concave crease touching both faces gets both.  In addition an edge or vertex
    contact counts only if the centre lies in that feature's Voronoi region (within
    1e-9 r): on a flat mesh an element whose face contact is on one triangle can be
    within reach of an edge or vertex of a triangle that only shares a vertex with it.
    Candidates are written to cand_f[e, k] = (delta, nx, ny, nz, qx, qy, qz) and
    cand_i[e, k] = (feature, global id, key, kept), ``e`` being the scratch row (the
    executing thread's in :func:`wall_forces`); returns their count.
    """
    nc = 0
    n_iter = k1 - k0 if use_list else t1 - t0
    for it in range(n_iter):
        tr = tri_list[k0 + it] if use_list else t0 + it
        qx, qy, qz, feat, idx = closest_point_triangle(cx, cy, cz, tri_cur[tr])
        dx, dy, dz = cx - qx, cy - qy, cz - qz
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        if dist >= r or nc >= MAX_MESH_CANDIDATES:
            continue
        if dist > 0.0:
            nx, ny, nz = dx / dist, dy / dist, dz / dist
        else:
            t = tri_cur[tr]
            ax, ay, az = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
            bx, by, bz = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
            nx, ny, nz = cross(ax, ay, az, bx, by, bz)
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
            nx, ny, nz = nx / nn, ny / nn, nz / nn
        if feat == FEATURE_FACE:
            gid = tr
            key = tri_key[tr]
        elif feat == FEATURE_EDGE:
            gid = tri_edge[tr, idx]
            key = edge_key[gid]
        else:
            gid = tri_vert[tr, idx]
            key = vert_key[gid]
        cand_f[e, nc, 0] = r - dist
        cand_f[e, nc, 1], cand_f[e, nc, 2], cand_f[e, nc, 3] = nx, ny, nz
        cand_f[e, nc, 4], cand_f[e, nc, 5], cand_f[e, nc, 6] = qx, qy, qz
        cand_i[e, nc, 0] = feat
        cand_i[e, nc, 1] = gid
        cand_i[e, nc, 2] = key
        cand_i[e, nc, 3] = 1 if feat == FEATURE_FACE else 0
        nc += 1
    for k in range(nc):
        if cand_i[e, k, 0] != FEATURE_EDGE:
            continue
        gid = cand_i[e, k, 1]
        keep = 1
        for m in range(nc):
            if cand_i[e, m, 0] == FEATURE_FACE and (cand_i[e, m, 1] == edge_tris[gid, 0]
                                                    or cand_i[e, m, 1] == edge_tris[gid, 1]):
                keep = 0
            if m < k and cand_i[e, m, 0] == FEATURE_EDGE and cand_i[e, m, 1] == gid and cand_i[e, m, 3] == 1:
                keep = 0
        if keep == 1 and not _edge_in_voronoi(cx, cy, cz, gid, edge_tris, edge_verts, tri_vert,
                                              tri_cur, 1e-9 * r):
            keep = 0
        cand_i[e, k, 3] = keep
    for k in range(nc):
        if cand_i[e, k, 0] != FEATURE_VERTEX:
            continue
        gid = cand_i[e, k, 1]
        keep = 1
        for m in range(nc):
            f = cand_i[e, m, 0]
            if f == FEATURE_FACE:
                for s in range(vert_tri_start[gid], vert_tri_start[gid + 1]):
                    if vert_tris[s] == cand_i[e, m, 1]:
                        keep = 0
            elif f == FEATURE_EDGE and cand_i[e, m, 3] == 1:
                eg = cand_i[e, m, 1]
                if edge_verts[eg, 0] == gid or edge_verts[eg, 1] == gid:
                    keep = 0
            elif m < k and f == FEATURE_VERTEX and cand_i[e, m, 1] == gid and cand_i[e, m, 3] == 1:
                keep = 0
        if keep == 1 and not _vertex_in_voronoi(cx, cy, cz, gid, vert_tri_start, vert_tris, tri_vert,
                                                tri_cur, 1e-9 * r):
            keep = 0
        cand_i[e, k, 3] = keep
    return nc


@kernel(inline=True)
def _wall_contact(b, w, cx, cy, cz, r, delta, nx, ny, nz, hist, rhist, pos, vel_half, vel_pred,
                  w_half, w_pred, mass, inertia, body_mat, wall_mat, pair_table, wall_kin, clip,
                  dt):
    """The law of one element–wall contact: element centre c [m] and radius r [m] of body b,
    overlap ``delta`` [m] and unit normal n (wall → element) with wall w, history
    ``hist`` (δt [m], St [N/m]) and ``rhist`` (epsd rolling angle [rad]).

    Returns (cpx, cpy, cpz, fx, fy, fz, mx, my, mz, roll, h0, h1, h2, h3, r0, r1, r2): the
    contact point [m], the force on the element [N], its own (epsd) torque [N m], the cdt
    rolling torque magnitude [N m] and the new history.  The body's mean inertia is read
    only for the epsd model, the one sub-model that uses it."""
    a = r - 0.5 * delta
    cpx, cpy, cpz = cx - a * nx, cy - a * ny, cz - a * nz
    kin = wall_kin[w]
    sx, sy, sz = cross(kin[3], kin[4], kin[5], cpx - kin[6], cpy - kin[7], cpz - kin[8])
    sx += kin[0]
    sy += kin[1]
    sz += kin[2]
    ux, uy, uz = _point_velocity(vel_half, w_half, pos, b, cpx, cpy, cpz)
    vx, vy, vz = _point_velocity(vel_pred, w_pred, pos, b, cpx, cpy, cpz)
    arm = math.sqrt((cpx - pos[b, 0])**2 + (cpy - pos[b, 1])**2 + (cpz - pos[b, 2])**2)
    mb = body_mat[b]
    mw = wall_mat[w]
    model = int(pair_table[mb, mw, P_ROLL])
    inertia_r = _mean_inertia(inertia, b) if model == ROLL_EPSD else 0.0
    (fx, fy, fz, mx, my, mz, roll_i, roll_j, _,
     h0, h1, h2, h3, r0, r1, r2) = contact_step(
        (pair_table[mb, mw, P_ESTAR], pair_table[mb, mw, P_GSTAR],
         pair_table[mb, mw, P_BETA], pair_table[mb, mw, P_MUS], pair_table[mb, mw, P_MUR],
         pair_table[mb, mw, P_ETA_R]), model, clip, dt,
        nx, ny, nz, delta, r, mass[b],
        inertia_r, ux - sx, uy - sy, uz - sz, vx - sx, vy - sy, vz - sz,
        w_half[b, 0] - kin[3], w_half[b, 1] - kin[4], w_half[b, 2] - kin[5],
        w_pred[b, 0] - kin[3], w_pred[b, 1] - kin[4], w_pred[b, 2] - kin[5],
        0.5 * ((w_half[b, 0] + kin[3]) * nx + (w_half[b, 1] + kin[4]) * ny
               + (w_half[b, 2] + kin[5]) * nz),
        hist, rhist, arm, 0.0)
    return cpx, cpy, cpz, fx, fy, fz, mx, my, mz, roll_i, h0, h1, h2, h3, r0, r1, r2


@kernel
def _whole_walls_only(e, n_cand, wall_kind, wc_wall):
    """True if element e has a candidate list (n_cand > 0) of planes and cylinders only (no
    mesh triangle).  Reads the wall indices alone: the triangle column ``wc_tri`` is a
    further cache line per element that only a mesh candidate needs."""
    if n_cand <= 0:
        return False
    for q in range(n_cand):
        if wall_kind[wc_wall[e, q]] == WALL_MESH:
            return False
    return True


@kernel(inline=True)
def _stage_whole_wall(e, t, w, cx, cy, cz, r, wall_kind, geom_cur, new_f, new_i, overflow, n_new):
    """Contact of element e (centre c, radius r [m]) with the plane or cylinder w, staged as
    (δ, n) in new_f[t, n_new, 0:4] and (key −(w + 1), wall) in new_i[t, n_new]; returns the
    new number of staged contacts (n_new without a contact or when the row is full, which
    flags ``overflow[e]``)."""
    if wall_kind[w] == WALL_PLANE:
        delta, nx, ny, nz = plane_contact(geom_cur[w], cx, cy, cz, r)
    else:
        delta, nx, ny, nz = cylinder_contact(geom_cur[w], cx, cy, cz, r)
    if delta <= 0.0:
        return n_new
    if n_new >= MAX_WALL_CONTACTS:
        overflow[e] = 1
        return n_new
    new_f[t, n_new, 0] = delta
    new_f[t, n_new, 1], new_f[t, n_new, 2], new_f[t, n_new, 3] = nx, ny, nz
    new_i[t, n_new, 0] = -(w + 1)
    new_i[t, n_new, 1] = w
    return n_new + 1


@kernel(inline=True)
def _whole_wall_detect(e, t, cx, cy, cz, r, n_cand, wall_kind, geom_cur, new_f, new_i, overflow,
                       wc_wall):
    """Contacts of element e (centre c, radius r [m]) with its n_cand candidate planes and
    cylinders: (δ, n) to new_f[t, k, 0:4], (key, wall) to new_i[t, k]; returns their number."""
    n_new = 0
    for q in range(n_cand):
        n_new = _stage_whole_wall(e, t, wc_wall[e, q], cx, cy, cz, r, wall_kind, geom_cur, new_f,
                                  new_i, overflow, n_new)
    return n_new


@kernel(borrow=True)
def _element_wall_detect(e, t, cx, cy, cz, r, wall_kind, geom_cur, tri_start, tri_cur, tri_vert,
                         tri_edge, tri_key, edge_tris, edge_verts, edge_key, vert_key,
                         vert_tri_start, vert_tris, cand_f, cand_i, new_f, new_i, overflow, wc_n,
                         wc_wall, wc_tri):
    """Contacts of element e with any walls (mesh triangles through :func:`_mesh_candidates`,
    which uses the thread's cand_f / cand_i rows): written as in
    :func:`_whole_wall_detect` (a mesh contact's key is its feature's); returns their number."""
    n_new = 0
    n_cand = wc_n[e]
    n_ent = wall_kind.shape[0] if n_cand < 0 else n_cand
    q = 0
    while q < n_ent:
        q_end = q + 1
        if n_cand < 0:
            w = q
            listed = False
        else:
            w = wc_wall[e, q]
            listed = wc_tri[e, q] >= 0
            if listed:   # the candidate triangles of one mesh are consecutive
                while q_end < n_ent and wc_wall[e, q_end] == w:
                    q_end += 1
        q0 = q
        q = q_end
        kind = wall_kind[w]
        if kind == WALL_MESH:
            nc = _mesh_candidates(t, cx, cy, cz, r, tri_start[w], tri_start[w + 1], wc_tri[e],
                                  q0, q_end, listed, tri_cur, tri_vert, tri_edge, tri_key,
                                  edge_tris, edge_verts, edge_key, vert_key, vert_tri_start,
                                  vert_tris, cand_f, cand_i)
            for k in range(nc):
                if cand_i[t, k, 3] == 0:
                    continue
                if n_new >= MAX_WALL_CONTACTS:
                    overflow[e] = 1
                    break
                for c in range(7):
                    new_f[t, n_new, c] = cand_f[t, k, c]
                new_i[t, n_new, 0] = cand_i[t, k, 2]
                new_i[t, n_new, 1] = w
                n_new += 1
        else:
            n_new = _stage_whole_wall(e, t, w, cx, cy, cz, r, wall_kind, geom_cur, new_f, new_i,
                                      overflow, n_new)
    return n_new


@kernel(parallel=True, borrow=True)
def wall_forces(elem_pos, elem_radius, elem_body, pos, vel_half, vel_pred, w_half, w_pred,
                mass, inertia, body_mat, pair_table, clip, dt, contact_torques,
                wall_kind, wall_mat, geom_cur, wall_kin, tri_start, tri_cur, tri_vert, tri_edge,
                tri_key, edge_tris, edge_verts, edge_key, vert_key, vert_tri_start, vert_tris,
                slot_n, slot_key, slot_wall, slot_hist, slot_rhist, slot_force, slot_torque,
                slot_cp, slot_roll, slot_delta, cand_f, cand_i, new_f, new_i,
                overflow, wc_n, wc_wall, wc_tri):
    """Element–wall contacts of every element (force on the element), slot by slot.

    Only the element's wall candidates (:mod:`beetdem.engine.wall_candidates`) are
    tested: whole walls, or a mesh's candidate triangles; wc_n[e] < 0 means every
    wall in full.  The contacts found (:func:`_whole_wall_detect` when the candidates are
    planes and cylinders only — it need not read ``wc_tri`` — else
    :func:`_element_wall_detect`) are staged as (δ, n, key, wall) in the thread's new_f /
    new_i row; the old slots' keys and histories are then copied to its cand_i / cand_f
    row, and each contact's law (:func:`_wall_contact`, with the history of the old slot of
    the same key and wall) is written straight into its new slot.  With ``contact_torques``
    False (no epsd interaction: see :func:`pair_forces`) the slots' rolling history and
    torque are neither read nor written: they stay +0.0 and are read by nobody.

    cand_f, cand_i, new_f, new_i are scratch rows of the executing thread
    (``get_thread_id()``; at least as many rows as Numba threads), so that they stay in
    cache; every entry read is written first for the same element.
    """
    for e in prange(elem_pos.shape[0]):
        n_cand = wc_n[e]
        n_old = slot_n[e]
        if n_cand == 0 and n_old == 0:
            continue   # no wall candidate and no slot to clear (most elements): nothing to do
        t = get_thread_id()
        cx, cy, cz = elem_pos[e, 0], elem_pos[e, 1], elem_pos[e, 2]
        r = elem_radius[e]
        if _whole_walls_only(e, n_cand, wall_kind, wc_wall):
            n_new = _whole_wall_detect(e, t, cx, cy, cz, r, n_cand, wall_kind, geom_cur, new_f,
                                       new_i, overflow, wc_wall)
        else:
            n_new = _element_wall_detect(e, t, cx, cy, cz, r, wall_kind, geom_cur, tri_start,
                                         tri_cur, tri_vert, tri_edge, tri_key, edge_tris,
                                         edge_verts, edge_key, vert_key, vert_tri_start,
                                         vert_tris, cand_f, cand_i, new_f, new_i, overflow, wc_n,
                                         wc_wall, wc_tri)
        for s in range(n_old):
            cand_i[t, s, 0] = slot_key[e, s]
            cand_i[t, s, 1] = slot_wall[e, s]
            for c in range(4):
                cand_f[t, s, c] = slot_hist[e, s, c]
            if contact_torques:
                for c in range(3):
                    cand_f[t, s, 4 + c] = slot_rhist[e, s, c]
        b = elem_body[e]
        for k in range(n_new):
            delta = new_f[t, k, 0]
            nx, ny, nz = new_f[t, k, 1], new_f[t, k, 2], new_f[t, k, 3]
            key = new_i[t, k, 0]
            w = new_i[t, k, 1]
            h0, h1, h2, h3, r0, r1, r2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            for s in range(n_old):
                if cand_i[t, s, 0] == key and cand_i[t, s, 1] == w:
                    h0, h1, h2, h3 = cand_f[t, s, 0], cand_f[t, s, 1], cand_f[t, s, 2], cand_f[t, s, 3]
                    if contact_torques:
                        r0, r1, r2 = cand_f[t, s, 4], cand_f[t, s, 5], cand_f[t, s, 6]
                    break
            (cpx, cpy, cpz, fx, fy, fz, mx, my, mz, roll_i,
             h0, h1, h2, h3, r0, r1, r2) = _wall_contact(
                b, w, cx, cy, cz, r, delta, nx, ny, nz, (h0, h1, h2, h3), (r0, r1, r2), pos,
                vel_half, vel_pred, w_half, w_pred, mass, inertia, body_mat, wall_mat,
                pair_table, wall_kin, clip, dt)
            slot_key[e, k] = key
            slot_wall[e, k] = w
            slot_delta[e, k] = delta
            slot_hist[e, k, 0], slot_hist[e, k, 1], slot_hist[e, k, 2] = h0, h1, h2
            slot_hist[e, k, 3] = h3
            slot_cp[e, k, 0], slot_cp[e, k, 1], slot_cp[e, k, 2] = cpx, cpy, cpz
            slot_force[e, k, 0], slot_force[e, k, 1], slot_force[e, k, 2] = fx, fy, fz
            if contact_torques:
                slot_rhist[e, k, 0], slot_rhist[e, k, 1], slot_rhist[e, k, 2] = r0, r1, r2
                slot_torque[e, k, 0], slot_torque[e, k, 1], slot_torque[e, k, 2] = mx, my, mz
            slot_roll[e, k] = roll_i
        for k in range(n_new, n_old):
            slot_key[e, k] = EMPTY_KEY
        slot_n[e] = n_new
