"""Per-element wall candidates, built with the neighbour list (Verlet skin for walls).

At every neighbour-list rebuild each element gets the list of wall features it
could touch before the next rebuild: a plane or cylinder whose surface lies within
r + skin of the element's centre, every triangle of a mesh within r + skin, and a
rotating plane or cylinder whole (an infinite rotating plane can sweep any
distance, so it is tested in full each step).  Between rebuilds no element moves
more than half the skin from where it was at the neighbour build
(:func:`beetdem.engine.integrate.element_positions` triggers the rebuild), and no
point of a listed moving wall — a mesh, or a plane or cylinder in pure translation —
more than half the skin either: its displacement since the lists were built is
bounded by Δτ·(|v| + |ω| max|x0 − pivot|) (:func:`wall_speed_bounds`,
:func:`walls_moved`), and the lists alone are rebuilt, from the element positions
of the neighbour build, when that bound exceeds skin/2.  So the relative motion of
an element and a listed feature stays below the skin, and the list holds every
contact :func:`beetdem.engine.contacts.wall_forces` can find; the contacts
themselves are computed exactly as without the list, in the same order (walls
ascending, triangles ascending), so results are unchanged.

A wall's motion rewritten during a run must go through
:meth:`beetdem.engine.simulation.Simulation.set_wall_motion`, which refreshes the
bounds and the lists.

Storage: ``wc_n[e]`` entries in ``wc_wall[e, :]`` (wall index) and
``wc_tri[e, :]`` (triangle index, or −1 for a whole wall).  An element with
more than ``MAX_WALL_CANDIDATES`` entries gets ``wc_n[e] = −1``: test every
wall in full (correct, only slower).
"""

import math

from beetdem._jit import kernel, prange
from beetdem.engine import fdot
from beetdem.engine.wall_kernels import closest_point_triangle
from beetdem.engine.walls import WALL_MESH, WALL_PLANE

MAX_WALL_CANDIDATES = 32
ALL_WALLS = -1


@kernel(borrow=True)
def _near_plane(g, cx, cy, cz, reach):
    d = (cx - g[0]) * g[3] + (cy - g[1]) * g[4] + (cz - g[2]) * g[5]
    return -reach < d < reach


@kernel(borrow=True)
def _near_cylinder(g, cx, cy, cz, reach, skin):
    rx, ry, rz = cx - g[0], cy - g[1], cz - g[2]
    s = rx * g[3] + ry * g[4] + rz * g[5]
    if s < -skin or s > g[7] + skin:
        return False
    qx, qy, qz = rx - s * g[3], ry - s * g[4], rz - s * g[5]
    q = math.sqrt(qx * qx + qy * qy + qz * qz)
    return abs(q - g[6]) < reach


@kernel(borrow=True)
def _active_time(t, motion, w):
    """τ = clamp(t, start, stop) − start of wall w's motion [s]."""
    return min(max(t, motion[w, 9]), motion[w, 10]) - motion[w, 9]


def wall_speed_bounds(kind, motion, tri_start, tri_ref):
    """Upper bound of the speed of any point of each wall [m/s] (set-up, numpy): for a mesh
    |v| + |ω|·max|x0 − pivot| over its reference vertices; for a plane or cylinder |v| in
    pure translation and ``inf`` when it rotates (tested whole); 0 for a static wall."""
    import numpy as np
    out = np.zeros(len(kind))
    for w in range(len(kind)):
        v, om = fdot.norm(motion[w, 0:3]), fdot.norm(motion[w, 3:6])
        if kind[w] != WALL_MESH:
            out[w] = np.inf if om > 0 else v
            continue
        verts = tri_ref[tri_start[w]:tri_start[w + 1]].reshape(-1, 3)
        arm = np.linalg.norm(verts - motion[w, 6:9], axis=1).max() if len(verts) else 0.0
        out[w] = v + om * arm
    return out


@kernel(borrow=True)
def walls_moved(t, motion, speed_bound, wc_tau, limit):
    """True if some listed moving wall may have moved more than ``limit`` [m] since the
    lists were built."""
    for w in range(speed_bound.shape[0]):
        if (0.0 < speed_bound[w] < math.inf
                and (_active_time(t, motion, w) - wc_tau[w]) * speed_bound[w] > limit):
            return True
    return False


@kernel(parallel=True, borrow=True)
def build_wall_candidates(t, elem_pos, elem_radius, skin, wall_kind, geom_cur, motion, tri_start,
                          tri_cur, wc_n, wc_wall, wc_tri, wc_tau, speed_bound):
    """Fill the candidate lists of every element (see the module docstring) at time t [s]
    from ``elem_pos`` (the positions of the last neighbour build); wc_tau[w] records each
    wall's active motion time at this build."""
    for w in range(wall_kind.shape[0]):
        wc_tau[w] = _active_time(t, motion, w)
    cap = wc_wall.shape[1]
    for e in prange(elem_pos.shape[0]):
        cx, cy, cz = elem_pos[e, 0], elem_pos[e, 1], elem_pos[e, 2]
        reach = elem_radius[e] + skin
        n = 0
        for w in range(wall_kind.shape[0]):
            kind = wall_kind[w]
            if kind != WALL_MESH and speed_bound[w] == math.inf:
                if n < cap:
                    wc_wall[e, n] = w
                    wc_tri[e, n] = ALL_WALLS
                n += 1
            elif kind == WALL_MESH:
                for tr in range(tri_start[w], tri_start[w + 1]):
                    qx, qy, qz, feat, idx = closest_point_triangle(cx, cy, cz, tri_cur[tr])
                    dx, dy, dz = cx - qx, cy - qy, cz - qz
                    if dx * dx + dy * dy + dz * dz < reach * reach:
                        if n < cap:
                            wc_wall[e, n] = w
                            wc_tri[e, n] = tr
                        n += 1
            else:
                if kind == WALL_PLANE:
                    near = _near_plane(geom_cur[w], cx, cy, cz, reach)
                else:
                    near = _near_cylinder(geom_cur[w], cx, cy, cz, reach, skin)
                if near:
                    if n < cap:
                        wc_wall[e, n] = w
                        wc_tri[e, n] = ALL_WALLS
                    n += 1
        wc_n[e] = n if n <= cap else -1
