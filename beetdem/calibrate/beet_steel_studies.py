"""Beet–steel studies (issue 5): drop orientation models, replicate spread, roll diagnostics.

Findings, not retunes: nothing here changes a default of the experiments or the
calibration.  Each study writes one CSV under ``reference/regenerated/`` with a
``.meta.json`` sidecar (command, git commit and dirty files, date, load average,
wall time) and is run as

    python3 -m beetdem.calibrate.beet_steel_studies drop-orientation [--jobs 1] [--seeds 20]
    python3 -m beetdem.calibrate.beet_steel_studies drop-replicates  [--jobs 1] [--seeds 40]
    python3 -m beetdem.calibrate.beet_steel_studies roll-replicates  [--jobs 1] [--seeds 40]
    python3 -m beetdem.calibrate.beet_steel_studies drop-sweep | roll-sweep [--jobs 1] [--seeds 20]

1. **drop-orientation** (``drop_study_orientation.csv``): Table 2's design
   (H0 = 450 mm, e = 0.41 … 0.56, μs = 0.757, μr = 0.099) under the orientation
   models of :mod:`beetdem.experiments.drop` (``principal``, ``crown-up``,
   ``crown-down``, ``uniform``) with seeds 0 … n−1, and a single sphere of the
   clump's volume-equivalent radius (rotation invariant: one run per e).  Per
   row: mean, sample std (ddof 1), standard error std/√n, coefficient of
   variation, the paper's row, the sphere's e²H0, and the centre-of-mass speed
   ratio v1/v0 and the mean of the largest number of simultaneous
   element–plate contacts during the impact.
2. **drop-replicates** (``drop_study_replicates.csv``): at beetdem's committed
   calibrated e (``calibrated_beet_steel.csv``), H0 = 400, 450, 500 mm, seeds
   1000 … 1000+n−1 (the validation's seeds): one row per run, so the spread
   and the replicate count needed for a standard error of 1 % of the target can
   be read off.
3. **roll-replicates** (``roll_study_replicates.csv``): rolling at the committed
   calibrated μr and at the sweep point μr = 0.055, each with seeds 0 … n−1
   *and* 1000 … 1000+n−1; one row per run with diagnostics from
   :class:`RollDiagnostics` (lateral offset and veer angle at rest, path length,
   where the centre of mass crossed the joint, airborne episodes and the
   largest lift of the lowest point above the flat plate, anywhere and within
   0.2 m beyond the joint line, after the first contact).

4. **drop-sweep**, **roll-sweep** (``drop_study_sweep_replicates.csv``,
   ``roll_study_sweep_replicates.csv``): Table 2 / Table 4 swept with n seeds
   per point instead of 5, fitted, inverted at the measured target, and
   validated there with the default validation counts (the other parameters at
   their committed calibrated values): does a better-averaged sweep reproduce
   the target?

The standard error of a mean of n independent replicates is s/√n (s the
sample standard deviation); the replicate count for a standard error of
``q`` × target is n = (s / (q · target))² (rounded up).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from beetdem.calibrate.runner import run_many
from beetdem.experiments import drop, roll
from beetdem.experiments.common import lowest_point_height

__all__ = ["standard_error", "replicates_for_standard_error", "drop_orientation_study",
           "drop_replicate_study", "roll_replicate_study", "sweep_replicate_study", "RollDiagnostics", "run_roll_diagnosed",
           "DROP_MODELS", "main"]

ROOT = Path(__file__).resolve().parents[2]
OUTDIR = ROOT / "reference" / "regenerated"
DROP_MODELS = drop.ORIENTATIONS + ("sphere",)
SWEEP_POINT_MU_R = 0.055   # the Table 4 extension point nearest beetdem's calibrated μr


def standard_error(values) -> float:
    """s / √n of a sample (s with ddof = 1); ValueError for fewer than two values."""
    v = np.asarray(values, float)
    if v.size < 2:
        raise ValueError(f"a standard error needs at least 2 values, got {v.size}")
    return float(v.std(ddof=1) / math.sqrt(v.size))


def replicates_for_standard_error(std: float, target: float, fraction: float = 0.01) -> int:
    """Smallest n with std / √n <= fraction · |target|: n = ⌈(std / (fraction · target))²⌉."""
    if not (std >= 0 and math.isfinite(std)):
        raise ValueError(f"std must be finite and >= 0, got {std}")
    if not (fraction > 0 and target != 0 and math.isfinite(target)):
        raise ValueError(f"need fraction > 0 and a finite non-zero target, got {fraction}, {target}")
    return max(1, math.ceil((std / (fraction * abs(target))) ** 2 - 1e-9))


# ---- 1. drop orientation models --------------------------------------------------------------
def drop_orientation_study(seeds: int = 20, jobs: int | None = 1, progress: bool = True):
    """Table 2's design under every orientation model (see the module docstring); a DataFrame."""
    import pandas as pd

    from beetdem.calibrate.beet_steel import SWEEPS
    from beetdem.geometry import representative_beet_template
    from beetdem.reference import load_paper_table

    spec = SWEEPS["table2"]
    paper = load_paper_table("table2_restitution", (spec.x_column, spec.y_column))
    paper_y = dict(zip(np.round(paper[spec.x_column], 6), paper[spec.y_column]))
    r_eq = drop.volume_equivalent_radius(representative_beet_template())
    base = drop.DropParams()
    rows = []
    for model in DROP_MODELS:
        if model == "sphere":
            params = [replace(base, restitution=x, shape="sphere", radius=r_eq) for x in spec.design]
            n = 1
        else:
            params = [replace(base, restitution=x, orientation=model, seed=s)
                      for x in spec.design for s in range(seeds)]
            n = seeds
        res = run_many(drop.run_drop, params, jobs=jobs, progress=progress, label=f"drop {model}")
        for k, x in enumerate(spec.design):
            chunk = res[k * n:(k + 1) * n]
            h1 = np.array([r.rebound_height for r in chunk]) * 1e3
            ratio = np.array([r.rebound_speed / r.impact_speed for r in chunk])
            std = float(h1.std(ddof=1)) if n > 1 else 0.0
            e2h0 = x * x * base.height * 1e3
            rows.append({"model": model, "restitution_x1": x, "n_runs": n,
                         "seeds": "-" if model == "sphere" else f"0-{seeds - 1}",
                         "rebound_height_mean_mm": float(h1.mean()), "std_mm": std,
                         "standard_error_mm": std / math.sqrt(n) if n > 1 else 0.0,
                         "cv_pct": 100.0 * std / float(h1.mean()),
                         "paper_y1_mm": float(paper_y[round(x, 6)]),
                         "mean_over_paper": float(h1.mean()) / float(paper_y[round(x, 6)]),
                         "sphere_e2H0_mm": e2h0, "mean_over_e2H0": float(h1.mean()) / e2h0,
                         "com_speed_ratio_mean": float(ratio.mean()),
                         "peak_contacts_mean": float(np.mean([r.peak_contacts for r in chunk])),
                         "min_mm": float(h1.min()), "max_mm": float(h1.max()),
                         "runs_mm": " ".join(f"{v:.4f}" for v in h1)})
    frame = pd.DataFrame(rows)
    settings = {"seeds": seeds, "design": list(spec.design), "drop_defaults": asdict(base),
                "sphere_radius_m": r_eq}
    return frame, settings


