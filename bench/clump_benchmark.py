#!/usr/bin/env python3
"""Clump-pile benchmark: 300 fourteen-sphere beets settled on a plate, beetdem and Yade in the same run.

The scene (issue 3, "Benchmark", second case): ``--clumps`` copies of the
representative beet (``beetdem.geometry.representative_beet_template()``: 14
element spheres, radii 20–56 mm, 1.078 kg) placed by seeded random sequential
placement with random orientations in a column of radius ``--fill-radius``
(``_clump_fill.py``; the column has no wall), dropped on an infinite steel
plane z = 0 and settled in beetdem (Table 1 materials, the paper's beet–beet
e = 0.534, μs = 0.728, μr = 0.08 and beet–steel e = 0.508, μs = 0.757,
μr = 0.099, rolling "cdt"; dt = 2.55487e-4 s) until the mean kinetic energy per
clump is below 1e-4 J (at most ``--settle-max-s``).  The settled pile
(``settled_clumps.txt``: cx cy cz qw qx qy qz; ``settled_spheres.txt``: x y z r,
14 rows per clump) is the common start of both timings:

1. Yade (``yade_clump_pile.py`` under ``yade -n -x -j 1``): the same element
   spheres as Yade clumps on a steel ``utils.wall``; 500 untimed steps, then
   3 × 2000 timed;
2. beetdem on 1 and 2 threads: a new Simulation from the settled poses at rest;
   500 untimed steps (the last 100 a probe), then 3 × 2000 timed
   ``Simulation.advance(2000)``; final positions compared bitwise;
3. Yade again (``--no-bracket`` skips it); the ratio is beetdem's median over
   the median of all Yade runs of this script run.

Usage::

    python3 bench/clump_benchmark.py                               # 300 clumps
    python3 bench/clump_benchmark.py --workdir /tmp/clumps --reuse-settled
    python3 bench/clump_benchmark.py --clumps 30 --steps 200 --no-json   # quick check
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import _beetdem_pile as bp  # noqa: E402
import _clump_fill as cf  # noqa: E402
from _machine import debian_package_version, git_commit, machine_info, result_path, utc_now  # noqa: E402

KE_PER_CLUMP = 1e-4   # [J] rest threshold, as yade_repose.py
YADE_SCRIPT = os.path.join(HERE, "yade_clump_pile.py")
SKIP_YADE = "skipped: yade not installed (apt-get install yade)"


def template_array(template) -> np.ndarray:
    """(k, 4) element offsets and radii [m] in the body (principal) frame."""
    return np.column_stack([template.offsets, template.radii])


def clump_scene(template, centres: np.ndarray, quats: np.ndarray):
    """Clumps of ``template`` at ``centres`` (centre of mass) with ``quats`` (w, x, y, z)
    on a steel plane z = 0; the scene's default materials and interactions (Table 1,
    the paper's beet–beet and beet–steel sets)."""
    from beetdem.engine.scene import Scene
    from beetdem.engine.walls import PlaneWall

    scene = Scene()
    for c, q in zip(centres, quats):
        scene.add_body(template, c, q)
    scene.add_wall(PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="steel", name="plate"))
    return scene


def settle_clumps(template, n: int, fill_radius: float, seed: int, max_s: float,
                  threads: int) -> dict:
    """Place and drop ``n`` clumps, settle in beetdem; returns poses, spheres and figures."""
    from beetdem.engine.simulation import Simulation

    fill = cf.fill_cylinder(template_array(template), n, fill_radius, seed=seed)
    sim = Simulation(clump_scene(template, fill.centres, fill.quats), dt=bp.DT, threads=threads)
    t_fall = float(np.sqrt(2 * fill.top / 9.81)) + 0.5
    t0 = time.perf_counter()
    res = sim.run(stop=lambda s: s.time > t_fall and s.kinetic_energy() / n < KE_PER_CLUMP,
                  max_duration=max_s, check_every=200)
    wall = time.perf_counter() - t0
    return {"centres": sim.pos.copy(), "quats": sim.quat.copy(),
            "spheres": np.column_stack([sim.elem_pos, sim.elem_radius]),
            "fill_top_m": fill.top, "steps": res.steps, "sim_time_s": res.sim_time,
            "rest_reached": res.reason == "stopped", "wall_s": wall,
            "ke_per_clump_J": sim.kinetic_energy() / n,
            "pile_top_m": float((sim.elem_pos[:, 2] + sim.elem_radius).max()),
            "pile_radius_m": float(np.hypot(sim.pos[:, 0], sim.pos[:, 1]).max())}


def save_settled(workdir: str, st: dict, meta: dict) -> None:
    np.savetxt(os.path.join(workdir, "settled_clumps.txt"), np.column_stack([st["centres"], st["quats"]]),
               fmt="%.17g", header="cx cy cz [m] (centre of mass) qw qx qy qz")
    np.savetxt(os.path.join(workdir, "settled_spheres.txt"), st["spheres"], fmt="%.17g",
               header="x y z r [m], one element sphere a line, 14 consecutive lines per clump")
    with open(os.path.join(workdir, "settled.json"), "w", encoding="utf-8") as fh:
        json.dump(meta | {k: v for k, v in st.items() if not isinstance(v, np.ndarray)}, fh, indent=1)


