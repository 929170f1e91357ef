"""One full-fidelity beetdem cylinder-lifting run and the same scene in Yade, in one script run.

    python3 bench/repose_benchmark.py                  # beetdem full fidelity, then Yade (about 10 min)
    python3 bench/repose_benchmark.py --no-yade        # beetdem only
    python3 bench/repose_benchmark.py --n-beets 30 --radius-mm 300 --max-steps 3000   # smoke check

beetdem side: ``beetdem.experiments.repose.run_repose`` with ``repose_params("full")``
(number of beets, cylinder radius, lift speed, rest threshold of the full fidelity)
and the paper's beet–beet and beet–steel parameters (the values the Yade side uses,
``_yade_law.py``), one thread, after a small warm-up run so that Numba compilation is
not timed.  Yade side: ``yade -n -x -j 1 bench/yade_repose.py --full`` with the same
clump template (``reference/geometry/beet_clump14.csv``), number of clumps, cylinder
inner diameter, lift speed, lift clearance and rest threshold per clump.  Wall time
(perf_counter) and CPU time (beetdem: process CPU; Yade: CPU of the child process,
``RUSAGE_CHILDREN``) of each; the angle of both final piles measured by the same
``beetdem.measure.angle_of_repose_from_spheres``.  What still differs between the
two scenes (placement algorithm, facet vs analytic cylinder, lift stop rule, contact
law details) is written into the result file.  Writes ``bench/results/repose_<date>.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path[:0] = [HERE, ROOT]

import numpy as np  # noqa: E402

from _machine import git_commit, machine_info, result_path, utc_now  # noqa: E402

DIFFERENCES = [
    "placement: beetdem's packing.fill_cylinder vs bench/_clump_fill.py (both seeded random sequential "
    "addition, uniform orientations, 2 mm gap); different random beds of the same number of clumps",
    "cylinder: beetdem's analytic two-sided CylinderWall vs Yade's 48-facet geom.facetCylinder",
    "lift stop: beetdem stops when the lower edge is lift_clearance above the current highest beet point "
    "(checked every 50 steps); Yade when it is lift_clearance above the settled bed's top",
    "fill settle: beetdem at least 0.6 s then KE rule; Yade after the free-fall time of the column then KE rule",
    "contact law: see _yade_law.DEVIATIONS (rolling spring instead of type A, softer wall contact, "
    "Thornton damping with clipped normal force, beet-steel eta = beet-beet mu_r)",
]


def run_beetdem(args) -> dict:
    from beetdem.experiments.repose import repose_params, run_repose
    from beetdem.measure import angle_of_repose_from_spheres  # noqa: F401  (imported: compiled before timing)

    over = dict(seed=args.seed)
    if args.n_beets:
        over["n_beets"] = args.n_beets
    if args.radius_mm:
        over["cylinder_radius"] = args.radius_mm * 1e-3
    if args.lift_speed_mm_s:
        over["lift_speed"] = args.lift_speed_mm_s * 1e-3
    warm = repose_params("full", n_beets=12, cylinder_radius=0.25, fill_min_duration=0.02,
                         fill_max_duration=0.02, pile_min_duration=0.02, pile_max_duration=0.02,
                         lift_speed=5.0, toe_diameters=0.0, apex_diameters=0.0)  # a 12-beet heap is lower
                                                                                # than the stable window
    t0 = time.perf_counter()
    run_repose(warm)
    warm_wall = time.perf_counter() - t0
    p = repose_params("full", **over)
    load0 = os.getloadavg()
    c0, t0 = time.process_time(), time.perf_counter()
    r = run_repose(p)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return {"params": {k: v for k, v in p.as_dict().items() if k not in ("beet_beet", "beet_steel")},
            "beet_beet": p.as_dict()["beet_beet"], "beet_steel": p.as_dict()["beet_steel"],
            "warm_up_wall_s": warm_wall, "wall_s": wall, "process_cpu_s": cpu,
            "load_before": list(load0), "load_after": list(os.getloadavg()),
            "elements": int(len(r.element_radii)), "dt_s": r.dt,
            "steps": int(sum(ph.steps for ph in r.phases)),
            "element_steps_per_s": len(r.element_radii) * sum(ph.steps for ph in r.phases) / wall,
            "phases": [ph.as_dict() for ph in r.phases], "angle_deg": r.angle_deg, "std_deg": r.std_deg,
            "retained_beets": r.retained_beets, "_p": p}


def run_yade(args, p, out_dir) -> dict:
    yade = shutil.which("yade")
    if yade is None:
        return {"skipped": "yade not installed (apt-get install yade)"}
    cmd = [yade, "-n", "-x", "-j", "1", os.path.join(HERE, "yade_repose.py"), "--full",
           "--clumps", str(p.n_beets), "--cyl-diameter", repr(2 * p.cylinder_radius),
           "--cyl-height", "0.1", "--lift-speed", repr(p.lift_speed), "--lift-clearance", repr(p.lift_clearance),
           "--ke-per-clump", repr(p.ke_per_beet), "--seed", str(args.seed), "--out-dir", out_dir,
           "--clump", os.path.join(ROOT, "reference", "geometry", "beet_clump14.csv")]
    if args.max_steps:
        cmd += ["--max-steps", str(args.max_steps)]
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = {"command": " ".join(cmd[0:1] + [os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd[1:]]),
           "returncode": proc.returncode, "wall_s": wall,
           "process_cpu_s": (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime),
           "load_before": list(load0), "load_after": list(os.getloadavg()),
           "stdout_tail": proc.stdout.splitlines()[-8:], "stderr_tail": proc.stderr.splitlines()[-8:]}
    res = os.path.join(out_dir, "result.json")
    if proc.returncode == 0 and os.path.exists(res):
        with open(res, encoding="utf-8") as fh:
            rec = json.load(fh)
        out["result"] = {k: rec[k] for k in ("fill", "lift", "final_settle", "lift_run", "spheres", "clumps",
                                             "dt_s", "cylinder", "yade_version", "yade_debian_package",
                                             "deviations_from_edem") if k in rec}
        out["angle"] = yade_angle(os.path.join(out_dir, "final_spheres.txt"))
    return out


def yade_angle(path) -> dict:
    """Angle of the Yade pile by beetdem's measurement (all clumps; none are held after the lift)."""
    from beetdem.measure import angle_of_repose_from_spheres

    xyzr = np.loadtxt(path)
    a = angle_of_repose_from_spheres(xyzr[:, :3], xyzr[:, 3], floor_z=0.0, azimuths=8)
    return {"angle_deg": a.mean_deg, "std_deg": a.std_deg}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-beets", type=int, help="override the full fidelity's number of beets (smoke checks)")
    ap.add_argument("--radius-mm", type=float, help="override the cylinder radius [mm]")
    ap.add_argument("--lift-speed-mm-s", type=float, help="override the lift speed [mm/s]")
    ap.add_argument("--max-steps", type=int, help="Yade: cap per phase (smoke checks)")
    ap.add_argument("--no-yade", action="store_true")
    ap.add_argument("--out-dir", help="Yade's output folder (default a new /tmp/beetdem-repose-bench-*)")
    ap.add_argument("--no-json", action="store_true", help="do not write bench/results/repose_<date>.json")
    args = ap.parse_args(argv)
    started = utc_now()
    machine = machine_info()
    print(f"{started:%Y-%m-%d %H:%M:%S} UTC, load {machine['loadavg_1_5_15']}", flush=True)
    bd = run_beetdem(args)
    p = bd.pop("_p")
    print(f"beetdem: {p.n_beets} beets, r = {p.cylinder_radius} m, lift {p.lift_speed} m/s: "
          f"{bd['wall_s']:.1f} s wall, {bd['process_cpu_s']:.1f} s CPU, {bd['steps']} steps, "
          f"angle {bd['angle_deg']:.2f} ± {bd['std_deg']:.2f}°", flush=True)
    yd = {"skipped": "--no-yade"}
    if not args.no_yade:
        out_dir = args.out_dir or tempfile.mkdtemp(prefix="beetdem-repose-bench-")
        yd = run_yade(args, p, out_dir)
        if "result" in yd:
            r = yd["result"]
            print(f"Yade: fill {r['fill']['wall_s']:.1f} s wall, lift run {r['lift_run']['wall_s']:.1f} s wall; "
                  f"whole process {yd['wall_s']:.1f} s wall, {yd['process_cpu_s']:.1f} s CPU; "
                  f"angle {yd['angle']['angle_deg']:.2f} ± {yd['angle']['std_deg']:.2f}°", flush=True)
        else:
            print("Yade: " + json.dumps({k: yd[k] for k in yd if k != "result"})[:2000], flush=True)
    record = {"benchmark": "cylinder-lifting repose scene, beetdem full fidelity vs Yade (issue 6)",
              "started_utc": started.isoformat(), "finished_utc": utc_now().isoformat(), "machine": machine,
              "beetdem_commit": git_commit(), "beetdem": bd, "yade": yd, "differences": DIFFERENCES}
    if not args.no_json:
        path = result_path("repose", started)
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(record, fh, indent=1, default=str)
        print(f"wrote {path}")
    return 0 if "skipped" in yd or yd.get("returncode") == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
