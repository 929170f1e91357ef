"""Angle of repose of a pile: from simulated spheres or from a photograph.

Public API of :mod:`beetdem.measure`.  Both routes end in the same boundary
and flank-fit pipeline (:mod:`beetdem.measure.profile`), the paper's method
of section 3.4.1 (Fig. 9): side view -> binary image -> upper boundary ->
points on the stable inclined region -> straight-line fit -> angle from the
slope.  Angles are in radians; ``*_deg`` properties give degrees.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .photo import Segmentation, segment_pile
from .profile import (DEFAULT_HIGH_FRACTION, DEFAULT_LOW_FRACTION, DEFAULT_MIN_POINTS,
                      FlankFit, ProfileMeasurement, measure_profile)
from .silhouette import DEFAULT_PIXEL, Silhouette, render_silhouette, view_azimuths


@dataclass(frozen=True)
class SpherePileAngle:
    """Angle of repose of a sphere pile over several azimuthal views.

    Attributes
    ----------
    mean, std : mean and sample standard deviation (ddof = 1) of all flank angles (rad).
    flank_angles : (2 k,) angles (rad): left and right flank of each view in turn.
    azimuths : (k,) viewing azimuths (rad).
    views : per-view measurements (boundary, fits) in view order.
    silhouettes : the rendered views.
    pixel, floor_z, low_fraction, high_fraction : the settings used (m, m, -, -).
    toe_height, apex_depth : the window's lengths used (m; 0 = fractions only).
    """

    mean: float
    std: float
    flank_angles: tuple[float, ...]
    azimuths: tuple[float, ...]
    views: tuple[ProfileMeasurement, ...]
    silhouettes: tuple[Silhouette, ...]
    pixel: float
    floor_z: float
    low_fraction: float
    high_fraction: float
    toe_height: float = 0.0
    apex_depth: float = 0.0

    @property
    def mean_deg(self) -> float:
        return float(np.degrees(self.mean))

    @property
    def std_deg(self) -> float:
        return float(np.degrees(self.std))

    @property
    def flank_angles_deg(self) -> np.ndarray:
        return np.degrees(np.asarray(self.flank_angles))


@dataclass(frozen=True)
class ImagePileAngle:
    """Left and right angles of repose measured on one side view (rad).

    ``segmentation`` is ``None`` when a binary mask was given directly.
    """

    left: FlankFit
    right: FlankFit
    measurement: ProfileMeasurement
    segmentation: Segmentation | None

    @property
    def mean(self) -> float:
        return 0.5 * (self.left.angle + self.right.angle)

    @property
    def left_deg(self) -> float:
        return self.left.angle_deg

    @property
    def right_deg(self) -> float:
        return self.right.angle_deg

    @property
    def mean_deg(self) -> float:
        return float(np.degrees(self.mean))


def angle_of_repose_from_spheres(
    centres,
    radii,
    floor_z: float = 0.0,
    azimuths=8,
    pixel: float = DEFAULT_PIXEL,
    low_fraction: float = DEFAULT_LOW_FRACTION,
    high_fraction: float = DEFAULT_HIGH_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
    toe_height: float = 0.0,
    apex_depth: float = 0.0,
) -> SpherePileAngle:
    """Angle of repose of a pile of spheres, as mean +- std over flanks of several views.

    Parameters
    ----------
    centres : (n, 3) sphere centres (m), z up.
    radii : (n,) sphere radii (m).
    floor_z : floor height (m) the pile rests on.
    azimuths : number of viewing directions spread evenly over 180 degrees,
        or explicit azimuths (rad).  Each view gives a left and a right flank.
    pixel : silhouette pixel size (m).
    low_fraction, high_fraction : the stable inclined region, as fractions of
        each view's apex height (rule: :mod:`beetdem.measure.profile`).
    min_points : fewest boundary points per flank.
    toe_height, apex_depth : (m) the region also starts at least ``toe_height`` above
        the floor and ends at least ``apex_depth`` below each view's apex
        (:func:`beetdem.measure.profile.stable_window`; 0 = fractions only).  The
        experiments pass 1.5 and 1 root diameters (a one-root apron of rolled-out
        roots lies below the first, the rounded apex above the second).

    Returns
    -------
    SpherePileAngle
    """
    phis = view_azimuths(azimuths)
    views, sils, angles = [], [], []
    for phi in phis:
        sil = render_silhouette(centres, radii, float(phi), pixel=pixel, floor_z=floor_z)
        try:
            m = measure_profile(sil.mask, floor_line=sil.floor_line, low_fraction=low_fraction,
                                high_fraction=high_fraction, min_points=min_points,
                                toe_height=toe_height / pixel, apex_depth=apex_depth / pixel)
        except ValueError as exc:
            raise ValueError(f"view at azimuth {np.degrees(phi):.1f} deg: {exc}") from exc
        views.append(m)
        sils.append(sil)
        angles += [m.left.angle, m.right.angle]
    a = np.asarray(angles)
    return SpherePileAngle(
        mean=float(a.mean()), std=float(a.std(ddof=1)) if a.size > 1 else 0.0,
        flank_angles=tuple(float(x) for x in a), azimuths=tuple(float(p) for p in phis),
        views=tuple(views), silhouettes=tuple(sils), pixel=float(pixel), floor_z=float(floor_z),
        low_fraction=float(low_fraction), high_fraction=float(high_fraction),
        toe_height=float(toe_height), apex_depth=float(apex_depth),
    )


def angle_of_repose_from_image(
    image,
    polarity: str = "auto",
    floor_line: float | None = None,
    low_fraction: float = DEFAULT_LOW_FRACTION,
    high_fraction: float = DEFAULT_HIGH_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
    toe_height: float = 0.0,
    apex_depth: float = 0.0,
) -> ImagePileAngle:
    """Left and right angles of repose of the pile in one side view.

    Parameters
    ----------
    image : a path to a PNG/JPEG photograph, a greyscale or RGB array (segmented
        by :func:`beetdem.measure.photo.segment_pile`), or a 2-D bool array taken
        as the binary pile image itself (True = pile).
    polarity : for photographs: ``"auto"``, ``"dark"`` or ``"light"`` pile.
    floor_line : row coordinate (pixel edges) of the floor, overriding the
        detected one; ``None`` = detected (photographs) or the pile's lowest row.
    low_fraction, high_fraction, min_points : see :func:`angle_of_repose_from_spheres`.
    toe_height, apex_depth : as there, in pixels (0 = fractions only).

    Square pixels are assumed; the angle needs no scale.
    """
    segmentation = None
    if isinstance(image, (str, Path)) or np.asarray(image).dtype != bool:
        segmentation = segment_pile(image, polarity=polarity)
        mask = segmentation.mask
        if floor_line is None:
            floor_line = segmentation.floor_line
    else:
        mask = np.asarray(image)
    m = measure_profile(mask, floor_line=floor_line, low_fraction=low_fraction,
                        high_fraction=high_fraction, min_points=min_points,
                        toe_height=toe_height, apex_depth=apex_depth)
    return ImagePileAngle(left=m.left, right=m.right, measurement=m, segmentation=segmentation)
