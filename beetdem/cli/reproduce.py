"""``beetdem reproduce [--quick|--full|--large] [--jobs N] [--out DIR] [--store DIR] [--plot|--no-plot]``: every table of the paper.

1. the beet–steel stage of scripts/regenerate_reference.py (Tables 2–4, Eqs. 6–8,
   calibrated_beet_steel.csv, the beet–steel validation);
2. the beet–beet pipeline (Tables 5–8, Eq. 9, Eq. 10 + verification, the
   iso-response set, the unloading validation) with the beet–steel values just
   calibrated (the paper's 0.508, 0.757, 0.099 if calibrated_beet_steel.csv is absent);
3. the tolerance report of the tables just written in ``--out`` (Markdown and
   JSON in ``--out``, and printed), naming the folder read and the fidelity;
4. the figures in ``--out/figures`` (``--plot``, or by default when matplotlib
   is installed): Figs. 6–8, the response surfaces like Fig. 10, and the pile
   silhouettes of the first Eq. 10 verification run (its pile is kept in the run
   store; ``write_figures`` on a folder alone re-simulates that run).

The tables of the steepest-ascent path (5, 6) and of the CCD (7, 8, Eq. 9) are written
as each of those stages finishes (their sidecars say ``written_after_stage``), and all
of them again at the end.

Resumable: every finished simulation is stored as it finishes in a SQLite file
under ``--store`` (default ``runs/`` at the repository root; one folder per
pipeline and code version, ``runs.sqlite`` in each: ``beet-steel/<hash>/geometry-<hash>/``
and ``beet-beet/<hash>/``); killing the command and
starting it again recomputes no finished run.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

from beetdem.cli import UserError

ROOT = Path(__file__).resolve().parents[2]


def register(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="regenerate every table of the paper and print the tolerance report",
                              description=__doc__.splitlines()[0])
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="fidelity", action="store_const", const="quick",
                      help="quick fidelity: 200 beets per pile in a 0.40 m cylinder, one pile per run, "
                           "3 verification runs (default)")
    mode.add_argument("--full", dest="fidelity", action="store_const", const="full",
                      help="full fidelity: 250 beets per pile in a 0.45 m cylinder, each run of Tables 5 "
                           "and 7 the mean of 3 piles, 6 verification runs")
    mode.add_argument("--large", dest="fidelity", action="store_const", const="large",
                      help="large fidelity: 1000 beets per pile in a 0.714 m cylinder, one pile per run, "
                           "3 verification runs (about 2.5-3 h on 2 cores; each stage's tables are written "
                           "as it finishes)")
    p.set_defaults(fidelity="quick")
    p.add_argument("--ccd-piles", type=int, default=None, metavar="N",
                   help="piles per run of Table 7 (default the fidelity's: quick 1, full 3, large 1); the "
                        "path keeps the fidelity's, so its centre and the CCD's first piles are reused")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--out", default=None, metavar="DIR", help="output folder (default reference/regenerated)")
    p.add_argument("--store", default=None, metavar="DIR", help="run store (default runs/ at the repository root)")
    p.add_argument("--skip-beet-steel", action="store_true",
                   help="reuse the beet–steel tables already in the output folder")
    p.add_argument("--plot", action=argparse.BooleanOptionalAction, default=None,
                   help="write the figures into OUT/figures (default: when matplotlib is installed); "
                        "the pile figure is the first verification run's")
    p.set_defaults(func=run)


def _regeneration_script():
    path = ROOT / "scripts" / "regenerate_reference.py"
    if not path.is_file():
        raise UserError(f"{path} not found: beetdem reproduce needs a checkout of the repository")
    spec = importlib.util.spec_from_file_location("_beetdem_regenerate_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def beet_steel_values(outdir: Path):
    """(Interaction, source text): beetdem's calibrated beet–steel values, else the paper's."""
    import pandas as pd

    from beetdem.materials import BEET_STEEL, Interaction

    path = outdir / "calibrated_beet_steel.csv"
    if not path.is_file():
        return BEET_STEEL, "the paper's 0.508, 0.757, 0.099 (no calibrated_beet_steel.csv)"
    row = pd.read_csv(path).iloc[0]
    inter = Interaction(restitution=float(row.restitution), static_friction=float(row.static_friction),
                        rolling_friction=float(row.rolling_friction))
    return inter, f"beetdem's calibrated values from {path.name}"


def write_report(outdir: Path, fidelity: str, tolerances=None) -> str:
    """Evaluate the tolerance checks on the tables in ``outdir``; write
    ``tolerance_report.md`` and ``.json`` there; return the printed text."""
    from beetdem.tolerance_report import evaluate, format_report, report_header, report_json

    rows = evaluate(tolerances, regenerated=outdir)
    header = report_header(outdir)
    text = f"{header}\n\n{format_report(rows)}"
    (outdir / "tolerance_report.md").write_text(
        f"# Tolerance report (beetdem reproduce --{fidelity})\n\n```\n{text}\n```\n")
    (outdir / "tolerance_report.json").write_text(report_json(rows, outdir) + "\n")
    return text


def verification_pile(outdir: Path, fidelity: str, beet_steel):
    """Re-simulate the first Eq. 10 verification run of ``outdir/beet_beet_optimum.csv``
    (same parameters and seed as the stored run) and return (centres, radii, (number of
    views, toe height, apex depth), text); the stored angle is quoted beside the
    re-simulated one (they differ when the code changed since the table was written)."""
    import pandas as pd

    from beetdem.experiments.repose import flank_window, repose_params, run_repose, with_beet_beet

    opt = pd.read_csv(outdir / "beet_beet_optimum.csv")
    row = opt[opt["set"] == "eq10_optimum"].iloc[0]
    params = with_beet_beet(repose_params(fidelity, beet_steel=beet_steel), float(row.restitution),
                            float(row.static_friction), float(row.rolling_friction), seed=int(row.seed))
    res = run_repose(params)
    text = (f"pile figure: Eq. 10 verification run 1 (seed {int(row.seed)}) re-simulated in "
            f"{res.wall_seconds:.0f} s: {res.angle_deg:.2f} deg (stored {float(row.simulated_angle_deg):.2f} deg)"
            + (f"; {res.retained_beets} beets held in the cylinder are drawn too" if res.retained_beets else ""))
    return (res.element_positions, res.element_radii, (params.azimuths, *flank_window(params)),
            text)


def stored_pile(pile_run, seed: int):
    """(centres, radii, (number of views, toe height, apex depth), text) of a stored
    verification run (:class:`beetdem.calibrate.beet_beet.PileRun`)."""
    centres, radii = pile_run.spheres()
    text = (f"pile figure: Eq. 10 verification run 1 (seed {seed}) from the run store: "
            f"{pile_run.angle_deg:.2f} deg"
            + (f"; {pile_run.retained_beets} beets held in the cylinder are drawn too"
               if pile_run.retained_beets else ""))
    return centres, radii, (pile_run.azimuths, pile_run.toe_height, pile_run.apex_depth), text


def write_figures(outdir: Path, fidelity: str, beet_steel, plot, pile_run=None) -> list[Path]:
    """Figures into ``outdir/figures`` (see the module docstring); ``plot`` True, False or
    None (= when matplotlib is installed).  ``pile_run``: the first Eq. 10 verification
    run with its pile (:class:`~beetdem.calibrate.beet_beet.PileRun`), else that run is
    re-simulated from ``outdir/beet_beet_optimum.csv``."""
    from beetdem.plots import matplotlib_missing
    from beetdem.plots.figures import write_figures as draw

    if plot is False:
        return []
    reason = matplotlib_missing()
    if reason:
        if plot:
            raise UserError(f"--plot: {reason}")
        print(f"figures skipped: {reason}", file=sys.stderr)
        return []
    pile = None
    if pile_run is not None and pile_run.elements:
        import pandas as pd
        opt = pd.read_csv(outdir / "beet_beet_optimum.csv")
        seed = int(opt[opt["set"] == "eq10_optimum"].iloc[0].seed)
        centres, radii, views, text = stored_pile(pile_run, seed)
        print(text, file=sys.stderr)
        pile = (centres, radii, *views)
    elif (outdir / "beet_beet_optimum.csv").is_file():
        centres, radii, views, text = verification_pile(outdir, fidelity, beet_steel)
        print(text, file=sys.stderr)
        pile = (centres, radii, *views)
    written, skipped = draw(outdir, outdir / "figures", pile=pile)
    for line in skipped:
        print(line, file=sys.stderr)
    return written


def run(args) -> int:
    from beetdem.calibrate.beet_beet import calibrate_beet_beet
    from beetdem.calibrate.beet_beet_tables import (format_power, format_summary, stage_frames,
                                                    write_frames, write_power_table, write_tables)

    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")
    ccd_piles = getattr(args, "ccd_piles", None)
    if ccd_piles is not None and ccd_piles < 1:
        raise UserError(f"--ccd-piles must be >= 1, got {ccd_piles}")
    outdir = Path(args.out) if args.out else ROOT / "reference" / "regenerated"
    store = Path(args.store) if args.store else ROOT / "runs"
    plot = getattr(args, "plot", None)
    if plot:
        from beetdem.plots import matplotlib_missing
        if matplotlib_missing():  # before the simulations, not after
            raise UserError(f"--plot: {matplotlib_missing()}")
    t0 = time.perf_counter()
    if not args.skip_beet_steel:
        script = _regeneration_script()
        ns = argparse.Namespace(jobs=args.jobs, store=str(store), outdir=str(outdir), fidelity=args.fidelity)
        for path in script.STAGES["beet-steel"](ns, outdir):
            print(f"wrote {path}", file=sys.stderr)
    beet_steel, source = beet_steel_values(outdir)
    print(f"beet–steel parameters for the beet–beet stage: {source}", file=sys.stderr)
    generator = f"beetdem reproduce --{args.fidelity}" + (f" --ccd-piles {ccd_piles}" if ccd_piles else "")
    settings = {"jobs": args.jobs, "beet_steel_source": source, "ccd_piles": ccd_piles}

    def stage_done(stage, tables):
        for path in write_frames(stage_frames(tables), outdir, args.fidelity, beet_steel, generator,
                                 settings, stage=stage):
            print(f"wrote {path} (after the {stage} stage)", file=sys.stderr)

    result = calibrate_beet_beet(args.fidelity, jobs=args.jobs, store=store / "beet-beet",
                                 progress=True, beet_steel=beet_steel, on_stage=stage_done,
                                 ccd_piles=ccd_piles)
    written = write_tables(result, outdir, generator=generator, settings=settings)
    written += write_power_table(outdir)
    for path in written:
        print(f"wrote {path}", file=sys.stderr)
    print(format_summary(result))
    print(format_power(outdir))
    report = write_report(outdir, args.fidelity)
    print(f"\ntolerance report ({args.fidelity} fidelity):\n{report}")
    for path in write_figures(outdir, args.fidelity, beet_steel, plot, result.verification_pile):
        print(f"wrote {path}", file=sys.stderr)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0
