"""Export a run store's finished calls as plain ``<key>.json`` records (one file per call).

    python3 scripts/export_run_records.py STORE_DIR OUT_DIR [--fn QUALNAME ...]
        [--skip-present-in DIR ...] [--meta]

STORE_DIR is one per-code-version folder of a pipeline's store (e.g.
``runs/beet-beet/<code version>``).  Copying OUT_DIR's files into the same folder of an
empty store — on another machine, after a fresh clone — resumes the pipeline there: the
store reads the records back when it is opened (:class:`beetdem.calibrate.runner.ResultStore`),
and nothing they hold is recomputed.  ``--fn`` keeps only the calls of these functions
(e.g. ``beetdem.calibrate.beet_beet.repose_run``: the runs of Tables 5 and 7, without the
verification runs' piles, which are about 1 MB each).  ``--skip-present-in DIR`` leaves out the
records whose ``<key>.json`` is already in DIR (another set's committed records, copied into the
store to resume from).  ``--meta`` writes ``OUT_DIR.meta.json`` beside the folder: the store's
code version (its folder name), the git commit of ``--repo`` (the checkout that ran the calls;
default this script's), the number of records in OUT_DIR and the time — the records themselves carry no code version.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import sys
from pathlib import Path

from beetdem.calibrate.beet_beet_tables import git_state
from beetdem.calibrate.runner import STORE_FILE, ResultStore

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", help="a store folder holding runs.sqlite")
    parser.add_argument("out", help="folder for the <key>.json records")
    parser.add_argument("--fn", action="append", default=None, help="qualified function name to keep (repeatable)")
    parser.add_argument("--skip-present-in", action="append", default=[], metavar="DIR",
                        help="leave out records already in DIR (repeatable)")
    parser.add_argument("--meta", action="store_true", help="write OUT_DIR.meta.json (code version, commit, count)")
    parser.add_argument("--repo", default=str(ROOT), help="the checkout whose git commit --meta records "
                        "(the one that ran the calls; default this script's)")
    args = parser.parse_args(argv)
    store_dir = Path(args.store)
    if not (store_dir / STORE_FILE).is_file():
        print(f"error: {store_dir / STORE_FILE} not found", file=sys.stderr)
        return 2
    for d in args.skip_present_in:
        if not Path(d).is_dir():
            print(f"error: --skip-present-in {d}: not a folder", file=sys.stderr)
            return 2
    present = {p.name for d in args.skip_present_in for p in Path(d).glob("*.json")}
    with ResultStore(store_dir) as store:
        files = store.export_json_records(args.out, fn_names=set(args.fn) if args.fn else None)
    skipped = [p for p in files if p.name in present]
    for p in skipped:
        p.unlink()
    kept = len(files) - len(skipped)
    print(f"{kept} records written to {args.out}" + (f" ({len(skipped)} already in --skip-present-in folders)"
                                                     if skipped else ""))
    if args.meta:
        out = Path(args.out)
        meta = {"folder": out.name, "generator": "scripts/export_run_records.py",
                "code_version": store_dir.resolve().name, "git": git_state(Path(args.repo)),
                "records": len(list(out.glob("*.json"))),
                "written_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
        out.with_name(out.name + ".meta.json").write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