# ---- 2. replicate spread at the calibrated values -------------------------------------------
def committed_calibration() -> dict:
    """beetdem's committed calibrated e, μs, μr (reference/regenerated/calibrated_beet_steel.csv)."""
    from beetdem.reference import load_table

    row = load_table("regenerated", "calibrated_beet_steel",
                     ("restitution", "static_friction", "rolling_friction")).iloc[0]
    return {k: float(row[k]) for k in ("restitution", "static_friction", "rolling_friction")}


def drop_replicate_study(seeds: int = 40, jobs: int | None = 1, progress: bool = True):
    """One row per drop at the committed calibrated e, H0 = 400/450/500 mm, seeds 1000…."""
    import pandas as pd

    from beetdem.calibrate.beet_steel import VALIDATION_SEED

    e = committed_calibration()["restitution"]
    heights = (0.400, 0.450, 0.500)
    params = [drop.DropParams(height=h, restitution=e, seed=VALIDATION_SEED + k)
              for h in heights for k in range(seeds)]
    res = run_many(drop.run_drop, params, jobs=jobs, progress=progress, label="drop replicates")
    frame = pd.DataFrame([{"drop_height_H0_mm": round(p.height * 1e3, 6), "restitution": e,
                           "seed": p.seed, "rebound_height_mm": r.rebound_height * 1e3,
                           "com_speed_ratio": r.rebound_speed / r.impact_speed,
                           "contact_duration_ms": r.contact_duration * 1e3,
                           "peak_contacts": r.peak_contacts,
                           "peak_normal_force_N": r.peak_normal_force}
                          for p, r in zip(params, res)])
    return frame, {"seeds": f"{VALIDATION_SEED}-{VALIDATION_SEED + seeds - 1}", "restitution": e}


