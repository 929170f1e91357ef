"""Drawing a measured view: the image, its pile boundary and the two fitted flank lines.

matplotlib is an optional extra (``pip install beetdem[plot]``); it is
imported only when a figure is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .profile import ProfileMeasurement


def _figure_class():
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "plotting needs matplotlib, an optional extra: pip install 'beetdem[plot]'"
        ) from exc
    return Figure, FigureCanvasAgg


def _draw(ax, image: np.ndarray, measurement: ProfileMeasurement, legend: bool = True) -> None:
    img = np.asarray(image)
    rows, cols = img.shape[:2]
    ax.imshow(img.astype(float) if img.dtype == bool else img, cmap="gray",
              extent=(0, cols, rows, 0), interpolation="nearest")
    b = measurement.boundary
    ax.plot(b.u, b.top_rows, color="tab:orange", lw=1.0, label="upper boundary")
    ax.axhline(b.floor_line, color="tab:blue", lw=0.8, ls="--", label="floor line")
    for fit, colour in ((measurement.left, "tab:red"), (measurement.right, "tab:green")):
        u = np.array([fit.u.min(), fit.u.max()])
        ax.plot(u, b.floor_line - (fit.intercept + fit.slope * u), color=colour, lw=2.0,
                label=f"{fit.side} flank {fit.angle_deg:.2f}\N{DEGREE SIGN} "
                      f"(R\N{SUPERSCRIPT TWO} {fit.r_squared:.3f}, {fit.n_points} pts)")
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    if legend:
        ax.legend(loc="upper right", fontsize="small")


def plot_measurement(image: np.ndarray, measurement: ProfileMeasurement, out_path,
                     title: str | None = None) -> Path:
    """Save ``image`` with the main pile's upper boundary and both fitted lines drawn.

    Parameters
    ----------
    image : 2-D grey (or bool) array or (h, w, 3) colour array, the view measured.
    measurement : the :class:`ProfileMeasurement` of that view (pixel coordinates).
    out_path : where to write the figure (format from the suffix, e.g. ``.png``).
    title : figure title; default lists both angles in degrees.

    Returns
    -------
    The path written.
    """
    Figure, FigureCanvasAgg = _figure_class()
    rows, cols = np.asarray(image).shape[:2]
    fig = Figure(figsize=(8.0, 8.0 * rows / cols + 0.6), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    _draw(ax, image, measurement)
    ax.set_xlabel("column (pixels)")
    ax.set_ylabel("row (pixels)")
    ax.set_title(title or f"angle of repose: left {measurement.left.angle_deg:.2f}\N{DEGREE SIGN}, "
                          f"right {measurement.right.angle_deg:.2f}\N{DEGREE SIGN}")
    out = Path(out_path)
    fig.savefig(out)
    return out


def plot_sphere_views(result, out_path, columns: int = 2) -> Path:
    """Save every rendered view of a :class:`~beetdem.measure.repose.SpherePileAngle` in a grid.

    Each panel shows the silhouette, its boundary and both fitted lines, titled
    with the azimuth; the figure title gives the mean +- std over all flanks.
    """
    Figure, FigureCanvasAgg = _figure_class()
    n = len(result.views)
    nrows = int(np.ceil(n / columns))
    rows, cols = result.silhouettes[0].mask.shape
    fig = Figure(figsize=(5.0 * columns, (5.0 * rows / cols + 0.5) * nrows + 0.6), dpi=100)
    FigureCanvasAgg(fig)
    for k, (sil, view) in enumerate(zip(result.silhouettes, result.views)):
        ax = fig.add_subplot(nrows, columns, k + 1)
        _draw(ax, sil.mask, view, legend=False)
        ax.set_title(f"azimuth {np.degrees(sil.azimuth):.1f}\N{DEGREE SIGN}: "
                     f"{view.left.angle_deg:.1f}\N{DEGREE SIGN} / {view.right.angle_deg:.1f}\N{DEGREE SIGN}",
                     fontsize="small")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(f"angle of repose {result.mean_deg:.2f} \N{PLUS-MINUS SIGN} {result.std_deg:.2f}"
                 f"\N{DEGREE SIGN} over {len(result.flank_angles)} flanks "
                 f"({result.pixel * 1e3:g} mm pixels)")
    out = Path(out_path)
    fig.savefig(out)
    return out
