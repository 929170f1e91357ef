"""Sweep rows and the local geometry of a calibration fit (beet–steel Tables 2–4).

A sweep row is the replicate mean of one design point.  The functions here look only
at rows and a target value: which rows bracket the target, which window of rows a
quadratic is fitted to (:func:`fit_window`, centred on the crossing), how many rows
that window still lacks (:func:`window_shortfall`), and whether a fitted curve
describes the bracketing rows (:func:`lack_of_fit_at_bracket`); NOTES.md, "Fit
window", rules (ii)–(iv).  Running the sweeps is :mod:`beetdem.calibrate.beet_steel`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SweepRow:
    """One design point of a sweep: the parameter value x, the mean and standard deviation
    (ddof = 1) of its replicate responses (reported units: mm or deg), the responses, and
    whether it is a row of the paper's design or an extension."""

    x: float
    mean: float
    std: float
    values: tuple
    source: str  # "paper design" | "extension" | "refinement" (rule vi)


LACK_OF_FIT_SE = 3.0
"""A calibration curve that misses the mean of a row bracketing the target by more than this
many standard errors of that mean does not describe the response there (NOTES.md, "Fit
window", rule iv)."""


def _first_bracket(rows, target: float):
    """Index of the lower-x row of the first adjacent pair (rows sorted by x) whose means
    bracket ``target``, or None."""
    return next((i for i, (a, b) in enumerate(zip(rows, rows[1:]))
                 if min(a.mean, b.mean) <= target <= max(a.mean, b.mean)), None)


def bracketing_rows(rows, target: float):
    """The first adjacent pair of rows (sorted by x) whose means bracket ``target``, or None."""
    rows = sorted(rows, key=lambda r: r.x)
    k = _first_bracket(rows, target)
    return None if k is None else (rows[k], rows[k + 1])


def lack_of_fit_at_bracket(rows, curve, target: float):
    """((lower row, upper row), largest |curve − mean| / SE of the two) when that exceeds
    :data:`LACK_OF_FIT_SE`, else None (also None when nothing brackets the target or a row
    has a single value)."""
    pair = bracketing_rows(rows, target)
    if pair is None or any(len(r.values) < 2 for r in pair):
        return None
    z = max(abs(float(curve(r.x)) - r.mean) / (r.std / math.sqrt(len(r.values))) if r.std > 0
            else (math.inf if abs(float(curve(r.x)) - r.mean) > 0 else 0.0) for r in pair)
    return (pair, z) if z > LACK_OF_FIT_SE else None


def interpolate_between(lo: SweepRow, hi: SweepRow, target: float) -> float:
    """x where the straight line through rows ``lo`` and ``hi`` reaches ``target``."""
    return lo.x + (target - lo.mean) / (hi.mean - lo.mean) * (hi.x - lo.x)


def _crossing_index(rows, target: float) -> int:
    """Index of the lower-x row of the first adjacent pair whose means bracket ``target``
    (rows sorted by x); else the row nearest to it."""
    k = _first_bracket(rows, target)
    return k if k is not None else int(np.argmin(np.abs(np.array([r.mean for r in rows]) - target)))


def window_shortfall(rows, target: float, size: int) -> tuple[int, int]:
    """(rows missing below, rows missing above) of a ``size``-row window centred on the
    target crossing, which runs from ``(size − 1) // 2`` rows below the crossing's lower
    row to ``size // 2`` rows above it (rows sorted by x)."""
    rows = sorted(rows, key=lambda r: r.x)
    k = _crossing_index(rows, target)
    start = k - (size - 1) // 2
    return max(0, -start), max(0, start + size - 1 - (len(rows) - 1))


def fit_window(rows, target: float, size: int) -> list:
    """``size`` consecutive rows (sorted by x) centred on where the means cross ``target``.

    The crossing is the first adjacent pair of rows whose means bracket the target
    (else the row nearest to it); the window starts ``(size − 1) // 2`` rows below the
    crossing's lower row, clamped to the table.  All rows when there are no more
    than ``size``."""
    rows = sorted(rows, key=lambda r: r.x)
    if size < 3:
        raise ValueError(f"a quadratic needs a window of at least 3 rows, got {size}")
    if len(rows) <= size:
        return rows
    k = _crossing_index(rows, target)
    start = min(max(k - (size - 1) // 2, 0), len(rows) - size)
    return rows[start:start + size]
