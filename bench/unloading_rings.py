"""Diagnostic (not a criterion): radial height profile of one unloading heap.

``python3 bench/unloading_rings.py [--seed 0] [--n-beets N --radius-mm R --height-mm H --floor F]``

Runs one unloading test (the paper's beet–beet 0.534 / 0.728 / 0.080, beet–steel from
``calibrated_beet_steel.csv`` as committed, as in ``bench/repose_study.py``) and prints
the highest element point [mm] in each 0.1 m ring from the axis, as the silhouettes in
NOTES.md ("Unloading study results") were read, with the run's height, lone beets and
angle (``bench/repose_study.pile_shape``).  One process, one core.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from repose_study import _beet_steel, beet_diameter, pile_shape  # noqa: E402

from beetdem.experiments.unloading import run_unloading, unloading_params  # noqa: E402
from beetdem.materials import Interaction  # noqa: E402


def ring_heights(centres, radii, ring: float = 0.1, n_rings: int = 25) -> list[float]:
    """Highest element point [m] per ring of width ``ring`` from the axis (nan if empty)."""
    rad = np.hypot(centres[:, 0], centres[:, 1])
    top = centres[:, 2] + radii
    k = np.floor(rad / ring).astype(int)
    return [float(top[k == i].max()) if np.any(k == i) else float("nan") for i in range(n_rings)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-beets", type=int)
    ap.add_argument("--radius-mm", type=float)
    ap.add_argument("--height-mm", type=float)
    ap.add_argument("--floor", choices=("steel", "beet"))
    a = ap.parse_args(argv)
    over = dict(beet_beet=Interaction(0.534, 0.728, 0.080), beet_steel=_beet_steel()[0], seed=a.seed)
    if a.n_beets:
        over["n_beets"] = a.n_beets
    if a.radius_mm:
        over["container_radius"] = a.radius_mm * 1e-3
    if a.height_mm:
        over["release_height"] = a.height_mm * 1e-3
    if a.floor:
        over["floor"] = a.floor
    p = unloading_params("full", **over)
    c0 = time.process_time()
    res = run_unloading(p)
    h, rb, lone = pile_shape(res, p.n_beets)
    print(f"n_beets={p.n_beets} r={p.container_radius} release={p.release_height} floor={p.floor} seed={p.seed} "
          f"angle={res.angle_deg:.4f} height={h * 1e3:.1f} mm ({h / beet_diameter():.3f} d) base={rb * 1e3:.0f} mm "
          f"lone={lone} retained={res.retained_beets} cpu={time.process_time() - c0:.1f} s")
    print("ring tops [mm]:", " ".join("-" if np.isnan(z) else f"{z * 1e3:.0f}"
                                      for z in ring_heights(res.element_positions, res.element_radii)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
