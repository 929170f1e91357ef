"""The 14-sphere beet clump template for the Yade repose benchmark.

Read from a CSV (body frame: element centre x, y, z and radius r, one element a
row) or fall back to a stand-in written out below.  Plain numpy, so it runs in
Yade's interpreter and in ``python3`` alike.

The stand-in is NOT the paper's clump (the paper publishes only its summary:
14 spheres, radii 20–56 mm, mean 41.64 mm; the root 150–260 mm long, at most
133.21 mm across, section 2.1).  It is a hand-placed arrangement of 14 spheres
with exactly those radius statistics inside an ellipsoid of 133 mm diameter and
200 mm length (long axis x): union volume ≈ 1.50 L, so ≈ 1.66 kg at
ρ = 1100 kg/m³ (heavier than the paper's 500–610 g beets: the paper's sizes and
masses are not consistent with a solid of that density and that envelope).
Use the committed ``reference/geometry/beet_clump14.csv`` when it exists.
"""

from __future__ import annotations

import csv
import math
import os

import numpy as np

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFERENCE_CSV = os.path.join(REPO_ROOT, "reference", "geometry", "beet_clump14.csv")
ENV_VAR = "BEETDEM_CLUMP_CSV"

# Stand-in clump, body frame, millimetres: x y z r (long axis x, tip at -x).
STAND_IN_MM = np.array([
    [10.0, 0.0, 0.0, 56.0],     # core
    [-25.0, 0.0, 0.0, 52.0],
    [40.0, 0.0, 0.0, 50.0],
    [-58.0, 0.0, 0.0, 40.0],    # taper towards the root tip
    [-80.0, 0.0, 0.0, 20.0],    # root tip
    [72.0, 0.0, 0.0, 28.0],     # crown end
    [10.0, 21.5, 0.0, 45.0],    # girth ring
    [10.0, -22.0, 0.0, 44.0],
    [10.0, 0.0, 22.0, 44.0],
    [10.0, 0.0, -22.0, 44.0],
    [-35.0, 16.0, 16.0, 40.0],  # shoulders
    [-35.0, -16.0, -16.0, 40.0],
    [45.0, 16.0, -16.0, 40.0],
    [45.0, -16.0, 16.0, 40.0],
])


def stand_in() -> np.ndarray:
    """The stand-in clump as an array (14, 4): x, y, z, r in metres, body frame."""
    return STAND_IN_MM * 1e-3


def read_clump_csv(path: str) -> np.ndarray:
    """Read a clump template CSV; returns (n, 4) x, y, z, r in metres.

    Accepted layouts: four numeric columns in metres with no header; or a
    header naming the columns ``x, y, z, r`` (optionally with a ``_m`` suffix,
    metres) or ``x_mm, y_mm, z_mm, r_mm`` (millimetres); other columns are
    ignored.  Raises ValueError naming the file and the bad value.
    """
    with open(path, newline="", encoding="utf-8") as fh:
        rows = [row for row in csv.reader(fh) if row and not row[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: no rows")
    scale, cols = 1.0, [0, 1, 2, 3]
    try:
        float(rows[0][0])
    except ValueError:
        header = [h.strip().lower() for h in rows.pop(0)]
        for suffix, sc in (("_mm", 1e-3), ("_m", 1.0), ("", 1.0)):
            names = [k + suffix for k in "xyzr"]
            if all(n in header for n in names):
                scale, cols = sc, [header.index(n) for n in names]
                break
        else:
            raise ValueError(f"{path}: header {header} lacks x,y,z,r (or x_mm,y_mm,z_mm,r_mm)")
    try:
        data = np.array([[float(row[c]) for c in cols] for row in rows]) * scale
    except (ValueError, IndexError) as exc:
        raise ValueError(f"{path}: non-numeric or missing value ({exc})") from None
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{path}: non-finite value in the template")
    if np.any(data[:, 3] <= 0):
        raise ValueError(f"{path}: radius must be > 0, got {data[:, 3].min()} m")
    return data


def load_template(path: str | None = None) -> tuple[np.ndarray, str]:
    """The template to use and where it came from.

    Order: ``path`` if given, else the environment variable BEETDEM_CLUMP_CSV,
    else ``reference/geometry/beet_clump14.csv`` if committed, else the stand-in.
    """
    path = path or os.environ.get(ENV_VAR) or (REFERENCE_CSV if os.path.exists(REFERENCE_CSV) else None)
    if path:
        return read_clump_csv(path), os.path.abspath(path)
    return stand_in(), "stand-in (bench/_clump_template.py)"


def summary(template: np.ndarray) -> dict:
    """Element count, radius range and mean [m], and extents [m] along the body axes."""
    r = template[:, 3]
    lo, hi = template[:, :3] - r[:, None], template[:, :3] + r[:, None]
    return {"elements": int(len(r)), "r_min_m": float(r.min()), "r_max_m": float(r.max()),
            "r_mean_m": float(r.mean()), "extent_xyz_m": [float(v) for v in hi.max(0) - lo.min(0)]}


def union_volume(template: np.ndarray, samples: int = 200_000, seed: int = 1) -> float:
    """Volume of the union of the element spheres [m³], Monte Carlo in the bounding box.

    Standard error ≈ V·sqrt((1−f)/(f·samples)) with f the filled fraction of
    the box (about 0.3 % here).
    """
    rng = np.random.default_rng(seed)
    r = template[:, 3]
    lo, hi = (template[:, :3] - r[:, None]).min(0), (template[:, :3] + r[:, None]).max(0)
    q = rng.uniform(lo, hi, size=(samples, 3))
    inside = np.zeros(samples, dtype=bool)
    for c, rad in zip(template[:, :3], r):
        inside |= ((q - c) ** 2).sum(axis=1) < rad * rad
    return float(inside.mean() * math.prod(hi - lo))
