"""Response surfaces of the Eq. 9 model, like the paper's Fig. 10.

Eq. 9 is the full quadratic in the coded factors A (e), B (μs), C (μr),

    Y = b0 + Σ bi xi + Σ bij xi xj + Σ bii xi²,

fitted by least squares (:func:`beetdem.stats.fit_quadratic_surface`) to the
23 runs of the regenerated Table 7.  Each panel shows Y over one pair of
factors on the ±α box of the design (α = 1.682, Table 6) with the third factor
at its centre (coded 0), axes in natural units (Table 6's linear coding).
"""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from beetdem.stats import fit_quadratic_surface, rotatable_alpha

from .mpl import new_figure

CODED = ("A", "B", "C")
FACTORS = ("restitution", "static_friction", "rolling_friction")
LABELS = {"restitution": "e (beet–beet)", "static_friction": "μs (beet–beet)",
          "rolling_friction": "μr (beet–beet)"}


def surface_from_table7(table7: pd.DataFrame, response: str = "relative_error_Y_pct"):
    """The quadratic model (Eq. 9) of ``response`` fitted to Table 7's coded points."""
    cols = [f"{c}_coded" for c in CODED]
    missing = [c for c in cols + [response] if c not in table7.columns]
    if missing:
        raise ValueError(f"Table 7 lacks column(s) {missing}")
    if len(table7) < 10:
        raise ValueError(f"a full quadratic in 3 factors needs at least 10 runs, Table 7 has {len(table7)}")
    return fit_quadratic_surface(table7[cols].to_numpy(float), table7[response].to_numpy(float), CODED)


def natural_axis(table6: pd.DataFrame, factor: str, coded) -> np.ndarray:
    """Natural values of ``factor`` at ``coded`` levels (Table 6's linear coding)."""
    levels = table6.sort_values("coded_level")
    return np.interp(coded, levels.coded_level.to_numpy(float), levels[factor].to_numpy(float))


def plot_response_surfaces(table7: pd.DataFrame, table6: pd.DataFrame, out_path,
                           response: str = "relative_error_Y_pct", grid: int = 31,
                           title: str | None = None) -> Path:
    """Save the three pair surfaces of the model of ``response`` (third factor at 0).

    Parameters
    ----------
    table7 : the CCD runs with ``A_coded``, ``B_coded``, ``C_coded`` and ``response``.
    table6 : the coding table (``coded_level`` and the natural factor columns).
    out_path : figure file (format from the suffix).
    response : ``relative_error_Y_pct`` (Eq. 9, Fig. 10) or ``simulated_angle_deg``.
    grid : points per axis.

    Returns
    -------
    The path written.
    """
    if grid < 3:
        raise ValueError(f"grid must be >= 3, got {grid}")
    surface = surface_from_table7(table7, response)
    a = rotatable_alpha(3)
    z = np.linspace(-a, a, grid)
    fig = new_figure(15.0, 5.0)
    zlabel = "Y [%]" if response == "relative_error_Y_pct" else response
    for k, (i, j) in enumerate(combinations(range(3), 2)):
        zi, zj = np.meshgrid(z, z, indexing="ij")
        pts = np.zeros((zi.size, 3))
        pts[:, i], pts[:, j] = zi.ravel(), zj.ravel()
        y = surface.predict(pts).reshape(zi.shape)
        xi = natural_axis(table6, FACTORS[i], zi)
        xj = natural_axis(table6, FACTORS[j], zj)
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        ax.plot_surface(xi, xj, y, cmap="viridis", linewidth=0, antialiased=True, alpha=0.9)
        ax.contour(xi, xj, y, zdir="z", offset=float(y.min()), cmap="viridis", linewidths=0.6)
        ax.set_xlabel(LABELS[FACTORS[i]], fontsize=8)
        ax.set_ylabel(LABELS[FACTORS[j]], fontsize=8)
        ax.set_zlabel(zlabel, fontsize=8)
        third = 3 - i - j
        ax.set_title(f"{CODED[i]}{CODED[j]} ({CODED[third]} = 0: "
                     f"{FACTORS[third]} {natural_axis(table6, FACTORS[third], 0.0):.3g})", fontsize=9)
        ax.tick_params(labelsize=7)
    r2 = surface.r_squared
    fig.suptitle(title or f"response surfaces of the quadratic model of {response} fitted to Table 7 "
                          f"(R² = {r2:.3f}, {len(table7)} runs)", fontsize=10)
    fig.tight_layout()
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out
