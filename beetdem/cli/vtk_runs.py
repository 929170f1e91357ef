"""``--vtk DIR`` of ``beetdem run roll`` and ``beetdem pile``: the replicates one after the
other in this process, each watched by a :class:`~beetdem.output.VtkWriter`."""

from __future__ import annotations

from pathlib import Path

from beetdem.cli import UserError


def run_watched(args, plist, run_one) -> list:
    """``run_one(p, make_observers)`` for each replicate p of ``plist``, ``make_observers()``
    returning a new VtkWriter of ``args.vtk``/seed_<seed>/ every ``args.vtk_every`` steps;
    returns the results in order."""
    from beetdem.output import VtkWriter

    if args.jobs != 1:
        raise UserError("--vtk writes from this process: use it with --jobs 1")
    if args.vtk_every < 1:
        raise UserError(f"--vtk-every must be >= 1 step, got {args.vtk_every}")
    results = []
    for p in plist:
        folder = Path(args.vtk) / f"seed_{p.seed}"
        results.append(run_one(p, lambda: [VtkWriter(folder, every=args.vtk_every)]))
        if not args.json:
            print(f"  seed {p.seed}: VTK snapshots in {folder} (open particles.pvd and walls.pvd)")
    return results
