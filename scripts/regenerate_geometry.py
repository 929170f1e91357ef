#!/usr/bin/env python3
"""Rewrite reference/geometry/ deterministically: the representative beet mesh (STL),
its 14-sphere clump (CSV + JSON) and the two-bonded-beets template (CSV + JSON).

Usage: python3 scripts/regenerate_geometry.py [--outdir DIR] [--mesh SCAN.stl --mesh-unit mm]

With ``--mesh`` the clump and the pair are built from a scanned root instead of the
parametric one; every experiment and pipeline then runs on the scan (the committed
regenerated tables and tests/paper describe the parametric root, so they no longer apply).
"""

from __future__ import annotations

import argparse
import time

from beetdem.geometry.templates import MESH_UNITS, REFERENCE_DIR, regenerate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(REFERENCE_DIR), help="output directory (default: %(default)s)")
    parser.add_argument("--mesh", default=None,
                        help="scanned root (STL/OBJ/PLY) to clump instead of the parametric beet")
    parser.add_argument("--mesh-unit", default="m", choices=sorted(MESH_UNITS),
                        help="length unit of --mesh (default: m)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    out = regenerate(args.outdir, mesh_file=args.mesh, mesh_unit=args.mesh_unit)
    for key in ("mesh", "clump", "pair"):
        print(f"wrote {out[key]}")
    print(out["quality"].table())
    print(f"({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
