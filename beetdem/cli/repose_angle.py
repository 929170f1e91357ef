"""``beetdem repose-angle PHOTO``: the angle of repose of a pile from a side-view photograph."""

from __future__ import annotations

import json
from pathlib import Path

from beetdem.measure import angle_of_repose_from_image
from beetdem.measure.photo import load_greyscale
from beetdem.measure.profile import DEFAULT_HIGH_FRACTION, DEFAULT_LOW_FRACTION


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "repose-angle",
        help="measure a pile's angle of repose (both flanks) on a side-view PNG/JPEG",
        description=(
            "Greyscale, lighting correction, Otsu threshold, upper boundary of the main pile, "
            "straight-line fit to each flank's stable inclined region (the paper's section "
            "3.4.1); prints both flanks' angles in degrees."
        ),
    )
    p.add_argument("photo", type=Path, help="side view of the pile (PNG or JPEG)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", type=Path, metavar="OUT.png",
                   help="save the image with the boundary and fitted lines drawn (needs matplotlib)")
    p.add_argument("--polarity", choices=("auto", "dark", "light"), default="auto",
                   help="pile darker or lighter than its background (default: decided from the top rows)")
    p.add_argument("--window-pct", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   default=(100 * DEFAULT_LOW_FRACTION, 100 * DEFAULT_HIGH_FRACTION),
                   help="stable inclined region between these percentages of the pile's height "
                        "(default: %(default)s)")
    p.add_argument("--root-px", type=float, metavar="D",
                   help="a root's diameter in pixels: the region then also starts 1.5 D above the "
                        "floor (above an apron of rolled-out roots) and ends 1 D below the apex, "
                        "as for simulated piles (default: percentages only)")
    p.set_defaults(func=run)


def run(args) -> int:
    from beetdem.cli import UserError
    from beetdem.experiments.common import APEX_DIAMETERS, TOE_DIAMETERS

    low, high = (v / 100.0 for v in args.window_pct)
    if args.root_px is not None and not args.root_px > 0:
        raise UserError(f"--root-px must be > 0, got {args.root_px!r}")
    root = args.root_px or 0.0
    result = angle_of_repose_from_image(args.photo, polarity=args.polarity,
                                        low_fraction=low, high_fraction=high,
                                        toe_height=TOE_DIAMETERS * root,
                                        apex_depth=APEX_DIAMETERS * root)
    low, high = result.measurement.low_fraction, result.measurement.high_fraction
    seg = result.segmentation
    if args.plot is not None:
        from beetdem.measure.plot import plot_measurement

        try:
                plot_measurement(load_greyscale(args.photo), result.measurement, args.plot,
                             title=f"{args.photo.name}: left {result.left_deg:.2f}\N{DEGREE SIGN}, "
                                   f"right {result.right_deg:.2f}\N{DEGREE SIGN}")
        except ImportError as exc:
            raise UserError(f"--plot: {exc}") from exc
    if args.json:
        out = {"photo": str(args.photo), "left_deg": result.left_deg, "right_deg": result.right_deg,
               "mean_deg": result.mean_deg,
               "left_r_squared": result.left.r_squared, "right_r_squared": result.right.r_squared,
               "left_n_points": result.left.n_points, "right_n_points": result.right.n_points,
               "polarity": seg.polarity, "floor_row": result.measurement.boundary.floor_line,
               "apex_height_px": result.measurement.apex_height,
               "window_pct": [100 * low, 100 * high]}
        if args.plot is not None:
            out["plot"] = str(args.plot)
        print(json.dumps(out, indent=2))
    else:
        for fit in (result.left, result.right):
            print(f"{fit.side:>5} flank: {fit.angle_deg:6.2f} deg  "
                  f"(R^2 {fit.r_squared:.4f}, {fit.n_points} boundary points)")
        print(f"  mean: {result.mean_deg:6.2f} deg  (pile {seg.polarity} on its background, "
              f"window {100 * low:g}-{100 * high:g} % of height)")
        if args.plot is not None:
            print(f"plot written to {args.plot}")
    return 0
