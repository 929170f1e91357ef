"""Side-view binary silhouettes of a pile of spheres.

A pile is given as sphere centres ``(n, 3)`` and radii ``(n,)`` in metres,
z pointing up, resting on a horizontal floor at ``z = floor_z``.  It is seen
along a horizontal viewing direction at azimuth ``phi`` (rad, from the x axis
towards y) and projected orthographically onto the vertical plane normal to
that direction.  A sphere projects onto a disc of its own radius centred at
``(u, z)`` with the image's horizontal coordinate

    u = -x sin(phi) + y cos(phi),

i.e. ``u`` increases to the viewer's right when looking along
``d = (cos phi, sin phi, 0)``.  The views at ``phi`` and ``phi + pi`` are
mirror images, so azimuths spread over 180 degrees see every flank once.

The image follows the photograph convention: row 0 is the top, rows grow
downwards; the bottom edge of the last row lies exactly on the floor.  A pixel
is pile (True) when its centre lies inside at least one projected disc
(point sampling), so the top edge of a column's top-most pile pixel is an
unbiased estimate of the silhouette's upper boundary in that column.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_PIXEL = 0.002
MAX_PIXELS = 200_000_000
"""Largest silhouette image rendered (≈ 1.6 GB of int32 differences): a larger one means a
sphere far from the pile (a body ejected by the simulation) and is refused with its position."""
"""Default pixel size of rendered silhouettes (m); 2 mm is ~1/20 of a beet element radius."""


@dataclass(frozen=True)
class Silhouette:
    """A rendered side view of a sphere pile.

    Attributes
    ----------
    mask : (rows, cols) bool array, True where the pile is seen; row 0 at the top.
    pixel : pixel size (m), square pixels.
    u0 : horizontal coordinate (m) of the left edge of column 0.
    floor_z : height (m) of the floor, which is the bottom edge of the last row.
    azimuth : viewing azimuth (rad).
    """

    mask: np.ndarray
    pixel: float
    u0: float
    floor_z: float
    azimuth: float

    @property
    def floor_line(self) -> float:
        """Row coordinate (pixel edges, downwards) of the floor: the image's bottom edge."""
        return float(self.mask.shape[0])


def _check_spheres(centres, radii) -> tuple[np.ndarray, np.ndarray]:
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if centres.ndim != 2 or centres.shape[1] != 3:
        raise ValueError(f"centres must have shape (n, 3); got {centres.shape}")
    if radii.shape != (centres.shape[0],):
        raise ValueError(f"radii must have shape ({centres.shape[0]},); got {radii.shape}")
    if centres.shape[0] == 0:
        raise ValueError("no spheres given (centres is empty)")
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii))):
        raise ValueError("centres and radii must be finite")
    if np.any(radii <= 0.0):
        raise ValueError(f"radii must be positive; smallest is {radii.min()!r}")
    return centres, radii


