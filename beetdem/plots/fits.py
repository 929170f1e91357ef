"""The beet–steel fit curves (Figs. 6–8) from the regenerated Tables 2–4.

The regenerated folder holds, per sweep, the replicate means, their standard
deviations and the runs (``table2.csv`` … ``table4.csv``) and the fitted
quadratics y = a x² + b x + c with the target and the solved x
(``beet_steel_fits.csv``, Eqs. 6–8).  :func:`calibration_from_tables` rebuilds
the :class:`~beetdem.calibrate.beet_steel.BeetSteelCalibration` they were
written from, so that :func:`~beetdem.calibrate.beet_steel.plot_fits` draws the
same figures as ``beetdem calibrate beet-steel --plot``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from beetdem.calibrate import beet_steel as bs
from beetdem.stats import QuadraticCurve

from .mpl import matplotlib_missing, PlotUnavailable

BEET_STEEL_FILES = ("table2.csv", "table3.csv", "table4.csv", "beet_steel_fits.csv")


def _runs(text) -> tuple:
    return tuple(float(v) for v in str(text).split()) if isinstance(text, str) else ()


def calibration_from_tables(folder) -> bs.BeetSteelCalibration:
    """The beet–steel calibration as written in ``folder`` (reported units: mm, deg).

    Raises
    ------
    FileNotFoundError
        Naming the first of ``table2.csv`` … ``beet_steel_fits.csv`` that is absent.
    ValueError
        If a table lacks a column the sweep's spec names.
    """
    folder = Path(folder)
    for name in BEET_STEEL_FILES:
        if not (folder / name).is_file():
            raise FileNotFoundError(f"{folder / name} not found (beet–steel stage not run?)")
    fits = pd.read_csv(folder / "beet_steel_fits.csv").set_index("table")
    tables = {}
    for key, spec in bs.SWEEPS.items():
        frame = pd.read_csv(folder / f"{key}.csv")
        need = [spec.x_column, spec.y_column, f"std_{spec.unit}", "source"]
        missing = [c for c in need if c not in frame.columns]
        if missing:
            raise ValueError(f"{folder / key}.csv lacks column(s) {missing}")
        runs = frame.get(f"runs_{spec.unit}", pd.Series([""] * len(frame)))
        rows = tuple(bs.SweepRow(float(x), float(y), float(s), _runs(r), str(src)) for x, y, s, r, src in
                     zip(frame[spec.x_column], frame[spec.y_column], frame[f"std_{spec.unit}"], runs,
                         frame["source"]))
        f = fits.loc[key]
        curve = QuadraticCurve(float(f.a_x2), float(f.b_x), float(f.c), float(f.r_squared),
                               float(f.x_min), float(f.x_max))
        extended = "" if pd.isna(f.extension) else str(f.extension)
        inverse = str(f.get("inverse", "quadratic")) if not pd.isna(f.get("inverse", "quadratic")) else "quadratic"
        tables[key] = bs.SweepTable(spec, rows, curve, float(f.target_y), float(f.solved_x), extended,
                                    inverse)
    return bs.BeetSteelCalibration(tables, tables["table2"].calibrated, tables["table3"].calibrated,
                                   tables["table4"].calibrated)


def plot_fit_curves(folder, outdir) -> list[Path]:
    """Figs. 6–8 (``fig6_restitution.png`` …) for the tables in ``folder``, into ``outdir``."""
    reason = matplotlib_missing()
    if reason:
        raise PlotUnavailable(reason)
    return [Path(p) for p in bs.plot_fits(calibration_from_tables(folder), outdir)]
