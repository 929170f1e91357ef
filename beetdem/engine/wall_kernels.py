"""Kernels for walls: current pose from the prescribed motion, and element–wall
contact geometry (plane, inside of a cylinder, triangle with face/edge/vertex
classification and de-duplication across shared edges and vertices)."""

import math

from beetdem._jit import kernel
from beetdem.engine.rotation import axis_angle_rotate
from beetdem.engine.walls import WALL_CYLINDER, WALL_MESH, WALL_PLANE  # noqa: F401

FEATURE_FACE, FEATURE_EDGE, FEATURE_VERTEX = 0, 1, 2


@kernel(borrow=True)
def _rotated_direction(m, tau, x, y, z):
    wx, wy, wz = m[3], m[4], m[5]
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if w > 0.0:
        return axis_angle_rotate(wx / w, wy / w, wz / w, w * tau, x, y, z)
    return x, y, z


@kernel(borrow=True)
def _moved_point(m, tau, x, y, z):
    """Apply a wall's motion row ``m`` over the elapsed active time ``tau``."""
    px, py, pz = m[6], m[7], m[8]
    rx, ry, rz = _rotated_direction(m, tau, x - px, y - py, z - pz)
    return px + m[0] * tau + rx, py + m[1] * tau + ry, pz + m[2] * tau + rz


@kernel(borrow=True)
def update_wall_pose(t, kind, geom_ref, motion, tri_start, tri_ref, geom_cur, kin, tri_cur):
    """Current geometry of every wall at time t.

    kin[w] = (v, ω, pivot) in force now: the surface velocity at x is v + ω × (x − pivot).
    """
    for w in range(kind.shape[0]):
        m = motion[w]
        tau = min(max(t, m[9]), m[10]) - m[9]
        active = 1.0 if (t >= m[9] and t < m[10]) else 0.0
        px, py, pz = m[6] + m[0] * tau, m[7] + m[1] * tau, m[8] + m[2] * tau
        kin[w, 0], kin[w, 1], kin[w, 2] = active * m[0], active * m[1], active * m[2]
        kin[w, 3], kin[w, 4], kin[w, 5] = active * m[3], active * m[4], active * m[5]
        kin[w, 6], kin[w, 7], kin[w, 8] = px, py, pz
        g = geom_ref[w]
        if kind[w] == WALL_MESH:
            for tr in range(tri_start[w], tri_start[w + 1]):
                for a in range(3):
                    x, y, z = _moved_point(m, tau, tri_ref[tr, a, 0], tri_ref[tr, a, 1], tri_ref[tr, a, 2])
                    tri_cur[tr, a, 0], tri_cur[tr, a, 1], tri_cur[tr, a, 2] = x, y, z
        else:
            x, y, z = _moved_point(m, tau, g[0], g[1], g[2])
            nx, ny, nz = _rotated_direction(m, tau, g[3], g[4], g[5])
            geom_cur[w, 0], geom_cur[w, 1], geom_cur[w, 2] = x, y, z
            geom_cur[w, 3], geom_cur[w, 4], geom_cur[w, 5] = nx, ny, nz
            geom_cur[w, 6], geom_cur[w, 7] = g[6], g[7]


@kernel(borrow=True)
def closest_point_triangle(px, py, pz, tri):
    """Closest point of triangle ``tri`` (3, 3) to p and the feature it lies on.

    Voronoi-region walk of Ericson, *Real-Time Collision Detection* (2005) §5.1.5.
    Returns (qx, qy, qz, feature, index): feature 0 face; 1 edge with index
    0 (v0v1), 1 (v1v2), 2 (v2v0); 2 vertex with index 0, 1, 2.
    """
    ax, ay, az = tri[0, 0], tri[0, 1], tri[0, 2]
    bx, by, bz = tri[1, 0], tri[1, 1], tri[1, 2]
    cx, cy, cz = tri[2, 0], tri[2, 1], tri[2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, FEATURE_VERTEX, 0
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, FEATURE_VERTEX, 1
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz, FEATURE_EDGE, 0
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, FEATURE_VERTEX, 2
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz, FEATURE_EDGE, 2
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), FEATURE_EDGE, 1
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return (ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w,
            FEATURE_FACE, 0)


@kernel(borrow=True)
def plane_contact(g, cx, cy, cz, r):
    """Overlap and unit normal (wall → element) with a one-sided infinite plane."""
    d = (cx - g[0]) * g[3] + (cy - g[1]) * g[4] + (cz - g[2]) * g[5]
    if d >= r or d <= -r:
        return 0.0, 0.0, 0.0, 0.0
    return r - d, g[3], g[4], g[5]


@kernel(borrow=True)
def cylinder_contact(g, cx, cy, cz, r):
    """Overlap and normal (wall → element) with the lateral surface of an open,
    thin-walled cylinder, from whichever side the element touches it.

    An element inside (centre closer to the axis than the radius) is pushed
    inwards, one outside outwards.  Only elements whose centre lies within the
    cylinder's axial extent interact; the rims are not modelled.
    """
    rx, ry, rz = cx - g[0], cy - g[1], cz - g[2]
    s = rx * g[3] + ry * g[4] + rz * g[5]
    if s < 0.0 or s > g[7]:
        return 0.0, 0.0, 0.0, 0.0
    qx, qy, qz = rx - s * g[3], ry - s * g[4], rz - s * g[5]
    q = math.sqrt(qx * qx + qy * qy + qz * qz)
    gap = q - g[6]
    if q == 0.0 or abs(gap) >= r:
        return 0.0, 0.0, 0.0, 0.0
    side = -1.0 if gap < 0.0 else 1.0
    return r - abs(gap), side * qx / q, side * qy / q, side * qz / q
