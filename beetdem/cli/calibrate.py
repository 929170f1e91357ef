"""``beetdem calibrate PIPELINE``: run one of the paper's calibration pipelines.

Pipelines are listed in :data:`PIPELINES` as ``name -> "module:function"``; the
function takes the parsed arguments (``pipeline``, ``jobs``, ``plot``,
``store``) and returns an exit code.  Adding a pipeline (e.g. ``beet-beet``)
is one entry here and a function in its own module.

beet-steel   Sections 3.1–3.3: Tables 2–4 regenerated next to the paper's, the
             fitted Eqs. 6–8, the calibrated e, μs, μr and the validation errors
"""

from __future__ import annotations

import importlib

PIPELINES = {
    "beet-steel": "beetdem.cli.calibrate:beet_steel",
    "beet-beet": "beetdem.cli.calibrate_beet_beet:beet_beet",
}


def register(subparsers) -> None:
    p = subparsers.add_parser("calibrate", help="run a calibration pipeline (" + ", ".join(PIPELINES) + ")",
                              description=__doc__.splitlines()[0])
    p.add_argument("pipeline", choices=sorted(PIPELINES))
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--plot", default=None, metavar="DIR", help="save the fit curves (PNG) in DIR")
    p.add_argument("--store", default=None, metavar="DIR",
                   help="resumable store of finished runs (default: none, everything recomputed); "
                        "runs are keyed by their parameters only, so empty it after changing code")
    p.set_defaults(func=run)


def run(args) -> int:
    module, _, name = PIPELINES[args.pipeline].partition(":")
    return int(getattr(importlib.import_module(module), name)(args) or 0)


def beet_steel(args) -> int:
    import time

    from beetdem.calibrate import beet_steel as bs
    from beetdem.reference import load_paper_table

    t0 = time.perf_counter()
    cal = bs.calibrate_beet_steel(jobs=args.jobs, store=args.store, progress=True)
    wall = time.perf_counter() - t0
    paper = {"table2": "table2_restitution", "table3": "table3_static_friction",
             "table4": "table4_rolling_friction"}
    eqs = load_paper_table("printed_equations")
    for key, table in cal.tables.items():
        spec = table.spec
        ref = load_paper_table(paper[key], (spec.x_column, spec.y_column))
        ref_y = {round(float(x), 6): float(y) for x, y in zip(ref[spec.x_column], ref[spec.y_column])}
        print(f"\n{key} ({spec.parameter} -> {spec.response}, {spec.replicates} replicates)")
        print(f"  {'x':>7s} {'beetdem':>10s} {'± std':>8s} {'paper':>9s}  source")
        for r in table.rows:
            p = ref_y.get(round(r.x, 6))
            print(f"  {r.x:7.3f} {r.mean:10.2f} {r.std:8.2f} {'' if p is None else f'{p:9.2f}':>9s}  {r.source}")
        c = table.curve
        pe = {t: v for t, v in zip(eqs[eqs.equation == spec.equation].term,
                                   eqs[eqs.equation == spec.equation].value)}
        print(f"  {spec.equation}: y = {c.a:.5g} x² {c.b:+.5g} x {c.c:+.5g}  (R² = {c.r_squared:.4f}); "
              f"paper: y = {pe['a_x2']} x² {float(pe['b_x']):+g} x {float(pe['c']):+g} (R² = {pe['r_squared']})")
        print(f"  at the measured {table.target:g} {spec.unit}: {spec.parameter} = {table.calibrated:.4f} "
              f"(paper {pe['solved_x']}; inverted by {table.inverse})")
        if table.extended:
            print(f"  extension: {table.extended}")
    print(f"\ncalibrated beet–steel: e = {cal.restitution:.4f}, μs = {cal.static_friction:.4f}, "
          f"μr = {cal.rolling_friction:.4f}   (paper 0.508, 0.757, 0.099)")
    print("\nvalidation at the calibrated values (Eq. 5):")
    for v in cal.validation:
        print(f"  {v.experiment:24s} measured {v.measured:8.2f} {v.unit:3s} simulated {v.mean:8.2f} "
              f"± {v.standard_error:5.2f} (standard error; std {v.std:6.2f}, n = {len(v.runs)})  "
              f"error {v.relative_error_pct:5.2f} %")
    print(f"\nwall time {wall:.0f} s")
    if args.plot:
        for path in bs.plot_fits(cal, args.plot):
            print(f"wrote {path}")
    return 0
