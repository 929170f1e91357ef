"""Seeded random sequential placement of clumps inside an open cylinder.

Each clump gets a uniformly random orientation (Shoemake 1992, uniform unit
quaternions) and a random position; it is kept only if every element sphere is
inside the cylinder (radial gap ``gap``), above the base (gap ``gap``) and at
least ``gap`` away from every element already placed.  Positions are drawn in a
horizontal slab [z_floor, z_floor + 2·R_b] (R_b the clump's bounding radius);
after ``patience`` consecutive rejections the slab moves up by R_b/4, so the
column fills from the bottom.  Plain numpy; runs in Yade's interpreter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Fill:
    """Placed clumps: centres (n, 3) [m] of the template origin, quaternions (n, 4)
    (w, x, y, z; body → world), element spheres (n·k, 4) x, y, z, r [m] and attempts."""

    centres: np.ndarray
    quats: np.ndarray
    spheres: np.ndarray
    attempts: int

    @property
    def top(self) -> float:
        """Highest point of any element [m]."""
        return float((self.spheres[:, 2] + self.spheres[:, 3]).max())


def random_quaternion(rng: np.random.Generator) -> np.ndarray:
    """Uniformly distributed unit quaternion (w, x, y, z) (Shoemake 1992)."""
    u1, u2, u3 = rng.random(3)
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return np.array([a * np.sin(2 * np.pi * u2), a * np.cos(2 * np.pi * u2),
                     b * np.sin(2 * np.pi * u3), b * np.cos(2 * np.pi * u3)])[[3, 0, 1, 2]]


def rotation_matrix(q: np.ndarray) -> np.ndarray:
    """3×3 rotation of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def fill_cylinder(template: np.ndarray, n_clumps: int, radius: float, seed: int,
                  gap: float = 1e-3, patience: int = 200, max_attempts: int = 2_000_000) -> Fill:
    """Place ``n_clumps`` copies of ``template`` ((k, 4) x, y, z, r [m]) in a cylinder.

    The cylinder's axis is the z axis, inner radius ``radius`` [m], base z = 0.
    Raises ValueError for bad sizes, RuntimeError if ``max_attempts`` is spent.
    """
    if n_clumps <= 0:
        raise ValueError(f"number of clumps must be positive, got {n_clumps}")
    offsets, radii = template[:, :3], template[:, 3]
    r_bound = float(np.max(np.linalg.norm(offsets, axis=1) + radii))
    if radius <= r_bound + gap:
        raise ValueError(f"cylinder radius {radius} m must exceed the clump's bounding radius "
                         f"{r_bound:.4f} m (+ gap {gap} m)")
    rng = np.random.default_rng(seed)
    k = len(radii)
    placed = np.empty((n_clumps * k, 4))
    centres, quats = np.empty((n_clumps, 3)), np.empty((n_clumps, 4))
    count, attempts, misses, z_floor = 0, 0, 0, 0.0
    reach = 2.0 * float(radii.max()) + gap
    while count < n_clumps:
        attempts += 1
        if attempts > max_attempts:
            raise RuntimeError(f"placed only {count} of {n_clumps} clumps in {max_attempts} attempts")
        q = random_quaternion(rng)
        world = offsets @ rotation_matrix(q).T
        rho = (radius - gap) * np.sqrt(rng.random())
        phi = 2 * np.pi * rng.random()
        c = np.array([rho * np.cos(phi), rho * np.sin(phi), z_floor + 2 * r_bound * rng.random()])
        pos = world + c
        ok = (np.all(np.hypot(pos[:, 0], pos[:, 1]) + radii <= radius - gap)
              and np.all(pos[:, 2] - radii >= gap))
        if ok and count:
            other = placed[: count * k]
            near = np.abs(other[:, 2] - c[2]) < r_bound + reach
            if np.any(near):
                o = other[near]
                d = np.linalg.norm(pos[:, None, :] - o[None, :, :3], axis=2)
                ok = bool(np.all(d >= radii[:, None] + o[None, :, 3] + gap))
        if not ok:
            misses += 1
            if misses >= patience:
                z_floor += 0.25 * r_bound
                misses = 0
            continue
        placed[count * k:(count + 1) * k, :3] = pos
        placed[count * k:(count + 1) * k, 3] = radii
        centres[count], quats[count] = c, q
        count += 1
        misses = 0
    return Fill(centres=centres, quats=quats, spheres=placed, attempts=attempts)
