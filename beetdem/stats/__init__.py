"""beetdem.stats — the statistics of calibration, free of any simulation code.

Pure numpy/scipy/statsmodels/pandas; knows nothing of Numba or the DEM engine.
One job per module:

- :mod:`~beetdem.stats.curves` — quadratic calibration curve y = a x² + b x + c and its inverse (Eqs. 6-8)
- :mod:`~beetdem.stats.relations` — restitution (Eq. 1), μs = tan α (Eq. 2), μr (Eq. 4), relative error (Eq. 5)
- :mod:`~beetdem.stats.steepest` — steepest-ascent path → −1/0/+1 levels (Table 5 → Table 6)
- :mod:`~beetdem.stats.design` — rotatable central composite design, coded ↔ natural units (Tables 6, 7)
- :mod:`~beetdem.stats.rsm` — full quadratic response surface by OLS (Eq. 9)
- :mod:`~beetdem.stats.anova` — Design-Expert style ANOVA with lack of fit (Table 8)
- :mod:`~beetdem.stats.optimum` — constrained minima of a fitted surface (Eq. 10)
- :mod:`~beetdem.stats.rounding` — how far rounding of printed data can move a statistic
- :mod:`~beetdem.stats.power` — power of the model F test, replicates per run it needs (planning)
"""

from beetdem.stats.anova import AnovaRow, anova, anova_frame, pure_error
from beetdem.stats.curves import QuadraticCurve, fit_quadratic
from beetdem.stats.design import (central_composite, coded_to_natural, natural_to_coded,
                                  quadratic_term_count, rotatable_alpha)
from beetdem.stats.optimum import LocalMinimum, constrained_minima
from beetdem.stats.relations import (relative_error_pct, restitution_from_heights,
                                     rolling_friction_from_distances, static_friction_from_angle)
from beetdem.stats.rounding import worst_case_rounding_shift
from beetdem.stats.rsm import QuadraticSurface, fit_quadratic_surface, model_matrix, quadratic_terms
from beetdem.stats.steepest import FactorLevels, levels_from_path

__all__ = [
    "AnovaRow", "anova", "anova_frame", "pure_error",
    "QuadraticCurve", "fit_quadratic",
    "central_composite", "coded_to_natural", "natural_to_coded", "quadratic_term_count", "rotatable_alpha",
    "LocalMinimum", "constrained_minima",
    "relative_error_pct", "restitution_from_heights", "rolling_friction_from_distances",
    "static_friction_from_angle",
    "worst_case_rounding_shift",
    "QuadraticSurface", "fit_quadratic_surface", "model_matrix", "quadratic_terms",
    "FactorLevels", "levels_from_path",
]
