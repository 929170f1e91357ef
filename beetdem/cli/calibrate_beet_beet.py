"""The ``beet-beet`` pipeline of ``beetdem calibrate`` (section 3.4, full fidelity).

Prints the regenerated Tables 5–8 in short, the Eq. 10 optimum and its verification,
and the unloading validation; writes nothing into reference/ (``beetdem reproduce``
and scripts/regenerate_reference.py do).  Beet–steel parameters: beetdem's
reference/regenerated/calibrated_beet_steel.csv if present, else the paper's.
``--plot DIR`` saves the response surfaces of the Eq. 9 model (like Fig. 10) and
of the angle model there.  ``--store DIR`` keeps every finished run in
``DIR/beet-beet/<code version>/runs.sqlite``.
"""

from __future__ import annotations

from pathlib import Path


def beet_beet(args) -> int:
    from beetdem.calibrate.beet_beet import calibrate_beet_beet
    from beetdem.calibrate.beet_beet_tables import format_summary
    from beetdem.cli import UserError
    from beetdem.cli.reproduce import ROOT, beet_steel_values
    from beetdem.plots import matplotlib_missing

    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")
    if args.plot and matplotlib_missing():
        raise UserError(f"--plot: {matplotlib_missing()}")  # before hours of simulation, not after
    steel, source = beet_steel_values(ROOT / "reference" / "regenerated")
    print(f"beet–steel: {source}")
    store = Path(args.store) / "beet-beet" if args.store else None
    result = calibrate_beet_beet("full", jobs=args.jobs, store=store, progress=True, beet_steel=steel)
    print(format_summary(result))
    print(result.table8.to_string(index=False))
    if args.plot:
        from beetdem.plots.surfaces import plot_response_surfaces

        outdir = Path(args.plot)
        for name, response in (("fig10_response_surfaces.png", "relative_error_Y_pct"),
                               ("fig10_angle_surfaces.png", "simulated_angle_deg")):
            print(f"wrote {plot_response_surfaces(result.table7, result.table6, outdir / name, response=response)}")
    return 0
