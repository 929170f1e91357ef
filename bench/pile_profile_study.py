"""Is the lifted pile's angle growth with the number of beets in the window or in the flank?

``python3 bench/pile_profile_study.py run --n-beets 250,400,600 --seeds 0-9 --jobs 2``
``python3 bench/pile_profile_study.py read --out pile_profile_study``

``run`` simulates cylinder-lifting piles (``beetdem.experiments.repose``, full fidelity,
beet–beet values of ``--beet-beet``, beet–steel as committed) and keeps each pile's final
element spheres and its "free" mask (beets not held in the lifted cylinder) in
``runs/pile_profiles/<code_version>/n<N>_s<seed>.npz``; a pile already there is not
re-simulated.  ``read`` measures every stored pile four ways and writes one row per pile to
``reference/regenerated/<out>.csv`` with a ``.meta.json`` sidecar:

- ``default_deg``: beetdem's rule, 15–85 % of each view's apex height (``measure.profile``);
- ``absolute_deg``: the same pipeline, with each view's window set in beet diameters d
  (equivalent-volume diameter of the representative beet): from ``--toe-d`` d above the
  floor to ``--apex-d`` d below that view's apex;
- ``upper_deg``: 30–85 % of the apex height;
- ``ring_profile_mm``: highest element point [mm] in 50 mm rings from the axis (the apron
  of rolled-out roots shows as a plateau about one d high).

The declaration and reading are in ``reference/paper/NOTES.md`` ("Why the angle grows with
the pile").  Angles are mean ± sd over the 16 flanks of 8 views, as in ``run_repose``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
import time
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from beetdem.calibrate.beet_beet import code_version  # noqa: E402
from beetdem.experiments.repose import repose_params, run_repose, with_beet_beet  # noqa: E402
from beetdem.measure.profile import measure_profile  # noqa: E402
from beetdem.measure.silhouette import render_silhouette, view_azimuths  # noqa: E402

STORE = ROOT / "runs" / "pile_profiles"
OUTDIR = ROOT / "reference" / "regenerated"
RING = 0.05   # [m] ring width of the ring profile


def _pile_file(version: str, n_beets: int, seed: int) -> Path:
    return STORE / version / f"n{n_beets}_s{seed}.npz"


def simulate(task: tuple) -> str:
    """Run one pile and store it (task: n_beets, seed, (e, μs, μr), version)."""
    import repose_study as rs   # beet–steel as committed, the way the lift study takes it
    n_beets, seed, bb, version = task
    out = _pile_file(version, n_beets, seed)
    if out.exists():
        return f"{out.name}: stored"
    steel, _ = rs._beet_steel()
    params = with_beet_beet(repose_params("full", n_beets=n_beets, beet_steel=steel), *bb, seed=seed)
    c0 = time.process_time()
    res = run_repose(params)
    cpu = time.process_time() - c0
    k = len(res.element_radii) // n_beets
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, centres=res.element_positions, radii=res.element_radii,
                        elements_per_beet=k, angle_deg=res.angle_deg, std_deg=res.std_deg,
                        retained_beets=res.retained_beets, cpu_seconds=cpu,
                        params=json.dumps(params.as_dict()))
    return f"{out.name}: {res.angle_deg:.2f} deg, {cpu:.0f} s CPU"


def _window_angles(centres, radii, low, high, toe=0.0, apex=0.0, azimuths=8) -> np.ndarray:
    """The 2·``azimuths`` flank angles [deg] in the window from ``low`` to ``high`` of each
    view's apex height, also ``toe`` [m] above the floor and ``apex`` [m] below the apex at
    least (``measure.profile.stable_window``; low 0 and high 1 give a window in lengths
    alone); NaN for a view whose window is empty or too short."""
    out = []
    for phi in view_azimuths(azimuths):
        sil = render_silhouette(centres, radii, float(phi), floor_z=0.0)
        try:
            m = measure_profile(sil.mask, floor_line=sil.floor_line, low_fraction=low,
                                high_fraction=high, toe_height=toe / sil.pixel,
                                apex_depth=apex / sil.pixel)
        except ValueError:   # pile too low for the window (or too few points): not read
            out += [np.nan, np.nan]
            continue
        out += [m.left.angle, m.right.angle]
    return np.degrees(np.asarray(out))


def ring_profile(centres, radii, width=RING, r_max=2.0) -> np.ndarray:
    """Highest element point [m] per ring of ``width`` [m] from the z axis (NaN if empty)."""
    r_axis = np.hypot(centres[:, 0], centres[:, 1])
    top = centres[:, 2] + radii
    ring = (r_axis // width).astype(int)
    n = int(r_max / width)
    out = np.full(n, np.nan)
    for b in range(n):
        sel = ring == b
        if sel.any():
            out[b] = top[sel].max()
    return out


def read_pile(path: Path, d: float, toe_d: float, apex_d: float, azimuths: int = 8) -> dict:
    z = np.load(path)
    c, r = z["centres"], z["radii"]
    params = json.loads(str(z["params"]))
    n_beets = int(params["n_beets"])
    if int(z["retained_beets"]):   # their mask cannot be re-derived from the spheres alone
        raise ValueError(f"{path.name}: beets held in the cylinder; not supported by this study")
    default = _window_angles(c, r, 0.15, 0.85, azimuths=azimuths)
    upper = _window_angles(c, r, 0.30, 0.85, azimuths=azimuths)
    absol = _window_angles(c, r, 0.0, 1.0, toe_d * d, apex_d * d, azimuths=azimuths)
    height = float((c[:, 2] + r).max())
    prof = ring_profile(c, r)
    return dict(n_beets=n_beets, seed=int(params["seed"]),
                restitution=params["beet_beet"]["restitution"],
                static_friction=params["beet_beet"]["static_friction"],
                rolling_friction=params["beet_beet"]["rolling_friction"],
                run_angle_deg=float(z["angle_deg"]), default_deg=float(default.mean()),
                default_sd_deg=float(default.std(ddof=1)), absolute_deg=float(absol.mean()),
                absolute_sd_deg=float(absol.std(ddof=1)), upper_deg=float(upper.mean()),
                upper_sd_deg=float(upper.std(ddof=1)), pile_height_mm=1e3 * height,
                pile_height_d=height / d, cpu_seconds=float(z["cpu_seconds"]),
                ring_profile_mm=";".join("" if np.isnan(v) else f"{1e3 * v:.0f}" for v in prof),
                file=str(path.relative_to(ROOT)))


def _seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("run", "read"))
    ap.add_argument("--n-beets", default="250,400,600")
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--beet-beet", default="0.8,1.0,0.13", help="e,mu_s,mu_r (CCD centre)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--toe-d", type=float, default=1.5, help="absolute window: lowest level [d]")
    ap.add_argument("--apex-d", type=float, default=1.0, help="absolute window: below apex [d]")
    ap.add_argument("--out", default="pile_profile_study")
    ap.add_argument("--azimuths", type=int, default=8, help="read: views over 180 degrees (8)")
    ap.add_argument("--version", default=None,
                    help="read: the code version whose stored piles to read (default: the current)")
    a = ap.parse_args(argv)
    version = a.version or code_version()
    bb = tuple(float(s) for s in a.beet_beet.split(","))
    ns = [int(s) for s in a.n_beets.split(",")]
    if a.action == "run":
        # largest piles first so that the two processes finish together
        tasks = [(n, s, bb, version) for n in sorted(ns, reverse=True) for s in _seeds(a.seeds)]
        t0 = time.time()
        with get_context("spawn").Pool(a.jobs) as pool:   # spawn: GNU OpenMP is not fork-safe
            for i, msg in enumerate(pool.imap_unordered(simulate, tasks), 1):
                print(f"[{i}/{len(tasks)} {time.time() - t0:.0f} s] {msg}", flush=True)
        return 0
    import repose_study as rs
    d = rs.beet_diameter()
    files = sorted((STORE / version).glob("n*_s*.npz"))
    if not files:
        raise SystemExit(f"no stored piles in {STORE / version} (another code version? --version)")
    rows = [read_pile(f, d, a.toe_d, a.apex_d, a.azimuths) for f in files]
    rows = [r for r in rows if r["n_beets"] in ns and r["seed"] in _seeds(a.seeds)]
    df = pd.DataFrame(rows).sort_values(["n_beets", "seed"])
    df.insert(0, "code_version", version)   # the version the piles were simulated with
    out = OUTDIR / f"{a.out}.csv"
    df.to_csv(out, index=False, float_format="%.6g")
    meta = {"command": "python3 bench/pile_profile_study.py " + " ".join(argv or sys.argv[1:]),
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "code_version": version, "beet_diameter_m": d, "toe_d": a.toe_d, "apex_d": a.apex_d,
            "azimuths": a.azimuths,
            "git": rs._git_state(), "loadavg": list(os.getloadavg())}
    out.with_suffix(".meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(df.groupby("n_beets")[["run_angle_deg", "default_deg", "absolute_deg", "upper_deg",
                                 "pile_height_d"]].agg(["mean", "sem", "count"]).round(2).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