def render_silhouette(
    centres,
    radii,
    azimuth: float,
    pixel: float = DEFAULT_PIXEL,
    floor_z: float = 0.0,
    margin: float | None = None,
) -> Silhouette:
    """Render the binary side view of a sphere pile at one azimuth.

    Parameters
    ----------
    centres : (n, 3) array, sphere centres (m), z up.
    radii : (n,) array, sphere radii (m).
    azimuth : viewing azimuth ``phi`` (rad); the view direction is (cos phi, sin phi, 0).
    pixel : pixel size (m).
    floor_z : floor height (m); parts of spheres below it are not drawn.
    margin : empty border (m) left of, right of and above the pile; default 5 pixels.

    Returns
    -------
    Silhouette
        Columns span the projected extent of all spheres plus ``margin``; rows
        span from the floor to above the highest sphere top.

    Notes
    -----
    For every sphere and every column whose centre ``u_j`` lies within the
    projected disc, the disc's chord ``z_c +- sqrt(r^2 - (u_j - u_c)^2)`` is
    filled.  The fill is vectorised with a per-column difference array
    (+1 at the chord's first row, -1 after its last, cumulative sum down the
    rows), so the cost is proportional to the number of (sphere, column) pairs.
    """
    centres, radii = _check_spheres(centres, radii)
    if not (np.isfinite(pixel) and pixel > 0.0):
        raise ValueError(f"pixel must be a positive length in metres; got {pixel!r}")
    if not np.isfinite(floor_z):
        raise ValueError(f"floor_z must be finite; got {floor_z!r}")
    margin = 5.0 * pixel if margin is None else float(margin)
    if margin < 0.0:
        raise ValueError(f"margin must be >= 0; got {margin!r}")

    above = centres[:, 2] + radii > floor_z
    if not np.any(above):
        raise ValueError(f"no sphere reaches above the floor at z = {floor_z!r} m")
    c, r = centres[above], radii[above]
    u = -c[:, 0] * np.sin(azimuth) + c[:, 1] * np.cos(azimuth)
    z = c[:, 2]

    u0 = float(np.min(u - r)) - margin
    n_cols = int(np.ceil((float(np.max(u + r)) + margin - u0) / pixel))
    n_rows = max(1, int(np.ceil((float(np.max(z + r)) + margin - floor_z) / pixel)))
    z_top = floor_z + n_rows * pixel
    if n_rows * n_cols > MAX_PIXELS:
        far = int(np.argmax(np.maximum(np.abs(u - np.median(u)), z - floor_z)))
        k = int(np.flatnonzero(above)[far])
        raise ValueError(f"the spheres span {n_cols * pixel:.4g} m x {n_rows * pixel:.4g} m "
                         f"({n_cols} x {n_rows} pixels of {pixel} m, over {MAX_PIXELS}): sphere {k} "
                         f"at {tuple(round(float(x), 3) for x in centres[k])} m lies far from the "
                         "others — a body thrown out of the scene?")

    # Columns whose centres fall inside each disc: j in [j_lo, j_hi].
    j_lo = np.ceil((u - r - u0) / pixel - 0.5).astype(np.int64)
    j_hi = np.floor((u + r - u0) / pixel - 0.5).astype(np.int64)
    counts = np.clip(j_hi - j_lo + 1, 0, None)
    owner = np.repeat(np.arange(u.size), counts)
    starts = np.repeat(j_lo, counts)
    offsets = np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)
    cols = starts + offsets
    du = u0 + (cols + 0.5) * pixel - u[owner]
    half = np.sqrt(np.clip(r[owner] ** 2 - du**2, 0.0, None))
    # Rows whose centres z_i = z_top - (i + 0.5) pixel lie in [z - half, z + half].
    i_first = np.ceil((z_top - (z[owner] + half)) / pixel - 0.5).astype(np.int64)
    i_last = np.floor((z_top - (z[owner] - half)) / pixel - 0.5).astype(np.int64)
    i_first = np.clip(i_first, 0, n_rows)
    i_last = np.clip(i_last, -1, n_rows - 1)
    keep = (i_last >= i_first) & (cols >= 0) & (cols < n_cols)
    cols, i_first, i_last = cols[keep], i_first[keep], i_last[keep]

    diff = np.zeros((n_rows + 1, n_cols), dtype=np.int32)
    np.add.at(diff, (i_first, cols), 1)
    np.add.at(diff, (i_last + 1, cols), -1)
    mask = np.cumsum(diff[:-1], axis=0) > 0
    return Silhouette(mask=mask, pixel=float(pixel), u0=u0, floor_z=float(floor_z),
                      azimuth=float(azimuth))


def view_azimuths(azimuths) -> np.ndarray:
    """Viewing azimuths (rad): an integer ``k`` gives ``k`` directions evenly over [0, pi).

    A sequence is taken as explicit azimuths in radians.
    """
    if isinstance(azimuths, (int, np.integer)):
        if azimuths < 1:
            raise ValueError(f"the number of azimuths must be >= 1; got {azimuths!r}")
        return np.arange(int(azimuths)) * (np.pi / int(azimuths))
    values = np.asarray(azimuths, dtype=float).ravel()
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f"azimuths must be a positive count or finite angles in rad; got {azimuths!r}")
    return values
