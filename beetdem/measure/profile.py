"""From a binary side view to the two flank angles of a pile.

The pipeline (the paper's section 3.4.1, Fig. 9c-d, made explicit):

1. **Main pile.**  Label the pile pixels (8-connectivity).  Among the
   components that reach the floor line, keep the one with the largest area;
   every other component (a root that rolled away, dust, a noise speck) is
   ignored, and so are the columns only it covers.
2. **Upper boundary.**  In every column of the main pile, the top edge of its
   top-most pixel; its height ``h`` above the floor line, in pixels.
3. **Stable inclined region.**  With ``H = max h`` (the apex), the *crest* is
   the set of columns with ``h > high_fraction * H``.  The flank points are
   taken level by level: for every height ``y`` (one per pixel row) with
   ``low_fraction * H <= y <= high_fraction * H``, walk outwards from the
   crest (leftwards from its left-most column for the left flank, rightwards
   from its right-most column for the right flank) to the *first* column
   whose boundary is below ``y``; the boundary crosses ``y`` at the edge
   between that column and the previous one.  These crossing points
   ``(u(y), y)`` are the boundary points of the stable inclined region.
4. **Fit.**  A least-squares straight line through each flank's points,
   regressing the crossing position on the level, ``u = a + c y`` (the level
   is exact, the position carries the quantisation and the surface's
   roughness, so this regression is the unbiased one); the slope of the
   flank is ``dh/du = 1 / c`` and the angle of repose ``arctan(1 / |c|)``.

Why the first crossing of each level: a root that rolled off the pile and
lies on the floor near the toe reaches a height of a root diameter, often
20-30 % of the pile's height.  A naive window that takes *every* boundary
column with ``0.15 H <= h <= 0.85 H`` includes its top and fits a line from
the flank out to the stray root, flattening the angle dramatically (a Yade
run here gave 8 degrees for a 32-degree pile; the test suite reproduces
9 degrees that way).  Step 1 removes roots that are detached in the image.
A root that touches the toe in the view (it lies in front of or behind the
pile, or against it) is joined to the main pile, but it can only move the
crossings of levels below the saddle between it and the pile, which is low;
every level above the saddle is first crossed on the pile's own flank.  The
same holds for anything lying on a floor that segments as pile.  The apex is
excluded because a heap's top is rounded (or flattened by a lifted
cylinder); the toe because roots that rolled out form a tail there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

DEFAULT_LOW_FRACTION = 0.15
"""Lower end of the stable inclined region, as a fraction of the pile's height."""
DEFAULT_HIGH_FRACTION = 0.85
"""Upper end of the stable inclined region, as a fraction of the pile's height."""
DEFAULT_MIN_POINTS = 10
"""Fewest boundary points a flank fit accepts."""

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Boundary:
    """Upper boundary of the main pile.

    Attributes
    ----------
    columns : (m,) int array, image columns covered by the main pile (ascending).
    top_rows : (m,) int array, top-most main-pile row in each of those columns.
    heights : (m,) float array, height of the boundary above the floor line (pixels).
    floor_line : row coordinate of the floor (pixel edges, downwards).
    """

    columns: np.ndarray
    top_rows: np.ndarray
    heights: np.ndarray
    floor_line: float

    @property
    def u(self) -> np.ndarray:
        """Column centres (pixels from the image's left edge)."""
        return self.columns + 0.5


@dataclass(frozen=True)
class FlankFit:
    """Straight-line fit to one flank, in pixel coordinates (``u`` right, ``h`` up).

    The line is ``h = intercept + slope * u``; ``angle`` (rad) is positive for a
    flank falling away from the apex.  ``u`` and ``h`` hold the fitted points;
    ``r_squared`` is that of the fit ``u = a + c h``.
    """

    side: str
    angle: float
    slope: float
    intercept: float
    r_squared: float
    u: np.ndarray
    h: np.ndarray

    @property
    def angle_deg(self) -> float:
        return float(np.degrees(self.angle))

    @property
    def n_points(self) -> int:
        return int(self.u.size)


@dataclass(frozen=True)
class ProfileMeasurement:
    """Both flank fits of one binary view, with what they were computed from."""

    boundary: Boundary
    main_mask: np.ndarray
    apex_height: float
    left: FlankFit
    right: FlankFit
    low_fraction: float
    high_fraction: float


def check_mask(mask) -> np.ndarray:
    """Validate a binary pile image: 2-D, non-empty, with both pile and background."""
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise ValueError(f"a pile image must be 2-D; got shape {mask.shape}")
    if mask.size == 0:
        raise ValueError(f"the pile image is empty (shape {mask.shape})")
    mask = mask.astype(bool)
    if not mask.any():
        raise ValueError("no pile in the image: no pixel is marked as pile")
    if mask.all():
        raise ValueError("the whole image is pile: no background to find a boundary against")
    return mask


