"""Seeded random placement of clumps inside a vertical cylinder, without overlap.

Random sequential addition (Widom 1966; the usual DEM "generator" fill): each
candidate body gets a uniformly random orientation (Shoemake 1992, uniform unit
quaternions) and a uniformly random position in a horizontal slab of the
cylinder; it is kept only if every element sphere lies inside the cylinder
(radial clearance ``gap``), above the floor (clearance ``gap``) and at least
``gap`` from every element already placed.  After ``patience`` consecutive
rejections the slab moves up by a quarter of the body's bounding radius, so the
column fills from the bottom and stays compact.  No engine.

The candidates are drawn in blocks (six uniforms per candidate, in the order of
the one-at-a-time algorithm: three for the quaternion, then ρ, φ and z — the same
stream, ``Generator.random`` fills an array in draw order) and tested in one
compiled loop (:func:`beetdem.geometry.clearance.place_candidates`), which decides
which candidates are kept; the kept bodies' quaternions, centres and element spheres
are then computed in numpy exactly as the one-at-a-time algorithm computes them,
so the result is that algorithm's bit for bit (a decision could differ only where a
clearance equals its bound to the last bit; the tests compare the two).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beetdem.bodies import BodyTemplate
from beetdem.geometry.clearance import place_candidates


CANDIDATE_BLOCK = 4096
"""Candidates drawn and tested per compiled call of :func:`fill_cylinder` (the result
does not depend on it)."""


@dataclass(frozen=True)
class CylinderFill:
    """Placed bodies: ``positions`` (n, 3) centres of mass [m], ``orientations`` (n, 4)
    unit quaternions (w, x, y, z), ``elements`` (n·k, 4) element spheres x, y, z, r [m],
    and the number of candidate placements tried."""

    positions: np.ndarray
    orientations: np.ndarray
    elements: np.ndarray
    attempts: int

    @property
    def top(self) -> float:
        """Highest point of any element sphere [m]."""
        return float((self.elements[:, 2] + self.elements[:, 3]).max())


def quaternion_from_uniforms(u1, u2, u3) -> np.ndarray:
    """Shoemake's (1992) unit quaternion (w, x, y, z) of three uniforms in [0, 1):
    (√u1 cos 2πu3, √(1−u1) sin 2πu2, √(1−u1) cos 2πu2, √u1 sin 2πu3)."""
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return np.array([b * np.cos(2 * np.pi * u3), a * np.sin(2 * np.pi * u2),
                     a * np.cos(2 * np.pi * u2), b * np.sin(2 * np.pi * u3)])


def rotation_matrix(q) -> np.ndarray:
    """3×3 rotation matrix of the unit quaternion q = (w, x, y, z) (body → world)."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def fill_cylinder(template: BodyTemplate, n_bodies: int, radius: float, seed: int,
                  floor_z: float = 0.0, centre=(0.0, 0.0), gap: float = 2e-3,
                  patience: int = 300, max_attempts: int = 1_000_000) -> CylinderFill:
    """Place ``n_bodies`` copies of ``template`` in the cylinder of inner ``radius`` [m]
    whose vertical axis passes through ``centre`` (x, y) [m], above ``floor_z`` [m].

    Deterministic for a given ``seed``.  Raises ValueError for bad sizes and
    RuntimeError if ``max_attempts`` candidates are spent.
    """
    if int(n_bodies) != n_bodies or n_bodies <= 0:
        raise ValueError(f"number of bodies must be a positive integer, got {n_bodies!r}")
    if not gap > 0:
        raise ValueError(f"gap must be > 0 m, got {gap}")
    for name, value in (("patience", patience), ("max_attempts", max_attempts)):
        if int(value) != value or value <= 0:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    offsets, radii = template.offsets, template.radii
    r_bound = template.bounding_radius
    if not radius > r_bound + gap:
        raise ValueError(f"cylinder radius {radius} m must exceed the body's bounding radius "
                         f"{r_bound:.4f} m plus the gap {gap} m")
    rng = np.random.default_rng(seed)
    k = len(radii)
    cx, cy = float(centre[0]), float(centre[1])
    reach = r_bound + 2.0 * float(radii.max()) + gap
    kept_rows, kept_z = [], []
    counters = np.zeros(2, np.int64)               # bodies kept, consecutive rejections
    z_low = np.array([floor_z], np.float64)         # bottom of the candidates' slab [m]
    scratch = np.empty((n_bodies * k, 4))
    attempts = 0
    while len(kept_rows) < n_bodies:
        block = min(CANDIDATE_BLOCK, max_attempts - attempts)
        if block <= 0:
            raise RuntimeError(f"placed only {len(kept_rows)} of {n_bodies} bodies in {max_attempts} attempts")
        u = rng.random((block, 6))
        rows = np.full(n_bodies, -1, np.int64)
        z = np.empty(n_bodies)
        used = place_candidates(u, offsets, radii, float(radius), float(gap), cx, cy, float(floor_z),
                                float(r_bound), reach, int(patience), scratch, counters, z_low,
                                rows, z)
        for m in np.flatnonzero(rows >= 0):
            kept_rows.append(u[rows[m]])
            kept_z.append(z[m])
        attempts += used
    placed = np.empty((n_bodies * k, 4))
    pos, quats = np.empty((n_bodies, 3)), np.empty((n_bodies, 4))
    for count, (row, zc) in enumerate(zip(kept_rows, kept_z)):
        q = quaternion_from_uniforms(row[0], row[1], row[2])
        rho = (radius - gap) * np.sqrt(row[3])
        phi = 2.0 * np.pi * row[4]
        c = np.array([cx + rho * np.cos(phi), cy + rho * np.sin(phi), zc])
        placed[count * k:(count + 1) * k, :3] = offsets @ rotation_matrix(q).T + c
        placed[count * k:(count + 1) * k, 3] = radii
        pos[count], quats[count] = c, q
    return CylinderFill(positions=pos, orientations=quats, elements=placed, attempts=attempts)


def min_clearance(fill: CylinderFill, n_elements: int) -> float:
    """Smallest surface gap [m] between element spheres of different bodies (negative:
    overlap); ``n_elements`` per body.  O(n²) check for tests."""
    e = fill.elements
    body = np.repeat(np.arange(len(e) // n_elements), n_elements)
    d = np.linalg.norm(e[:, None, :3] - e[None, :, :3], axis=2) - e[:, None, 3] - e[None, :, 3]
    d[body[:, None] == body[None, :]] = np.inf
    return float(d.min())
