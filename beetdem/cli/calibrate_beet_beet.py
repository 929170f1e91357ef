"""The ``beet-beet`` pipeline of ``beetdem calibrate`` (section 3.4, full fidelity).

Prints the regenerated Tables 5–8 in short, the Eq. 10 optimum and its verification,
and the unloading validation; writes nothing into reference/ (``beetdem reproduce``
and scripts/regenerate_reference.py do).  Beet–steel parameters: beetdem's
reference/regenerated/calibrated_beet_steel.csv if present, else the paper's.
"""

from __future__ import annotations

from pathlib import Path


def beet_beet(args) -> int:
    from beetdem.calibrate.beet_beet import calibrate_beet_beet
    from beetdem.calibrate.beet_beet_tables import format_summary
    from beetdem.cli.reproduce import ROOT, beet_steel_values

    steel, source = beet_steel_values(ROOT / "reference" / "regenerated")
    print(f"beet–steel: {source}")
    store = Path(args.store) / "beet-beet" if args.store else None
    result = calibrate_beet_beet("full", jobs=args.jobs, store=store, progress=True, beet_steel=steel)
    print(format_summary(result))
    print(result.table8.to_string(index=False))
    return 0
