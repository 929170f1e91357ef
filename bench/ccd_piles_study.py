"""Table 7 and its ANOVA with more piles per run: does the power analysis hold? (issue 6)

``python3 bench/ccd_piles_study.py --piles 6 [--jobs 2] [--out ccd_six_piles]``

The committed full-fidelity Table 7 (``reference/regenerated/table7.csv``) averages 3 piles per
run; ``beet_beet_power.csv`` estimates that the Y model would reach p < 0.01 with 80 % power at
6 piles per run.  This study keeps the 23 runs, their natural values and their seeds, takes the
committed pile angles as piles 0–2 (the engine changes since they were computed are bitwise
neutral; ``--check`` re-simulates pile 0 of the first centre run to confirm it) and simulates piles
3 … ``--piles``−1 with the seeds :func:`beetdem.calibrate.beet_beet.pile_seeds` gives them.  It
fits the same quadratic models (Y and the angle) to the run means and writes, to
``reference/regenerated``:

* ``OUT.csv`` — the 23 runs with all their piles' seeds and angles, the mean and Y;
* ``OUT_anova.csv`` — the type III ANOVA of both models (Design-Expert layout, as Table 8);
* ``OUT.meta.json`` — command, git state, code version, beet–steel values, times (and a
  short ``OUT_anova.meta.json`` pointing to it).

Runs go through :func:`beetdem.calibrate.runner.run_many` with a resumable store in
``runs/ccd_piles/<code_version>/``.  Nothing here changes the committed tables or the defaults.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from beetdem.calibrate.beet_beet import (CODED, FACTORS, anova_table, code_version,  # noqa: E402
                                         measured_angles, pile_seeds, repose_run)
from beetdem.calibrate.runner import run_many  # noqa: E402
from beetdem.experiments.repose import repose_params, with_beet_beet  # noqa: E402
from beetdem.stats import fit_quadratic_surface, relative_error_pct  # noqa: E402
from repose_study import _beet_steel, _git_state  # noqa: E402

OUTDIR = ROOT / "reference" / "regenerated"
STORE = ROOT / "runs" / "ccd_piles"


def committed_piles(table7: pd.DataFrame) -> list[list[float]]:
    """The committed pile angles of each run [deg]."""
    return [[float(v) for v in str(s).split(";")] for s in table7.pile_angles_deg]


def study_table(table7: pd.DataFrame, piles: list[list[float]], measured: float) -> pd.DataFrame:
    """Runs with their piles, the mean angle over them and Y (Eq. 5)."""
    t = table7[["no", *(f"{c}_coded" for c in CODED), *FACTORS, "seed"]].copy()
    t["piles"] = [len(p) for p in piles]
    t["seeds"] = [";".join(str(sd) for sd in pile_seeds(int(s0), len(p))) for s0, p in zip(t.seed, piles)]
    t["pile_angles_deg"] = [";".join(f"{a:.4f}" for a in p) for p in piles]
    t["pile_sd_deg"] = [float(np.std(p, ddof=1)) for p in piles]
    t["simulated_angle_deg"] = [float(np.mean(p)) for p in piles]
    t["relative_error_Y_pct"] = relative_error_pct(t.simulated_angle_deg.to_numpy(), measured)
    return t


def anova_both(t: pd.DataFrame) -> pd.DataFrame:
    """Type III ANOVA of the quadratic models of Y and of the angle, one frame."""
    coded = t[[f"{c}_coded" for c in CODED]].to_numpy()
    out = []
    for model, col in (("Y_pct", "relative_error_Y_pct"), ("angle_deg", "simulated_angle_deg")):
        surf = fit_quadratic_surface(coded, t[col].to_numpy(), CODED)
        a = anova_table(surf)
        a.insert(0, "model", model)
        a["r_squared"] = surf.r_squared
        out.append(a)
    return pd.concat(out, ignore_index=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--piles", type=int, default=6, help="piles per run in all (>= the committed 3)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--check", action="store_true",
                    help="also re-simulate pile 0 of the first centre run and compare it with the committed angle")
    ap.add_argument("--out", default="ccd_six_piles")
    a = ap.parse_args(argv)
    table7 = pd.read_csv(OUTDIR / "table7.csv")
    if set(table7.fidelity) != {"full"}:
        raise SystemExit("table7.csv is not the full-fidelity table")
    old = committed_piles(table7)
    n_old = len(old[0])
    if a.piles < n_old:
        raise SystemExit(f"--piles must be at least the committed {n_old}")
    steel, steel_src = _beet_steel()
    base = repose_params("full", beet_steel=steel)
    plist, where = [], []
    for k, row in table7.iterrows():
        for s in pile_seeds(int(row.seed), a.piles)[n_old:]:
            plist.append(with_beet_beet(base, row.restitution, row.static_friction, row.rolling_friction, seed=s))
            where.append(k)
    centre = int(np.flatnonzero((table7[[f"{c}_coded" for c in CODED]].to_numpy() == 0).all(axis=1))[0])
    if a.check:
        r = table7.iloc[centre]
        plist.append(with_beet_beet(base, r.restitution, r.static_friction, r.rolling_friction, seed=int(r.seed)))
    cv = code_version()
    load0, t0 = list(os.getloadavg()), time.perf_counter()
    res = run_many(repose_run, plist, jobs=a.jobs, store=STORE / cv, label="ccd piles")
    check = None
    if a.check:
        got, want = res.pop().angle_deg, old[centre][0]
        check = dict(run=int(table7.no.iloc[centre]), seed=int(table7.seed.iloc[centre]),
                     committed_deg=want, resimulated_deg=round(float(got), 4),
                     same_to_4_decimals=bool(abs(round(float(got), 4) - want) < 1e-9))
        print(f"check: run {check['run']} pile 0 committed {want:.4f}°, re-simulated {got:.4f}°")
    piles = [list(p) for p in old]
    for k, r in zip(where, res):
        piles[k].append(float(r.angle_deg))
    measured = measured_angles()[0]
    t = study_table(table7, piles, measured)
    t["fidelity"] = "full"
    an = anova_both(t)
    t.to_csv(OUTDIR / f"{a.out}.csv", index=False, float_format="%.6g")
    an.to_csv(OUTDIR / f"{a.out}_anova.csv", index=False, float_format="%.6g")
    meta = {"file": f"{a.out}.csv", "anova_file": f"{a.out}_anova.csv",
            "command": "python3 bench/ccd_piles_study.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "generator": "bench/ccd_piles_study.py", "fidelity": "full", "piles_per_run": a.piles,
            "committed_piles_per_run": n_old, "new_piles": len(where),
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "git": _git_state(), "code_version": cv, "python": sys.version.split()[0],
            "beet_steel": steel_src, "check": check, "measured_deg": measured,
            "wall_seconds": round(time.perf_counter() - t0, 1),
            "load_average_before": load0, "load_average_after": list(os.getloadavg())}
    (OUTDIR / f"{a.out}.meta.json").write_text(json.dumps(meta, indent=1, default=str) + "\n")
    (OUTDIR / f"{a.out}_anova.meta.json").write_text(json.dumps(
        {"file": f"{a.out}_anova.csv", "fidelity": "full", "generator": "bench/ccd_piles_study.py",
         "see": f"{a.out}.meta.json"}, indent=1) + "\n")
    for model in ("Y_pct", "angle_deg"):
        m = an[an.model == model].set_index("source")
        print(f"{model}: model p = {m.loc['Model', 'p_value']:.4g}, lack of fit p = "
              f"{m.loc['Lack of fit', 'p_value']:.4g}, R² = {m.r_squared.iloc[0]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
