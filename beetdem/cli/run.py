"""``beetdem run drop|slide|roll``: one virtual bench test (replicated), the paper's values by default.

drop   rebound of the beet (or ``--shape sphere --radius-mm R``) released ``--height-mm`` above steel
slide  tilting-plate sliding angle of the bonded pair (e = 0.517, μr = 0 unless given)
roll   rolling distance on the horizontal plate after S = 300 mm down a 20° incline
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, replace

from beetdem.cli import UserError

_FIELDS = {"restitution": "restitution", "static_friction": "static_friction",
           "rolling_friction": "rolling_friction"}


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run one virtual bench test (drop, slide, roll)",
                              description=__doc__.splitlines()[0],
                              epilog=__doc__.split("\n\n", 1)[1],
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("experiment", choices=("drop", "slide", "roll"))
    p.add_argument("--height-mm", type=float, default=None, help="drop height H0 of the lowest point [mm] (450)")
    p.add_argument("--restitution", type=float, default=None, help="beet–steel e (drop 0.508; slide, roll 0.517)")
    p.add_argument("--static-friction", type=float, default=None, help="beet–steel μs (0.757)")
    p.add_argument("--rolling-friction", type=float, default=None, help="beet–steel μr (drop, roll 0.099; slide 0)")
    p.add_argument("--seed", type=int, default=0, help="orientation seed of the first replicate (0)")
    p.add_argument("--replicates", type=int, default=1, help="number of replicates (seeds seed, seed+1, …)")
    p.add_argument("--shape", choices=("beet", "sphere"), default="beet", help="drop only (beet)")
    p.add_argument("--radius-mm", type=float, default=None, help="sphere radius [mm] (41.64)")
    p.add_argument("--tilt-rate-deg-s", type=float, default=None, help="slide only: tilt rate [°/s] (1)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (1)")
    p.add_argument("--vtk", metavar="DIR", default=None,
                   help="roll only: write VTK snapshots (ParaView) of each replicate to DIR/seed_<seed>/ "
                        "(particles.pvd, walls.pvd)")
    p.add_argument("--vtk-every", type=int, default=200, metavar="STEPS",
                   help="time steps between snapshots (200), plus the initial and the final state")
    p.add_argument("--json", action="store_true", help="print the results and summary as JSON")
    p.set_defaults(func=run)


def make_params(args):
    """The params object of the experiment named in ``args`` (paper values where omitted)."""
    from beetdem.experiments import drop, roll, slide

    given = {f: getattr(args, f) for f in _FIELDS if getattr(args, f) is not None}
    if args.experiment != "drop" and (args.height_mm is not None or args.shape != "beet"
                                      or args.radius_mm is not None):
        raise UserError("--height-mm, --shape and --radius-mm apply to 'drop' only")
    if args.experiment != "slide" and args.tilt_rate_deg_s is not None:
        raise UserError("--tilt-rate-deg-s applies to 'slide' only")
    if args.experiment == "drop":
        p = drop.DropParams(shape=args.shape, seed=args.seed, **given)
        if args.height_mm is not None:
            p = replace(p, height=args.height_mm / 1e3)
        if args.radius_mm is not None:
            if args.shape != "sphere":
                raise UserError("--radius-mm needs --shape sphere")
            p = replace(p, radius=args.radius_mm / 1e3)
        return p, drop
    if args.experiment == "slide":
        p = slide.SlideParams(seed=args.seed, **given)
        if args.tilt_rate_deg_s is not None:
            p = replace(p, tilt_rate=math.radians(args.tilt_rate_deg_s))
        return p, slide
    return roll.RollParams(seed=args.seed, **given), roll


def run(args) -> int:
    from beetdem.calibrate.runner import run_many
    from beetdem.experiments.common import summarise

    if args.replicates < 1:
        raise UserError(f"--replicates must be >= 1, got {args.replicates}")
    params, module = make_params(args)
    fn = {"drop": module.run_drop if args.experiment == "drop" else None,
          "slide": getattr(module, "run_slide", None), "roll": getattr(module, "run_roll", None)}[args.experiment]
    response = {"drop": ("rebound_height", 1e3, "mm"), "slide": ("sliding_angle_deg", 1.0, "deg"),
                "roll": ("rolling_distance", 1e3, "mm")}[args.experiment]
    plist = module.replicate_params(params, args.replicates)
    if args.vtk is not None:
        results = _roll_with_vtk(args, module, plist)
    else:
        results = run_many(fn, plist, jobs=args.jobs, progress=not args.json)
    summary = summarise(results, response[0])
    if args.json:
        print(json.dumps({"experiment": args.experiment, "params": asdict(params),
                          "results": [asdict(r) for r in results],
                          "mean": summary.mean, "std": summary.std}, indent=1))
        return 0
    name, scale, unit = response
    print(f"{args.experiment}: {params}")
    for r in results:
        print(f"  seed {r.seed}: {name} = {getattr(r, name) * scale:.3f} {unit}")
    print(f"  mean {summary.mean[name] * scale:.3f} {unit}, std {summary.std[name] * scale:.3f} {unit} "
          f"over {summary.n} replicate(s)")
    return 0


def _roll_with_vtk(args, module, plist) -> list:
    """The roll replicates with VTK snapshots (:func:`beetdem.cli.vtk_runs.run_watched`)."""
    from beetdem.cli.vtk_runs import run_watched

    if args.experiment != "roll":
        raise UserError("--vtk applies to 'roll' only (and to 'beetdem pile')")
    return run_watched(args, plist, lambda p, observers: module.run_roll(p, observers=tuple(observers())))
