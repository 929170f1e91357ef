"""Clearance test of a candidate clump against the element spheres already placed
and the decision loop of the random sequential fill (:mod:`beetdem.experiments.packing`)."""

import math

import numpy as np

from beetdem._jit import kernel


@kernel
def clear_of_spheres(points, radii, placed, n_placed, gap, z_centre, reach):
    """True if every candidate sphere (``points`` (k, 3) [m], ``radii`` (k,) [m]) is at
    least ``gap`` [m] from every placed sphere ``placed[:n_placed]`` (rows x, y, z, r [m]):
    |p − o| ≥ r_p + r_o + gap, with |p − o| = √(dx² + dy² + dz²).

    Placed spheres whose height differs from the candidate's centre ``z_centre`` by
    ``reach`` [m] or more are skipped: the caller chooses ``reach`` so that no such sphere
    can come within ``gap`` of the candidate.  The same operations as the numpy test
    (``np.linalg.norm`` of the differences against ``radii + r_o + gap``), so the same
    decisions; the first conflict ends the search."""
    for m in range(n_placed):
        oz = placed[m, 2]
        if not abs(oz - z_centre) < reach:
            continue
        ox, oy, orad = placed[m, 0], placed[m, 1], placed[m, 3]
        for i in range(points.shape[0]):
            dx = points[i, 0] - ox
            dy = points[i, 1] - oy
            dz = points[i, 2] - oz
            if not math.sqrt(dx * dx + dy * dy + dz * dz) >= radii[i] + orad + gap:
                return False
    return True


@kernel
def place_candidates(u, offsets, radii, radius, gap, cx, cy, floor_z, r_bound, reach, patience,
                     placed, counters, z_low, kept_row, kept_z):
    """Test the candidate clumps of one block of uniforms ``u`` (m, 6) in order and keep
    those that fit: the decision loop of random sequential addition in a cylinder
    (:func:`beetdem.experiments.packing.fill_cylinder`, which documents the algorithm).

    Candidate a: Shoemake's quaternion of u[a, 0:3]; centre (cx + ρ cos φ, cy + ρ sin φ,
    z_low + 2 r_bound u[a, 5]) with ρ = (radius − gap)√u[a, 3], φ = 2π u[a, 4] [m]; element
    centres R(q)·offsets + centre.  It is kept if every element sphere is within
    radius − gap of the axis, at least ``gap`` above ``floor_z`` and clear of the spheres
    placed so far (:func:`clear_of_spheres`); otherwise it counts a rejection, and after
    ``patience`` consecutive rejections z_low rises by r_bound / 4.

    State carried between blocks, updated in place: ``placed`` (rows x, y, z, r [m] of the
    kept bodies' spheres), ``counters`` = (bodies kept, consecutive rejections), ``z_low``
    (1,) [m].  The block's kept candidates are listed in ``kept_row`` (row of ``u``) and
    ``kept_z`` (centre height [m]), indexed by body.  Returns the number of rows used: up to
    and including the candidate that fills ``placed``, else all of them."""
    k = radii.shape[0]
    n_bodies = placed.shape[0] // k
    p = np.empty((k, 3))
    count, misses = counters[0], counters[1]
    zl = z_low[0]
    used = u.shape[0]
    for a in range(u.shape[0]):
        u1, u2, u3 = u[a, 0], u[a, 1], u[a, 2]
        sa, sb = math.sqrt(1.0 - u1), math.sqrt(u1)
        w = sb * math.cos(2 * math.pi * u3)
        x = sa * math.sin(2 * math.pi * u2)
        y = sa * math.cos(2 * math.pi * u2)
        z = sb * math.sin(2 * math.pi * u3)
        r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
        r10, r11, r12 = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
        r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
        rho = (radius - gap) * math.sqrt(u[a, 3])
        phi = 2.0 * math.pi * u[a, 4]
        ccx = cx + rho * math.cos(phi)
        ccy = cy + rho * math.sin(phi)
        ccz = zl + 2.0 * r_bound * u[a, 5]
        ok = True
        for e in range(k):
            ox, oy, oz = offsets[e, 0], offsets[e, 1], offsets[e, 2]
            p[e, 0] = ox * r00 + oy * r01 + oz * r02 + ccx
            p[e, 1] = ox * r10 + oy * r11 + oz * r12 + ccy
            p[e, 2] = ox * r20 + oy * r21 + oz * r22 + ccz
            if not (math.hypot(p[e, 0] - cx, p[e, 1] - cy) + radii[e] <= radius - gap
                    and p[e, 2] - radii[e] >= floor_z + gap):
                ok = False
                break
        if ok and count > 0:
            ok = clear_of_spheres(p, radii, placed, count * k, gap, ccz, reach)
        if not ok:
            misses += 1
            if misses >= patience:
                zl += 0.25 * r_bound
                misses = 0
            continue
        for e in range(k):
            placed[count * k + e, 0] = p[e, 0]
            placed[count * k + e, 1] = p[e, 1]
            placed[count * k + e, 2] = p[e, 2]
            placed[count * k + e, 3] = radii[e]
        kept_row[count] = a
        kept_z[count] = ccz
        count += 1
        misses = 0
        if count == n_bodies:
            used = a + 1
            break
    counters[0], counters[1] = count, misses
    z_low[0] = zl
    return used