def main_pile(mask, floor_line: float | None = None, floor_tolerance: int | None = None):
    """The connected component taken as the pile, and the floor line.

    Parameters
    ----------
    mask : 2-D bool array, True = pile.
    floor_line : row coordinate (pixel edges, downwards) of the floor.  ``None``:
        the largest component is the pile and the floor is the bottom edge of
        its lowest row.
    floor_tolerance : rows; a component reaches the floor when its lowest row's
        bottom edge is within this many rows of ``floor_line``.  Default: 2 % of
        the image height, at least 2.

    Returns
    -------
    (main_mask, floor_line)
    """
    mask = check_mask(mask)
    labels, n = ndimage.label(mask, structure=_EIGHT)
    index = np.arange(1, n + 1)
    areas = ndimage.sum_labels(mask, labels, index)
    lowest = np.array([sl[0].stop - 1 for sl in ndimage.find_objects(labels)], dtype=float)
    if floor_line is None:
        best = int(index[np.argmax(areas)])
        floor_line = float(lowest[best - 1] + 1)
    else:
        floor_line = float(floor_line)
        if not (0.0 < floor_line <= mask.shape[0]):
            raise ValueError(f"floor_line {floor_line!r} lies outside the image's {mask.shape[0]} rows")
        tol = max(2, int(round(0.02 * mask.shape[0]))) if floor_tolerance is None else int(floor_tolerance)
        touching = np.abs(lowest + 1 - floor_line) <= tol
        touching |= lowest + 1 > floor_line  # reaches below the floor line (a floor band)
        if not touching.any():
            raise ValueError(f"no pile component reaches the floor line at row {floor_line:g}")
        candidates = np.where(touching, areas, -1.0)
        best = int(index[np.argmax(candidates)])
        if areas[best - 1] < 0.5 * areas.max():
            raise ValueError(
                f"the largest pile component reaching the floor line (row {floor_line:g}) has "
                f"{areas[best - 1]:.0f} pixels, less than half the largest component "
                f"({areas.max():.0f}); the pile does not stand on the floor line given"
            )
    return labels == best, floor_line


def upper_boundary(main_mask: np.ndarray, floor_line: float) -> Boundary:
    """Top edge of the top-most pile pixel in every column the pile covers."""
    covered = main_mask.any(axis=0)
    columns = np.flatnonzero(covered)
    top_rows = np.argmax(main_mask[:, columns], axis=0)
    heights = floor_line - top_rows.astype(float)
    return Boundary(columns=columns, top_rows=top_rows, heights=heights, floor_line=float(floor_line))


def flank_points(boundary: Boundary, low_fraction: float, high_fraction: float, side: str,
                 image_width: int | None = None):
    """Crossing points ``(u, y)`` of one flank's stable inclined region (rule in the module doc).

    ``image_width`` (pixels) lets a flank that runs into the image's right edge be
    reported as an error (the left edge is column 0).

    Returns
    -------
    u : (m,) crossing positions (pixels from the image's left edge).
    y : (m,) levels (pixels above the floor line), one per pixel row of the window.
    """
    if not (0.0 <= low_fraction < high_fraction <= 1.0):
        raise ValueError(
            f"need 0 <= low_fraction < high_fraction <= 1; got {low_fraction!r}, {high_fraction!r}"
        )
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right'; got {side!r}")
    h, cols = boundary.heights, boundary.columns
    apex = float(np.max(h))
    if apex <= 0.0:
        raise ValueError("the pile has no height above the floor line")
    crest = np.flatnonzero(h > high_fraction * apex)
    if side == "left":
        outward = np.arange(crest[0] - 1, -1, -1)
        edge = cols[outward] + 1.0  # crossing between column i and the column inside it
        past_end = float(cols[0])  # beyond the pile's last column: its left edge
    else:
        outward = np.arange(crest[-1] + 1, h.size)
        edge = cols[outward].astype(float)
        past_end = float(cols[-1] + 1)
    levels = np.arange(np.ceil(low_fraction * apex), np.floor(high_fraction * apex) + 1.0)
    if outward.size == 0:
        first = np.zeros(levels.size, dtype=np.int64)
    else:
        running_min = np.minimum.accumulate(h[outward])
        first = np.searchsorted(-running_min, -levels, side="right")
    missing = first >= outward.size
    at_border = cols[0] == 0 if side == "left" else (image_width is not None and cols[-1] == image_width - 1)
    if missing.any() and at_border:
        raise ValueError(
            f"the pile's {side} flank runs out of the image above {low_fraction:.0%} of its "
            f"height: its {side} toe must be inside the frame"
        )
    u = np.full(levels.size, past_end)
    u[~missing] = edge[first[~missing]]
    return u, levels