@dataclass(frozen=True)
class RollDiagnosis:
    """One roll with diagnostics (SI; angles in rad)."""

    rolling_friction: float
    seed: int
    rolling_distance: float   # L [m]
    lateral_offset: float     # y at rest [m]
    veer: float               # atan2(y, x) of the rest position seen from the joint centre [rad]
    path_length: float        # horizontal path beyond the joint [m]
    rest_time: float          # [s]
    joint_y: float            # y where the centre of mass crossed x = 0 [m]
    joint_speed: float        # speed of the centre of mass at the crossing [m/s]
    joint_heading: float      # direction of the velocity there, atan2(vy, vx) [rad]
    airborne_episodes: int    # times all contacts were lost after the first contact
    airborne_time: float      # total time without contact after the first contact [s]
    max_lift: float           # largest lowest-point height above the flat plate while airborne, x > 0 [m]
    joint_lift: float         # the same within JOINT_ZONE of the joint line (0 < x < 0.2 m) [m]
    joint_airborne_time: float  # time without contact while 0 < x < 0.2 m [s]


JOINT_ZONE = 0.2   # [m] beyond the joint line: where a bounce off the joint is counted


class RollDiagnostics:
    """Read-only observer of a roll (every ``every`` steps): joint crossing and flights."""

    def __init__(self, every: int):
        self.every = int(every)
        self.touched = False
        self.flying = False
        self.episodes = 0
        self.air_steps = 0
        self.max_lift = self.joint_lift = 0.0
        self.joint_air_steps = 0
        self.prev = None
        self.joint = (math.nan, math.nan, math.nan)

    def __call__(self, sim) -> None:
        x, y = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        touching = int(sim.slot_n.sum()) > 0
        if touching:
            self.touched, self.flying = True, False
        elif self.touched:
            if not self.flying:
                self.episodes += 1
            self.flying = True
            self.air_steps += self.every
            if x > 0:
                lift = lowest_point_height(sim)
                self.max_lift = max(self.max_lift, lift)
                if x < JOINT_ZONE:
                    self.joint_lift = max(self.joint_lift, lift)
                    self.joint_air_steps += self.every
        if self.prev is not None and self.prev[0] <= 0.0 < x and math.isnan(self.joint[0]):
            v = sim.vel[0]
            self.joint = (y, float(np.linalg.norm(v)), math.atan2(float(v[1]), float(v[0])))
        self.prev = (x, y)


