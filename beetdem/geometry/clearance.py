"""Clearance test of a candidate clump against the element spheres already placed
(the inner loop of the random sequential fill, :mod:`beetdem.experiments.packing`)."""

import math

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
