"""``beetdem pile lift|unload``: one pile test (replicated) and its angle of repose.

lift    cylinder lifting (section 3.4): beets settled in a steel cylinder on a steel floor,
        the cylinder lifted, the free pile's angle measured in 8 azimuths
unload  unloading stand-in (section 3.4.6): beets released from a container 0.8 m up through
        a sliding bottom door

Beet–beet e, μs, μr default to the paper's calibrated 0.534, 0.728, 0.080; beet–steel to
0.508, 0.757, 0.099.  ``--quick`` uses 200 beets in a 0.40 m cylinder instead of 250 in 0.45 m.
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import partial

from beetdem.cli import UserError


def register(subparsers) -> None:
    p = subparsers.add_parser("pile", help="cylinder-lifting or unloading pile test (angle of repose)",
                              description=__doc__.splitlines()[0])
    p.add_argument("test", choices=("lift", "unload"))
    p.add_argument("--quick", action="store_true", help="quick fidelity (200 beets, 0.40 m cylinder instead of 250, 0.45 m)")
    p.add_argument("--restitution", type=float, default=None, help="beet–beet e (0.534)")
    p.add_argument("--static-friction", type=float, default=None, help="beet–beet μs (0.728)")
    p.add_argument("--rolling-friction", type=float, default=None, help="beet–beet μr (0.080)")
    p.add_argument("--beets", type=int, default=None, help="number of beets (lift: 250, quick 200; unload: 1000, quick 150)")
    p.add_argument("--radius-mm", type=float, default=None, help="cylinder or container inner radius [mm] (lift: 450, quick 400; unload: 650, quick 400)")
    p.add_argument("--toe-d", type=float, default=None,
                   help="measured flank starts this many beet diameters above the floor (1.5; quick unload 0)")
    p.add_argument("--apex-d", type=float, default=None,
                   help="measured flank ends this many beet diameters below the apex (1.0; quick unload 0)")
    p.add_argument("--lift-speed-mm-s", type=float, default=None, help="lift only: lift speed [mm/s] (50)")
    p.add_argument("--seed", type=int, default=0, help="packing seed of the first replicate (0)")
    p.add_argument("--replicates", type=int, default=1, help="replicates (seeds seed, seed+1, …)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (1)")
    p.add_argument("--threads", type=int, default=1,
                   help="Numba threads per run (1); the same results on any number, only faster "
                        "for one run on free cores (with --jobs, jobs × threads should not exceed the cores)")
    p.add_argument("--vtk", metavar="DIR", default=None,
                   help="write VTK snapshots (ParaView) of each replicate to DIR/seed_<seed>/: "
                        "particles_*.vtp, walls_*.vtp and the time series particles.pvd, walls.pvd")
    p.add_argument("--vtk-every", type=int, default=1000, metavar="STEPS",
                   help="time steps between snapshots (1000), plus the initial and the final state")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def make_params(args) -> list:
    """The params objects of the requested replicates."""
    from beetdem.experiments.repose import repose_params
    from beetdem.experiments.unloading import unloading_params

    if args.replicates < 1:
        raise UserError(f"--replicates must be >= 1, got {args.replicates}")
    fidelity = "quick" if args.quick else "full"
    over = {}
    if args.beets is not None:
        over["n_beets"] = args.beets
    if args.toe_d is not None:
        over["toe_diameters"] = args.toe_d
    if args.apex_d is not None:
        over["apex_diameters"] = args.apex_d
    if args.test == "lift":
        if args.radius_mm is not None:
            over["cylinder_radius"] = args.radius_mm / 1e3
        if args.lift_speed_mm_s is not None:
            over["lift_speed"] = args.lift_speed_mm_s / 1e3
        base = repose_params(fidelity, **over)
    else:
        if args.lift_speed_mm_s is not None:
            raise UserError("--lift-speed-mm-s applies to 'lift' only")
        if args.radius_mm is not None:
            over["container_radius"] = args.radius_mm / 1e3
        base = unloading_params(fidelity, **over)
    given = {k: getattr(args, k) for k in ("restitution", "static_friction", "rolling_friction")
             if getattr(args, k) is not None}
    base = replace(base, beet_beet=replace(base.beet_beet, **given))
    return [replace(base, seed=args.seed + k) for k in range(args.replicates)]


def run(args) -> int:
    import numpy as np

    from beetdem.calibrate.beet_beet import repose_run, unloading_run
    from beetdem.calibrate.runner import run_many

    plist = make_params(args)
    threads = _threads(args.threads)
    if args.vtk is not None:
        results = _run_with_vtk(args, plist, threads)
    else:
        fn = partial(repose_run if args.test == "lift" else unloading_run, threads=threads)
        results = run_many(fn, plist, jobs=args.jobs, progress=not args.json, label=f"pile {args.test}")
    angles = np.array([r.angle_deg for r in results])
    if args.json:
        print(json.dumps({"test": args.test, "fidelity": plist[0].fidelity, "n_beets": plist[0].n_beets,
                          "beet_beet": plist[0].beet_beet.__dict__,
                          "toe_diameters": plist[0].toe_diameters,
                          "apex_diameters": plist[0].apex_diameters,
                          "runs": [dict(seed=p.seed, angle_deg=r.angle_deg, std_deg=r.std_deg,
                                        wall_seconds=r.wall_seconds, phases=r.phases)
                                   for p, r in zip(plist, results)],
                          "mean_deg": float(angles.mean())}, indent=1))
        return 0
    bb = plist[0].beet_beet
    print(f"{args.test} ({plist[0].fidelity}, {plist[0].n_beets} beets; beet–beet e = {bb.restitution:g}, "
          f"μs = {bb.static_friction:g}, μr = {bb.rolling_friction:g}; flank measured from "
          f"{plist[0].toe_diameters:g} beet diameters above the floor to {plist[0].apex_diameters:g} "
          "below the apex, within 15–85 % of its height)")
    for p, r in zip(plist, results):
        phases = ", ".join(f"{ph[0]} {ph[2]:.2f} s ({ph[1]})" for ph in r.phases)
        print(f"  seed {p.seed}: {r.angle_deg:6.2f}° ± {r.std_deg:5.2f} over the flanks of 8 views; "
              f"{r.wall_seconds:.0f} s wall; {phases}")
    if len(angles) > 1:
        print(f"  mean {angles.mean():.2f}° ± {angles.std(ddof=1):.2f} (n = {len(angles)})")
    return 0


def _threads(n: int) -> int:
    """--threads checked against the Numba threads this process has (NUMBA_NUM_THREADS)."""
    import numba

    if not 1 <= n <= numba.config.NUMBA_NUM_THREADS:
        raise UserError(f"--threads must lie in 1..{numba.config.NUMBA_NUM_THREADS} "
                        f"(NUMBA_NUM_THREADS), got {n}")
    return n


def _run_with_vtk(args, plist, threads: int = 1) -> list:
    """The pile replicates with VTK snapshots (:func:`beetdem.cli.vtk_runs.run_watched`)."""
    from beetdem.calibrate.beet_beet import observed_run
    from beetdem.cli.vtk_runs import run_watched

    return run_watched(args, plist, partial(observed_run, threads=threads))
