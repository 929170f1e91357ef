"""A simulated pile's side views with their upper boundary and fitted flank lines.

The angle is measured exactly as in the pipeline
(:func:`beetdem.measure.angle_of_repose_from_spheres`: rendered silhouettes,
upper boundary, stable inclined region, a straight line on each flank) and the
views are drawn by :func:`beetdem.measure.plot.plot_sphere_views`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beetdem.measure import angle_of_repose_from_spheres

from .mpl import PlotUnavailable, matplotlib_missing


def plot_pile_silhouettes(centres, radii, out_path, azimuths: int = 4, floor_z: float = 0.0,
                          columns: int = 2, toe_height: float = 0.0, apex_depth: float = 0.0):
    """Measure the pile of spheres and save its views with the fitted lines.

    Parameters
    ----------
    centres : (n, 3) element-sphere centres [m], z up; radii : (n,) radii [m].
    out_path : figure file (format from the suffix).
    azimuths : number of viewing directions over 180°.
    floor_z : floor height [m].
    toe_height, apex_depth : the stable region's lengths [m]
        (:func:`beetdem.measure.angle_of_repose_from_spheres`; 0 = fractions only).

    Returns
    -------
    (path written, :class:`~beetdem.measure.SpherePileAngle` measured)
    """
    reason = matplotlib_missing()
    if reason:
        raise PlotUnavailable(reason)
    from beetdem.measure.plot import plot_sphere_views

    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if centres.ndim != 2 or centres.shape[1] != 3 or radii.shape != (centres.shape[0],):
        raise ValueError(f"need centres (n, 3) and radii (n,), got {centres.shape} and {radii.shape}")
    angle = angle_of_repose_from_spheres(centres, radii, floor_z=floor_z, azimuths=azimuths,
                                         toe_height=toe_height, apex_depth=apex_depth)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    plot_sphere_views(angle, out, columns=columns)
    return out, angle