def load_settled(workdir: str, meta: dict) -> dict | None:
    """The settled pile of a previous run in ``workdir`` if made with the same ``meta``."""
    path = os.path.join(workdir, "settled.json")
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as fh:
        info = json.load(fh)
    if any(info.get(k) != v for k, v in meta.items()):
        return None
    poses = np.loadtxt(os.path.join(workdir, "settled_clumps.txt"), ndmin=2)
    return info | {"centres": poses[:, :3], "quats": poses[:, 3:], "reused": True}


def run_yade(workdir: str, spheres: str, steps: int, runs: int, settle: int, threads: int,
             label: str) -> dict:
    """``yade -n -x -j threads yade_clump_pile.py``; returns its JSON record."""
    yade = shutil.which("yade")
    if yade is None:
        return {"status": "skipped", "reason": SKIP_YADE}
    out = os.path.join(workdir, f"yade_{label}.json")
    cmd = [yade, "-n", "-x", "-j", str(threads), YADE_SCRIPT, "--spheres", spheres,
           "--steps", str(steps), "--runs", str(runs), "--settle", str(settle), "--out", out]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=1800)
    if proc.returncode != 0 or not os.path.exists(out):
        tail = (proc.stderr.strip() or proc.stdout.strip()).splitlines()[-3:]
        return {"status": "failed", "reason": f"exit {proc.returncode}: {' | '.join(tail)}"}
    with open(out, encoding="utf-8") as fh:
        return {"status": "ok", **json.load(fh)}


