"""Per-element wall candidates, built with the neighbour list (Verlet skin for walls).

At every neighbour-list rebuild each element gets the list of wall features it
could touch before the next rebuild: a static plane or cylinder whose surface
lies within r + skin of the element's centre, every triangle of a static mesh
within r + skin, and every moving wall whole (a moving wall can come closer
than the skin between rebuilds, so it is tested in full each step, as
before).  Between rebuilds no element moves more than half the skin
(:func:`beetdem.engine.integrate.element_positions` triggers the rebuild), so
the list holds every contact :func:`beetdem.engine.contacts.wall_forces` can
find; the contacts themselves are computed exactly as without the list, in the
same order (walls ascending, triangles ascending), so results are unchanged.

Storage: ``wc_n[e]`` entries in ``wc_wall[e, :]`` (wall index) and
``wc_tri[e, :]`` (triangle index, or −1 for a whole wall).  An element with
more than ``MAX_WALL_CANDIDATES`` entries gets ``wc_n[e] = −1``: test every
wall in full (correct, only slower).
"""

import math

from beetdem._jit import kernel, prange
from beetdem.engine.wall_kernels import closest_point_triangle
from beetdem.engine.walls import WALL_MESH, WALL_PLANE

MAX_WALL_CANDIDATES = 32
ALL_WALLS = -1


@kernel
def wall_is_moving(motion, w):
    """True if wall w has a prescribed velocity or angular velocity (at any time)."""
    for c in range(6):
        if motion[w, c] != 0.0:
            return True
    return False


@kernel
def _near_plane(g, cx, cy, cz, reach):
    d = (cx - g[0]) * g[3] + (cy - g[1]) * g[4] + (cz - g[2]) * g[5]
    return -reach < d < reach


@kernel
def _near_cylinder(g, cx, cy, cz, reach, skin):
    rx, ry, rz = cx - g[0], cy - g[1], cz - g[2]
    s = rx * g[3] + ry * g[4] + rz * g[5]
    if s < -skin or s > g[7] + skin:
        return False
    qx, qy, qz = rx - s * g[3], ry - s * g[4], rz - s * g[5]
    q = math.sqrt(qx * qx + qy * qy + qz * qz)
    return abs(q - g[6]) < reach


@kernel(parallel=True)
def build_wall_candidates(elem_pos, elem_radius, skin, wall_kind, geom_cur, motion, tri_start,
                          tri_cur, wc_n, wc_wall, wc_tri):
    """Fill the candidate lists of every element (see the module docstring)."""
    cap = wc_wall.shape[1]
    for e in prange(elem_pos.shape[0]):
        cx, cy, cz = elem_pos[e, 0], elem_pos[e, 1], elem_pos[e, 2]
        reach = elem_radius[e] + skin
        n = 0
        for w in range(wall_kind.shape[0]):
            kind = wall_kind[w]
            if wall_is_moving(motion, w):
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