def run_roll_diagnosed(p: roll.RollParams) -> RollDiagnosis:
    """:func:`beetdem.experiments.roll.run_roll` with a :class:`RollDiagnostics` observer
    every step (the observer only reads the state: L is the same as without it)."""
    diag = RollDiagnostics(every=1)
    r = roll.run_roll(p, observers=(diag,))
    return RollDiagnosis(p.rolling_friction, p.seed, r.rolling_distance, r.lateral_offset,
                         math.atan2(r.lateral_offset, r.rolling_distance), r.path_length, r.rest_time,
                         *diag.joint, diag.episodes, diag.air_steps * r.dt, diag.max_lift,
                         diag.joint_lift, diag.joint_air_steps * r.dt)


def roll_replicate_study(seeds: int = 40, jobs: int | None = 1, progress: bool = True):
    """Rolls at the committed calibrated μr and at 0.055, seeds 0… and 1000…, with diagnostics."""
    import pandas as pd

    from beetdem.calibrate.beet_steel import VALIDATION_SEED

    mu_r = committed_calibration()["rolling_friction"]
    params = [roll.RollParams(rolling_friction=m, seed=s0 + k)
              for m in (mu_r, SWEEP_POINT_MU_R) for s0 in (0, VALIDATION_SEED) for k in range(seeds)]
    res = run_many(run_roll_diagnosed, params, jobs=jobs, progress=progress, label="roll replicates")
    rows = []
    for r in res:
        d = asdict(r)
        rows.append({"rolling_friction": d.pop("rolling_friction"), "seed": d.pop("seed"),
                     "seed_block": "1000+" if r.seed >= VALIDATION_SEED else "0+",
                     "rolling_distance_mm": r.rolling_distance * 1e3,
                     "lateral_offset_mm": r.lateral_offset * 1e3, "veer_deg": math.degrees(r.veer),
                     "path_length_mm": r.path_length * 1e3, "rest_time_s": r.rest_time,
                     "joint_y_mm": r.joint_y * 1e3, "joint_speed_m_s": r.joint_speed,
                     "joint_heading_deg": math.degrees(r.joint_heading),
                     "airborne_episodes": r.airborne_episodes, "airborne_time_ms": r.airborne_time * 1e3,
                     "max_lift_mm": r.max_lift * 1e3, "joint_lift_mm": r.joint_lift * 1e3,
                     "joint_airborne_time_ms": r.joint_airborne_time * 1e3})
    return pd.DataFrame(rows), {"seeds": f"0-{seeds - 1} and {VALIDATION_SEED}-{VALIDATION_SEED + seeds - 1}",
                                "rolling_friction": [mu_r, SWEEP_POINT_MU_R],
                                "roll_defaults": asdict(roll.RollParams())}


# ---- 4. more sweep replicates ----------------------------------------------------------------
def sweep_replicate_study(table: str, seeds: int = 20, jobs: int | None = 1, progress: bool = True,
                          validation: int | None = None):
    """Table 2 or 4 swept with ``seeds`` replicates per point (seeds 0…, extension rule as in
    the pipeline), fitted and inverted at the measured target, then validated at the
    solved value with ``validation`` independent runs (seeds 1000…; default
    :data:`~beetdem.calibrate.beet_steel.VALIDATION_RUNS`).  Rows: ``kind`` = sweep | fit |
    validation (reported units)."""
    import pandas as pd

    from beetdem.calibrate import beet_steel as bs

    spec = replace(bs.SWEEPS[table], replicates=seeds)
    target = bs.measured_targets()[table]
    t = bs.sweep_and_fit(spec, target, jobs=jobs, progress=progress)
    rows = [{"kind": "sweep", "experiment": table, "x": r.x, "n_runs": len(r.values), "mean": r.mean,
             "std": r.std, "standard_error": r.std / math.sqrt(len(r.values)), "source": r.source,
             "target": target, "relative_error_pct": math.nan} for r in t.rows]
    c = t.curve
    rows.append({"kind": "fit", "experiment": table, "x": t.calibrated, "n_runs": seeds,
                 "mean": float(c(t.calibrated)), "std": math.nan, "standard_error": math.nan,
                 "source": f"y = {c.a:.6g} x^2 {c.b:+.6g} x {c.c:+.6g}, R2 = {c.r_squared:.5f}; {t.extended}",
                 "target": target, "relative_error_pct": math.nan})
    n = validation or (bs.VALIDATION_RUNS.drop if table == "table2" else bs.VALIDATION_RUNS.roll)
    runs = bs.ValidationRuns(drop=n if table == "table2" else 2, slide=2, roll=n if table == "table4" else 2)
    cal = committed_calibration()
    e = t.calibrated if table == "table2" else cal["restitution"]
    mu_r = t.calibrated if table == "table4" else cal["rolling_friction"]
    keep = ("rebound_beet_steel",) if table == "table2" else ("rolling_beet_steel",)
    for v in bs.run_validation(e, cal["static_friction"], mu_r, jobs=jobs, progress=progress, runs=runs):
        if v.experiment.startswith(keep):
            rows.append({"kind": "validation", "experiment": v.experiment, "x": v.parameter_value,
                         "n_runs": len(v.runs), "mean": v.mean, "std": v.std,
                         "standard_error": v.standard_error, "source": f"seeds {bs.VALIDATION_SEED}+",
                         "target": v.measured, "relative_error_pct": v.relative_error_pct})
    return pd.DataFrame(rows), {"table": table, "sweep_replicates": seeds, "validation_runs": n,
                                "spec": asdict(spec)}