def _m(x) -> str:
    return "—" if x is None else f"{x / 1e6:.3f}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--clumps", type=int, default=300)
    p.add_argument("--fill-radius", type=float, default=0.5, help="placement column radius [m] (0.5)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--settle-max-s", type=float, default=4.0, help="beetdem settle cap [s simulated] (4)")
    p.add_argument("--threads", default="1,2", help="beetdem thread counts (1,2)")
    p.add_argument("--yade-threads", type=int, default=1)
    p.add_argument("--steps", type=int, default=2000, help="timed steps per run (2000)")
    p.add_argument("--runs", type=int, default=3, help="timed runs (3)")
    p.add_argument("--untimed", type=int, default=bp.DEFAULT_SETTLE_STEPS,
                   help=f"untimed steps before timing, both codes ({bp.DEFAULT_SETTLE_STEPS})")
    p.add_argument("--budget", type=float, default=240.0,
                   help="skip a beetdem thread count whose probe projects beyond this [s] (240)")
    p.add_argument("--threading-layer", choices=("default", "tbb", "omp", "workqueue"),
                   default="default", help="NUMBA_THREADING_LAYER for beetdem (default: beetdem's choice, OpenMP first; beetdem/_jit.py)")
    p.add_argument("--no-bracket", dest="bracket", action="store_false")
    p.add_argument("--workdir", default=None)
    p.add_argument("--reuse-settled", action="store_true")
    p.add_argument("--out", default=None)
    p.add_argument("--no-json", action="store_true")
    a = p.parse_args(argv)
    threads_list = [int(t) for t in a.threads.split(",")]
    if a.threading_layer != "default":   # read when numba is first imported (below)
        os.environ["NUMBA_THREADING_LAYER"] = a.threading_layer
    if min([a.clumps, a.steps, a.runs, a.yade_threads] + threads_list) <= 0 or a.fill_radius <= 0:
        p.error("--clumps, --steps, --runs, --threads, --yade-threads and --fill-radius must be positive")
    from beetdem.geometry import representative_beet_template

    template = representative_beet_template()
    started = utc_now()
    workdir = a.workdir or tempfile.mkdtemp(prefix="beetdem-clumps-")
    os.makedirs(workdir, exist_ok=True)
    meta = {"clumps": a.clumps, "fill_radius_m": a.fill_radius, "seed": a.seed,
            "settle_max_s": a.settle_max_s, "template": template.name or "representative beet",
            "template_elements": template.n_elements, "template_mass_kg": template.mass}
    record = {"benchmark": "settled pile of fourteen-sphere clumps on a plate (issue 3)",
              "started_utc": started.isoformat(), "machine": machine_info(),
              "beetdem_commit": git_commit(), "workdir": os.path.abspath(workdir), **meta,
              "dt_s": bp.DT, "timed_steps_per_run": a.steps, "timed_runs": a.runs,
              "untimed_steps": a.untimed, "yade_debian_package": debian_package_version("yade")}
    st = load_settled(workdir, meta) if a.reuse_settled else None
    if st is None:
        print(f"placing {a.clumps} clumps and settling them in beetdem (at most {a.settle_max_s} s) ...",
              flush=True)
        st = settle_clumps(template, a.clumps, a.fill_radius, a.seed, a.settle_max_s, threads_list[0])
        save_settled(workdir, st, meta)
        st["reused"] = False
    record["settle"] = {k: v for k, v in st.items() if not isinstance(v, np.ndarray)}
    print(f"settled pile: {st['steps']} steps ({st['sim_time_s']:.2f} s simulated, rest reached "
          f"{st['rest_reached']}, {st['wall_s']:.0f} s wall), top {st['pile_top_m']:.3f} m; "
          f"workdir {workdir}", flush=True)
    spheres = os.path.join(workdir, "settled_spheres.txt")
    record["loadavg_before"] = list(os.getloadavg())
    print(f"timing Yade ({a.yade_threads} thread) {a.runs} x {a.steps} steps "
          f"(load average {record['loadavg_before'][0]:.2f}) ...", flush=True)
    record["yade"] = run_yade(workdir, spheres, a.steps, a.runs, a.untimed, a.yade_threads, "before")
    record["beetdem"] = {}
    for threads in threads_list:
        print(f"timing beetdem on {threads} thread(s) ...", flush=True)
        try:
            rec, _ = bp.time_scene(clump_scene(template, st["centres"], st["quats"]), a.steps, threads,
                                   a.runs, a.untimed, a.budget, dt=bp.DT, skin=None)
            record["beetdem"][str(threads)] = {"status": "ok", **rec}
        except bp.OverBudget as exc:
            record["beetdem"][str(threads)] = {"status": "over budget", "reason": str(exc)}
    ok = {t: r for t, r in record["beetdem"].items() if r["status"] == "ok"}
    record["bitwise_identical_across_threads"] = (
        None if len(ok) < 2 else len({r["positions_sha256"] for r in ok.values()}) == 1)
    if a.bracket and record["yade"].get("status") == "ok":
        print("timing Yade again ...", flush=True)
        record["yade_after"] = run_yade(workdir, spheres, a.steps, a.runs, a.untimed, a.yade_threads,
                                        "after")
    record["loadavg_after"] = list(os.getloadavg())
    yade_rates = [r["sphere_steps_per_s"] for key in ("yade", "yade_after")
                  for r in record.get(key, {}).get("runs", [])]
    ref = statistics.median(yade_rates) if yade_rates else None
    record["yade_reference_sphere_steps_per_s"] = ref
    record["ratios"] = {t: r["median_element_steps_per_s"] / ref for t, r in ok.items()} if ref else {}
    import numba

    try:
        record["numba_threading_layer"] = numba.threading_layer()
    except ValueError:
        record["numba_threading_layer"] = None
    record["finished_utc"] = utc_now().isoformat()

    print(f"\n{'code':<24} {'Msteps/s':>9} {'contacts':>8} {'wall c.':>8}  {'beetdem/Yade':>12}  runs")
    for key, when in (("yade", "before"), ("yade_after", "after")):
        y = record.get(key)
        if y and y.get("status") == "ok":
            print(f"{'Yade -j%d %s' % (y['omp_threads'], when):<24} {_m(y['median_sphere_steps_per_s']):>9} "
                  f"{y['contacts_per_element']:>8.3f} {y['wall_contacts_per_element']:>8.3f}  {'':>12}  "
                  + ", ".join(_m(r["sphere_steps_per_s"]) for r in y["runs"]))
        elif y:
            print(f"{'Yade':<24} {y['status']}: {y['reason']}")
    for t, r in record["beetdem"].items():
        label = f"beetdem {t} thread{'s' if t != '1' else ''}"
        if r["status"] == "ok":
            ratio = record["ratios"].get(t)
            print(f"{label:<24} {_m(r['median_element_steps_per_s']):>9} {r['contacts_per_element']:>8.3f} "
                  f"{r['wall_contacts_per_element']:>8.3f}  {('%.3f' % ratio) if ratio else '—':>12}  "
                  + ", ".join(_m(x["element_steps_per_s"]) for x in r["runs"]))
        else:
            print(f"{label:<24} {r['status']}: {r['reason']}")
    same = record["bitwise_identical_across_threads"]
    if same is not None:
        print(f"beetdem positions after the timed steps bitwise identical on {'/'.join(ok)} threads: "
              f"{'yes' if same else 'NO'}")
    print(f"load average {record['loadavg_before'][0]:.2f} before, {record['loadavg_after'][0]:.2f} after; "
          f"Numba threading layer {record['numba_threading_layer']}")
    if not a.no_json:
        path = a.out or result_path("clumps", started)
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(record, fh, indent=1)
        print(f"wrote {path}")
    return 0


def _exit(code: int) -> None:
    """Flush and leave without interpreter finalisation: once (2026-12-13, load
    average ~7) a finished run's process sat in a sched_yield loop for minutes
    after main() returned, with a Numba (TBB) worker thread still running; the
    results were already written, so nothing is lost by skipping the clean-up."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    _exit(main())
