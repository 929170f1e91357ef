"""Figures of the regenerated results (matplotlib, an optional extra, imported lazily).

- :mod:`~beetdem.plots.fits` — the three beet–steel fit curves with their points
  and the measured target (the paper's Figs. 6–8), rebuilt from the regenerated
  Tables 2–4 and ``beet_steel_fits.csv`` and drawn by
  :func:`beetdem.calibrate.beet_steel.plot_fits`.
- :mod:`~beetdem.plots.surfaces` — response surfaces of Eq. 9 like Fig. 10: the
  quadratic model refitted to the regenerated Table 7, over each pair of
  factors with the third at its centre.
- :mod:`~beetdem.plots.pile` — a simulated pile's silhouettes with their upper
  boundary and fitted flank lines (:mod:`beetdem.measure`).
- :mod:`~beetdem.plots.figures` — all of them for one regenerated folder
  (``beetdem reproduce`` writes them into ``--out/figures``).

:func:`matplotlib_missing` says, in one line, why figures cannot be drawn
(``None`` when they can).
"""

from .mpl import PlotUnavailable, matplotlib_missing

__all__ = ["PlotUnavailable", "matplotlib_missing"]
