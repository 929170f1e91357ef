"""Export a run store's finished calls as plain ``<key>.json`` records (one file per call).

    python3 scripts/export_run_records.py STORE_DIR OUT_DIR [--fn QUALNAME ...]

STORE_DIR is one per-code-version folder of a pipeline's store (e.g.
``runs/beet-beet/<code version>``).  Copying OUT_DIR's files into the same folder of an
empty store — on another machine, after a fresh clone — resumes the pipeline there: the
store reads the records back when it is opened (:class:`beetdem.calibrate.runner.ResultStore`),
and nothing they hold is recomputed.  ``--fn`` keeps only the calls of these functions
(e.g. ``beetdem.calibrate.beet_beet.repose_run``: the runs of Tables 5 and 7, without the
verification runs' piles, which are about 1 MB each).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from beetdem.calibrate.runner import STORE_FILE, ResultStore


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", help="a store folder holding runs.sqlite")
    parser.add_argument("out", help="folder for the <key>.json records")
    parser.add_argument("--fn", action="append", default=None, help="qualified function name to keep (repeatable)")
    args = parser.parse_args(argv)
    if not (Path(args.store) / STORE_FILE).is_file():
        print(f"error: {Path(args.store) / STORE_FILE} not found", file=sys.stderr)
        return 2
    with ResultStore(args.store) as store:
        files = store.export_json_records(args.out, fn_names=set(args.fn) if args.fn else None)
    print(f"{len(files)} records written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