def drop_sweep_study(seeds: int = 20, jobs: int | None = 1, progress: bool = True):
    return sweep_replicate_study("table2", seeds, jobs, progress)


def roll_sweep_study(seeds: int = 20, jobs: int | None = 1, progress: bool = True):
    return sweep_replicate_study("table4", seeds, jobs, progress)


# ---- writing --------------------------------------------------------------------------------
def _git_state() -> dict:
    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True).stdout
    status = git("status", "--porcelain", "--untracked-files=no").splitlines()
    return {"commit": git("rev-parse", "HEAD").strip(), "dirty_files": [s[3:] for s in status if s.strip()]}


def write_study(frame, path: Path, settings: dict, command: str, wall: float, load_before) -> list[Path]:
    path.parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)
    meta = {"generator": "beetdem/calibrate/beet_steel_studies.py", "command": command,
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "git": _git_state(), "python": sys.version.split()[0], "wall_seconds": round(wall, 1),
            "load_average_before": load_before, "load_average_after": list(os.getloadavg()),
            "settings": settings, "file": path.name}
    side = path.with_suffix(".meta.json")
    side.write_text(json.dumps(meta, indent=1, sort_keys=True, default=str) + "\n")
    return [path, side]


STUDIES = {"drop-orientation": (drop_orientation_study, "drop_study_orientation.csv", 20),
           "drop-replicates": (drop_replicate_study, "drop_study_replicates.csv", 40),
           "roll-replicates": (roll_replicate_study, "roll_study_replicates.csv", 40),
           "drop-sweep": (drop_sweep_study, "drop_study_sweep_replicates.csv", 20),
           "roll-sweep": (roll_sweep_study, "roll_study_sweep_replicates.csv", 20)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=sorted(STUDIES))
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--seeds", type=int, default=None, help="replicates per point (study default)")
    parser.add_argument("--outdir", default=str(OUTDIR))
    args = parser.parse_args(argv)
    fn, name, default_seeds = STUDIES[args.study]
    seeds = args.seeds or default_seeds
    if seeds < 2:
        raise SystemExit(f"--seeds must be >= 2, got {seeds}")
    load = list(os.getloadavg())
    t0 = time.perf_counter()
    frame, settings = fn(seeds=seeds, jobs=args.jobs, progress=True)
    wall = time.perf_counter() - t0
    command = "python3 -m beetdem.calibrate.beet_steel_studies " + " ".join(argv or sys.argv[1:])
    for path in write_study(frame, Path(args.outdir) / name, settings, command, wall, load):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
