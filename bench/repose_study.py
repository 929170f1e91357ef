"""Insensitivity studies of the beet–beet pile experiments (issue 6, items 1 and 5).

``python3 bench/repose_study.py lift --fidelity full --speeds 100,50 --seeds 0-4 --out NAME``
``python3 bench/repose_study.py unload --fidelity full --heights 800,400 --seeds 0-2 --out NAME``

Each run is one process-local call (``run_many(jobs=1)``: the 2 cores are shared),
stored as it finishes in ``runs/repose_study/<code_version>/runs.sqlite`` so an
interrupted study, re-run, computes only what is missing.  Rows are appended to
``reference/regenerated/NAME.csv`` (written with a ``.meta.json`` sidecar: command,
git commit and dirty files, date, load averages, code version, beet–steel values).
Beet–beet parameters: the paper's 0.534 / 0.728 / 0.080 unless ``--beet-beet`` is
given; beet–steel: ``reference/regenerated/calibrated_beet_steel.csv`` as it stands.

Per run, besides the angle: CPU and wall seconds, phase times, the pile's height
(highest element point of the free pile) also in equivalent-volume beet diameters,
its base radius (95th percentile of the element spheres' outer radial reach), and
the number of *detached* beets (no element within 1 mm of an element of another beet).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from beetdem.calibrate.beet_beet import code_version  # noqa: E402
from beetdem.calibrate.runner import run_many  # noqa: E402
from beetdem.experiments.common import root_diameter  # noqa: E402
from beetdem.experiments.repose import ReposeParams, repose_params, run_repose  # noqa: E402
from beetdem.experiments.unloading import UnloadingParams, run_unloading, unloading_params  # noqa: E402
from beetdem.geometry import representative_beet_template  # noqa: E402
from beetdem.materials import BEET, BEET_STEEL, Interaction  # noqa: E402

OUTDIR = ROOT / "reference" / "regenerated"
STORE = ROOT / "runs" / "repose_study"


def beet_diameter() -> float:
    """Equivalent-volume diameter of the representative beet [m]
    (:func:`beetdem.experiments.common.root_diameter`)."""
    return root_diameter(representative_beet_template(), BEET.density)


@dataclass(frozen=True)
class StudyRun:
    angle_deg: float
    std_deg: float
    n_flanks: int
    retained_beets: int
    wall_seconds: float
    cpu_seconds: float
    phase_times_s: tuple
    pile_height_mm: float
    base_radius_mm: float
    detached_beets: int


def pile_shape(result, n_beets: int, floor_z: float = 0.0) -> tuple[float, float, int]:
    """(height [m], base radius [m], detached beets) of the final element spheres (all
    beets, retained ones included: the height is then the lifted cylinder's load)."""
    c, r = result.element_positions, result.element_radii
    k = len(r) // n_beets
    body = np.repeat(np.arange(n_beets), k)
    tree = cKDTree(c)
    pairs = tree.query_pairs(2.0 * float(r.max()) + 1e-3, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    touch = (body[i] != body[j]) & (np.linalg.norm(c[i] - c[j], axis=1) < r[i] + r[j] + 1e-3)
    touched = np.zeros(n_beets, bool)
    touched[body[i[touch]]] = True
    touched[body[j[touch]]] = True
    low = np.full(n_beets, np.inf)
    np.minimum.at(low, body, c[:, 2] - r)
    on_floor = low < floor_z + 1e-3
    detached = int(np.sum(~touched & on_floor))   # lone beets lying on the floor
    reach = np.hypot(c[:, 0], c[:, 1]) + r
    return float((c[:, 2] + r).max() - floor_z), float(np.percentile(reach, 95)), detached


def _run(fn, params) -> StudyRun:
    c0 = time.process_time()
    res = fn(params)
    cpu = time.process_time() - c0
    h, rb, det = pile_shape(res, params.n_beets)
    return StudyRun(res.angle_deg, res.std_deg, len(res.flank_angles_deg), res.retained_beets,
                    res.wall_seconds, cpu, tuple(round(p.sim_time, 3) for p in res.phases),
                    h * 1e3, rb * 1e3, det)


def lift_run(params: ReposeParams) -> StudyRun:
    return _run(run_repose, params)


def unload_run(params: UnloadingParams) -> StudyRun:
    return _run(run_unloading, params)


def _seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def _floats(text: str | None) -> list[float | None]:
    return [None] if not text else [float(s) for s in text.split(",")]


def _git_state() -> dict:
    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True).stdout
    status = git("status", "--porcelain", "--untracked-files=no").splitlines()
    return {"commit": git("rev-parse", "HEAD").strip(), "dirty_files": [s[3:] for s in status if s.strip()]}


def _beet_steel() -> tuple[Interaction, str]:
    path = OUTDIR / "calibrated_beet_steel.csv"
    if not path.exists():
        return BEET_STEEL, "paper's 0.508, 0.757, 0.099 (no calibrated_beet_steel.csv)"
    row = pd.read_csv(path).iloc[0]
    s = Interaction(float(row.restitution), float(row.static_friction), float(row.rolling_friction))
    return s, f"{path.name} as committed: {s.restitution:.5f}, {s.static_friction:.5f}, {s.rolling_friction:.5f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kind", choices=("lift", "unload"))
    ap.add_argument("--fidelity", default="full", choices=("quick", "full"))
    ap.add_argument("--speeds", help="lift speeds [mm/s], comma-separated (lift)")
    ap.add_argument("--n-beets", help="numbers of beets, comma-separated")
    ap.add_argument("--radius-mm", help="cylinder / container radii [mm], comma-separated")
    ap.add_argument("--heights", help="release heights [mm] (unload)")
    ap.add_argument("--door-speed", type=float, default=None, help="door speed [mm/s] (unload)")
    ap.add_argument("--floor", default=None, choices=("steel", "beet"), help="floor material (unload)")
    ap.add_argument("--dt-fraction", type=float, default=None,
                    help="time step as a fraction of the Rayleigh time (default the experiment's 0.2)")
    ap.add_argument("--cylinder-wall", default="analytic", choices=("analytic", "mesh"))
    ap.add_argument("--beet-beet", default="0.534,0.728,0.080", help="e,mu_s,mu_r")
    ap.add_argument("--rolling-model", default="cdt", choices=("cdt", "epsd"),
                    help="beet–beet rolling model (beet–steel keeps the calibrated cdt)")
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--study", default="", help="label written in the 'study' column")
    ap.add_argument("--out", required=True, help="CSV name in reference/regenerated (rows appended)")
    a = ap.parse_args(argv)
    e, mus, mur = (float(x) for x in a.beet_beet.split(","))
    steel, steel_src = _beet_steel()
    bb = Interaction(e, mus, mur, rolling_model=a.rolling_model)
    plist, rows = [], []
    for n in _floats(a.n_beets):
        for rad in _floats(a.radius_mm):
            for v in (_floats(a.speeds) if a.kind == "lift" else _floats(a.heights)):
                for seed in _seeds(a.seeds):
                    over = dict(beet_beet=bb, beet_steel=steel, seed=seed, cylinder_wall=a.cylinder_wall)
                    if a.dt_fraction is not None:
                        over["dt_fraction"] = a.dt_fraction
                    if n is not None:
                        over["n_beets"] = int(n)
                    if a.kind == "lift":
                        if rad is not None:
                            over["cylinder_radius"] = rad * 1e-3
                        if v is not None:
                            over["lift_speed"] = v * 1e-3
                        p = repose_params(a.fidelity, **over)
                    else:
                        if rad is not None:
                            over["container_radius"] = rad * 1e-3
                        if v is not None:
                            over["release_height"] = v * 1e-3
                        if a.door_speed is not None:
                            over["door_speed"] = a.door_speed * 1e-3
                        if a.floor is not None:
                            over["floor"] = a.floor
                        p = unloading_params(a.fidelity, **over)
                    plist.append(p)
    fn = lift_run if a.kind == "lift" else unload_run
    cv = code_version()
    load0 = list(os.getloadavg())
    t0 = time.perf_counter()
    d = beet_diameter()
    for p, r in zip(plist, run_many(fn, plist, jobs=1, store=STORE / cv, label=a.kind)):
        row = dict(study=a.study or a.kind, fidelity=p.fidelity, cylinder_wall=p.cylinder_wall,
                   n_beets=p.n_beets)
        if a.kind == "lift":
            row.update(cylinder_radius_mm=p.cylinder_radius * 1e3, lift_speed_mm_s=p.lift_speed * 1e3)
        else:
            row.update(container_radius_mm=p.container_radius * 1e3, release_height_mm=p.release_height * 1e3,
                       door_speed_mm_s=p.door_speed * 1e3, floor=p.floor)
        row.update(restitution=e, static_friction=mus, rolling_friction=mur, seed=p.seed,
                   dt_fraction=p.dt_fraction)
        if a.rolling_model != "cdt":
            row["rolling_model"] = a.rolling_model
        r = asdict(r)
        row.update(angle_deg=r["angle_deg"], std_deg=r["std_deg"], n_flanks=r["n_flanks"],
                   retained_beets=r["retained_beets"], pile_height_mm=r["pile_height_mm"],
                   pile_height_diameters=r["pile_height_mm"] * 1e-3 / d, base_radius_mm=r["base_radius_mm"],
                   detached_beets=r["detached_beets"], wall_seconds=r["wall_seconds"],
                   cpu_seconds=r["cpu_seconds"], phase_times_s=";".join(str(t) for t in r["phase_times_s"]),
                   code_version=cv)
        rows.append(row)
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()
                       if k not in ("restitution", "static_friction", "rolling_friction", "code_version")),
              flush=True)
    new = pd.DataFrame(rows)
    path = OUTDIR / f"{a.out}.csv"
    old = pd.read_csv(path) if path.exists() else None
    frame = new if old is None else pd.concat([old, new], ignore_index=True)
    frame.to_csv(path, index=False, float_format="%.6g")
    side = path.with_suffix(".meta.json")
    meta = json.loads(side.read_text()) if side.exists() else {"file": path.name, "runs": []}
    meta.setdefault("runs", []).append({
        "command": "python3 bench/repose_study.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "generator": "bench/repose_study.py", "rows_appended": len(new),
        "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "git": _git_state(), "code_version": cv, "python": sys.version.split()[0],
        "beet_steel": steel_src, "beet_beet": [e, mus, mur], "beet_beet_rolling_model": a.rolling_model,
        "wall_seconds": round(time.perf_counter() - t0, 1),
        "load_average_before": load0, "load_average_after": list(os.getloadavg()),
        "equivalent_beet_diameter_mm": round(d * 1e3, 2)})
    side.write_text(json.dumps(meta, indent=1, default=str) + "\n")
    print(f"appended {len(new)} rows to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
