"""Angle-of-repose measurement from side views (the paper's section 3.4.1, Fig. 9).

Knows nothing of the DEM engine: numpy, scipy and pillow only.

- :mod:`~beetdem.measure.silhouette` — binary side views of sphere piles.
- :mod:`~beetdem.measure.profile` — main pile, upper boundary, stable region, flank fits.
- :mod:`~beetdem.measure.photo` — greyscale, lighting correction, Otsu threshold, floor line.
- :mod:`~beetdem.measure.repose` — the public entry points below.
- :mod:`~beetdem.measure.synthetic` — test objects of known angle.
- :mod:`~beetdem.measure.plot` — the view with its boundary and fitted lines (matplotlib, optional).
"""

from .repose import (ImagePileAngle, SpherePileAngle, angle_of_repose_from_image,
                     angle_of_repose_from_spheres)

__all__ = [
    "ImagePileAngle",
    "SpherePileAngle",
    "angle_of_repose_from_image",
    "angle_of_repose_from_spheres",
]
