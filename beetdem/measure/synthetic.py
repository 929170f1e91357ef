"""Test objects of known angle: pile images, pile photographs and cones of spheres.

These generate inputs whose true angle of repose is known exactly, for the
measurement's tests and for checking the pipeline on new settings.
"""

from __future__ import annotations

import numpy as np


def pile_heights(u: np.ndarray, toe_left: float, left_angle: float, right_angle: float,
                 height: float, top_width: float = 0.0) -> np.ndarray:
    """Height of a triangular (``top_width = 0``) or trapezoidal pile above the floor.

    The left flank rises at ``left_angle`` (rad) from ``toe_left``, the right
    flank falls at ``right_angle`` after a flat top of ``top_width``; units of
    ``u``, ``toe_left``, ``height`` and ``top_width`` are the same (pixels or m).
    """
    toe_right = toe_left + height / np.tan(left_angle) + top_width + height / np.tan(right_angle)
    h = np.minimum(np.tan(left_angle) * (u - toe_left), np.tan(right_angle) * (toe_right - u))
    return np.clip(np.minimum(h, height), 0.0, None)


def pile_mask(shape: tuple[int, int], left_angle: float, right_angle: float | None = None,
              height: float = 200.0, top_width: float = 0.0, floor_row: int | None = None,
              toe_left: float | None = None) -> np.ndarray:
    """Binary image (True = pile) of a triangular or trapezoidal pile on a floor.

    Pixels are point-sampled at their centres.  ``height``, ``top_width`` and
    ``toe_left`` in pixels; the floor line is the top edge of row
    ``floor_row`` (default: the bottom edge of the image); angles in rad.
    Rows below the floor line are False (the floor is not drawn).
    """
    rows, cols = shape
    right_angle = left_angle if right_angle is None else right_angle
    floor_line = rows if floor_row is None else floor_row
    if toe_left is None:
        base = height / np.tan(left_angle) + top_width + height / np.tan(right_angle)
        toe_left = 0.5 * (cols - base)
    u = np.arange(cols) + 0.5
    z = floor_line - (np.arange(rows) + 0.5)
    h = pile_heights(u, toe_left, left_angle, right_angle, height, top_width)
    return (z[:, None] >= 0.0) & (z[:, None] <= h[None, :])


def pile_photo(mask: np.ndarray, pile: float = 0.25, background: float = 0.8,
               floor: float | None = None, floor_row: int | None = None,
               gradient: tuple[float, float] = (0.0, 0.0), noise: float = 0.0,
               blur: float = 0.0, seed: int = 0) -> np.ndarray:
    """A synthetic greyscale photograph (uint8) of the pile in ``mask``.

    ``pile``, ``background`` and ``floor`` are reflectances in [0, 1]; rows
    from ``floor_row`` down show the floor.  The lighting multiplies the
    reflectance by ``1 + gx (x - 1/2) + gy (y - 1/2)`` (x, y the position in
    the frame from 0 to 1, y downwards), then Gaussian blur (sigma ``blur``
    pixels) and additive Gaussian noise (sigma ``noise``) are applied.
    """
    from scipy import ndimage

    rows, cols = mask.shape
    img = np.full(mask.shape, float(background))
    if floor is not None:
        if floor_row is None:
            raise ValueError("a floor reflectance needs floor_row")
        img[floor_row:, :] = float(floor)
    img[mask] = float(pile)
    x = (np.arange(cols) + 0.5) / cols
    y = (np.arange(rows) + 0.5) / rows
    img *= 1.0 + gradient[0] * (x[None, :] - 0.5) + gradient[1] * (y[:, None] - 0.5)
    if blur > 0.0:
        img = ndimage.gaussian_filter(img, blur)
    if noise > 0.0:
        img = img + np.random.default_rng(seed).normal(0.0, noise, img.shape)
    return np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)


def cone_of_spheres(angle: float, height: float, r_min: float, r_max: float,
                    candidates: int = 40000, seed: int = 0, centre=(0.0, 0.0), floor_z: float = 0.0):
    """Non-overlapping spheres packed at random under the surface of a cone.

    The cone's apex is ``height`` (m) above the floor and its flanks rise at
    ``angle`` (rad) to the horizontal.  Random sequential addition: candidate
    spheres (radius uniform in ``[r_min, r_max]`` m) are drawn uniformly in
    the cone, a quarter of them resting on the floor (z = r), and each is kept
    when it overlaps no sphere kept before.  A candidate is admitted only if it
    lies wholly under the cone surface and above the floor,
    ``(height - z - rho tan(angle)) cos(angle) >= r`` and ``z >= r``
    (``rho`` its distance from the axis), so the pile's silhouette from any
    horizontal direction lies inside the triangle of slope ``tan(angle)``.

    Returns
    -------
    centres : (n, 3) array (m); radii : (n,) array (m)
    """
    if not 0.0 < r_min <= r_max:
        raise ValueError(f"need 0 < r_min <= r_max; got {r_min!r}, {r_max!r}")
    rng = np.random.default_rng(seed)
    tan = np.tan(angle)
    base = height / tan
    n = int(candidates)
    rho = base * np.sqrt(rng.uniform(0.0, 1.0, n))
    theta = rng.uniform(0.0, 2.0 * np.pi, n)
    r = rng.uniform(r_min, r_max, n)
    z = rng.uniform(0.0, height, n)
    on_floor = np.arange(n) < n // 4
    z[on_floor] = r[on_floor]
    c = np.column_stack([rho * np.cos(theta), rho * np.sin(theta), z])
    ok = ((height - z - rho * tan) * np.cos(angle) >= r) & (z >= r)
    c, r = c[ok], r[ok]

    cell = 2.0 * r_max
    grid: dict[tuple[int, int, int], list[int]] = {}
    kept: list[int] = []
    keys = np.floor(c / cell).astype(np.int64)
    for i in range(c.shape[0]):
        kx, ky, kz = (int(k) for k in keys[i])
        near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                for j in grid.get((kx + dx, ky + dy, kz + dz), ())]
        if near:
            d = np.linalg.norm(c[near] - c[i], axis=1)
            if np.any(d < r[near] + r[i]):
                continue
        grid.setdefault((kx, ky, kz), []).append(i)
        kept.append(i)
    c, r = c[kept].copy(), r[kept].copy()
    c[:, 0] += centre[0]
    c[:, 1] += centre[1]
    c[:, 2] += floor_z
    return c, r
