#!/usr/bin/env python3
"""Rewrite reference/geometry/ deterministically: the representative beet mesh (STL),
its 14-sphere clump (CSV + JSON) and the two-bonded-beets template (CSV + JSON).

Usage: python3 scripts/regenerate_geometry.py [--outdir DIR]
"""

from __future__ import annotations

import argparse
import time

from beetdem.geometry.templates import REFERENCE_DIR, regenerate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(REFERENCE_DIR), help="output directory (default: %(default)s)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    out = regenerate(args.outdir)
    for key in ("mesh", "clump", "pair"):
        print(f"wrote {out[key]}")
    print(out["quality"].table())
    print(f"({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
