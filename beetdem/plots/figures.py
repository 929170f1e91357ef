"""Every figure of one regenerated folder (``beetdem reproduce`` → ``--out/figures``).

fig6_restitution.png, fig7_static_friction.png, fig8_rolling_friction.png
    beet–steel fit curves, points and target (Figs. 6–8) from Tables 2–4.
fig10_response_surfaces.png
    Eq. 9 (the model of Y) over each pair of factors, third at its centre (Fig. 10).
fig10_angle_surfaces.png
    the same for the model of the simulated angle itself (the smooth response).
pile_silhouettes.png
    a pile's views with boundary and fitted flank lines, when a pile's element
    spheres are given (the stored runs keep angles only, not positions).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .fits import plot_fit_curves
from .mpl import PlotUnavailable, matplotlib_missing
from .pile import plot_pile_silhouettes
from .surfaces import plot_response_surfaces


def write_figures(folder, figures_dir, pile=None) -> tuple[list[Path], list[str]]:
    """Draw every figure whose inputs are in ``folder`` into ``figures_dir``.

    Parameters
    ----------
    folder : a regenerated folder (table2.csv … table7.csv, beet_steel_fits.csv).
    figures_dir : where the PNGs go (created).
    pile : optional ``(centres (n, 3) m, radii (n,) m[, number of views[, toe height m,
        apex depth m]]])`` of a settled pile (default 4 views over 180°, and the 15–85 %
        window alone; :func:`beetdem.measure.angle_of_repose_from_spheres`).

    Returns
    -------
    (paths written, one line per figure left out and why)

    Raises
    ------
    PlotUnavailable
        If matplotlib is not installed (nothing is drawn).
    """
    reason = matplotlib_missing()
    if reason:
        raise PlotUnavailable(reason)
    folder, figures_dir = Path(folder), Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    skipped: list[str] = []
    try:
        written += plot_fit_curves(folder, figures_dir)
    except FileNotFoundError as exc:
        skipped.append(f"Figs. 6-8 left out: {exc}")
    t6, t7 = folder / "table6.csv", folder / "table7.csv"
    if t6.is_file() and t7.is_file():
        table6, table7 = pd.read_csv(t6), pd.read_csv(t7)
        written.append(plot_response_surfaces(table7, table6, figures_dir / "fig10_response_surfaces.png"))
        if "simulated_angle_deg" in table7.columns:
            written.append(plot_response_surfaces(table7, table6, figures_dir / "fig10_angle_surfaces.png",
                                                  response="simulated_angle_deg"))
    else:
        skipped.append(f"Fig. 10 left out: {t6.name} or {t7.name} not in {folder}")
    if pile is not None:
        centres, radii, *views = pile
        toe, apex = (views[1], views[2]) if len(views) >= 3 else (0.0, 0.0)
        path, _ = plot_pile_silhouettes(centres, radii, figures_dir / "pile_silhouettes.png",
                                        azimuths=int(views[0]) if views else 4,
                                        toe_height=toe, apex_depth=apex)
        written.append(path)
    else:
        skipped.append("pile silhouettes left out: no pile's element positions given")
    return written, skipped