def fit_flank(u: np.ndarray, y: np.ndarray, side: str, min_points: int = DEFAULT_MIN_POINTS) -> FlankFit:
    """Least-squares line ``u = a + c y`` through a flank's points and its angle.

    The flank's slope is ``dh/du = 1/c``; the angle is ``arctan2(1, c)`` on the
    left flank (rising towards the apex, ``c > 0``) and ``arctan2(1, -c)`` on the
    right.  R^2 = 1 - SS_res / SS_tot of that fit.
    """
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right'; got {side!r}")
    n = int(u.size)
    if n < max(3, min_points):
        raise ValueError(
            f"the {side} flank has only {n} boundary points in its stable inclined region "
            f"(need {max(3, min_points)}); is the pile too small in the image?"
        )
    ym, um = float(y.mean()), float(u.mean())
    syy = float(np.sum((y - ym) ** 2))
    c = float(np.sum((y - ym) * (u - um)) / syy)
    a = um - c * ym
    ss_res = float(np.sum((u - a - c * y) ** 2))
    ss_tot = float(np.sum((u - um) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0.0 else 0.0
    angle = float(np.arctan2(1.0, c if side == "left" else -c))
    slope = 1.0 / c if c != 0.0 else np.inf
    intercept = -a / c if c != 0.0 else np.nan
    return FlankFit(side=side, angle=angle, slope=float(slope), intercept=float(intercept),
                    r_squared=r2, u=np.asarray(u, dtype=float), h=np.asarray(y, dtype=float))


def measure_profile(
    mask,
    floor_line: float | None = None,
    low_fraction: float = DEFAULT_LOW_FRACTION,
    high_fraction: float = DEFAULT_HIGH_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
    floor_tolerance: int | None = None,
    toe_height: float = 0.0,
    apex_depth: float = 0.0,
) -> ProfileMeasurement:
    """Left and right angles of repose of the pile in a binary side view.

    Parameters
    ----------
    mask : 2-D bool array, True = pile, row 0 at the top.
    floor_line : row coordinate (pixel edges) of the floor; see :func:`main_pile`.
    low_fraction, high_fraction : the stable inclined region lies between these
        fractions of the apex height (see the module docstring for the rule).
    min_points : fewest boundary points per flank.
    floor_tolerance : see :func:`main_pile`.
    toe_height, apex_depth : lengths in pixels (0 = none, the default): the region
        also starts at least ``toe_height`` above the floor and ends at least
        ``apex_depth`` below the apex — :func:`stable_window`.

    The returned ``low_fraction``/``high_fraction`` are the fractions actually used.
    """
    main_mask, floor_line = main_pile(mask, floor_line, floor_tolerance)
    boundary = upper_boundary(main_mask, floor_line)
    apex = float(boundary.heights.max())
    low, high = stable_window(apex, low_fraction, high_fraction, toe_height, apex_depth, " px")
    fits = []
    for side in ("left", "right"):
        u, y = flank_points(boundary, low, high, side, main_mask.shape[1])
        fits.append(fit_flank(u, y, side, min_points))
    return ProfileMeasurement(boundary=boundary, main_mask=main_mask, apex_height=apex,
                              left=fits[0], right=fits[1], low_fraction=float(low),
                              high_fraction=float(high))


def stable_window(apex: float, low_fraction: float, high_fraction: float,
                  toe_height: float = 0.0, apex_depth: float = 0.0,
                  unit: str = "") -> tuple[float, float]:
    """The stable inclined region as fractions of the apex height ``apex``:
    ``max(low_fraction, toe_height / apex)`` to ``min(high_fraction, 1 − apex_depth / apex)``
    (``apex``, ``toe_height``, ``apex_depth`` in the same length unit).

    Why lengths as well as fractions: the roots that roll out of a small pile lie on the
    floor around it as an *apron* one root high.  Every level below the apron's height is
    first crossed at the apron's outer edge, far beyond the flank's toe, so a window that
    reaches down into it flattens the fit; 15 % of the height reaches into a one-root apron
    whenever the pile is less than about 7 roots high, so the fraction window alone made the
    angle of beetdem's 250–600-beet piles grow with their size (reference/paper/NOTES.md,
    "Why the angle grows with the pile").  A toe height of 1.5 root diameters keeps the
    window above the apron; the top root diameter is the rounded apex.  Refused (ValueError)
    when the pile is too low to leave a region (``unit`` names the length unit in the message).
    """
    if not (toe_height >= 0.0 and apex_depth >= 0.0):
        raise ValueError(f"toe_height and apex_depth must be >= 0; got {toe_height!r}, {apex_depth!r}")
    if apex <= 0.0:
        raise ValueError("the pile has no height above the floor line")
    low = max(float(low_fraction), toe_height / apex)
    high = min(float(high_fraction), 1.0 - apex_depth / apex)
    if not low < high:
        raise ValueError(
            f"the pile ({apex:.4g}{unit} high) is too low for its stable inclined region: "
            f"{toe_height:.4g}{unit} above the floor to {apex_depth:.4g}{unit} below the apex "
            "leaves nothing")
    return low, high
