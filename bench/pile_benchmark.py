#!/usr/bin/env python3
"""Settled sphere-pile benchmark: beetdem against LIGGGHTS, timed in the same run.

The scene (issue 3, "Benchmark"): N polydisperse spheres, radii uniform in
20–56 mm, Table 1's beet material (G = 3 MPa, ν = 0.4, ρ = 1100 kg/m³), beet–beet
e = 0.534, μs = 0.728, μr = 0.08 (constant-torque rolling friction), settled
under gravity in a 1.5 m × 1.5 m box of plane walls, then a fixed number of steps
timed in the settled state.  Time step 2.55487e-4 s = 20 % of the Rayleigh time
of the 20 mm sphere.  Inputs: ``bench/liggghts/`` (the project's shared deck and
seeded pile generator, copied verbatim, see their provenance lines).

For each N the script

1. generates the seeded pile with the shared ``gen_pack.py`` (``pack_N.txt``:
   ``x y z r`` in metres, one sphere a line; ``pack_N.data`` for LIGGGHTS);
2. settles it in LIGGGHTS (``in.s1_settle``, 6000 steps for N <= 2000, else
   10,000) and exports the settled state (``in.s1_export``) to
   ``settled_N.dump`` (LIGGGHTS custom dump: id x y z radius vx vy vz omegax
   omegay omegaz, SI) and ``settled_N.txt`` (``x y z r`` in metres, sorted by
   atom id, the format of pack_N.txt) — beetdem starts its timing from that file;
3. times LIGGGHTS in the settled state (``in.s1_time``: 3 × 2000 steps, one
   core) and reads particle-steps/s from each ``Loop time of ...`` line and the
   mean particle–particle contacts per particle from the ``cavg`` thermo column;
4. times beetdem on 1 and 2 threads from ``settled_N.txt`` (one Simulation per
   thread count: built, a short untimed settle, then 3 × 2000 timed steps with
   ``Simulation.advance``; see ``_beetdem_pile.py``) and checks that both
   thread counts end bitwise identical;
5. times LIGGGHTS again (``--no-bracket`` skips it), so the ratio is taken
   against the median of the six LIGGGHTS runs around beetdem's;
6. once, measures Numba's compile time in a fresh process with an empty cache;
7. prints a table and writes ``bench/results/pile_<date>.json``.

Usage::

    python3 bench/pile_benchmark.py                 # N = 2000 and 10000
    python3 bench/pile_benchmark.py --quick         # N = 2000 only
    python3 bench/pile_benchmark.py --sizes 2000,5000 --workdir /tmp/pile --reuse-settled
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _beetdem_pile as bp  # noqa: E402
import _liggghts as lg  # noqa: E402
from _machine import (debian_package_version, git_commit, machine_info,  # noqa: E402
                      result_path, utc_now)

TIMED_STEPS_PER_RUN = 2000   # in.s1_time: "run 2000" three times
TIMED_RUNS = 3
DEFAULT_SIZES = (2000, 10000)
DEFAULT_THREADS = (1, 2)


# --------------------------------------------------------------------------
# beetdem side (bench/_beetdem_pile.py builds the deck's scene)
# --------------------------------------------------------------------------
def run_beetdem(pack_file: str, n_steps: int, threads: int) -> dict:
    """Time beetdem on the settled pile; the counterpart of one LIGGGHTS ``run``.

    Parameters
    ----------
    pack_file : str
        ``settled_N.txt`` — rows ``x y z r`` [m], the pile exactly as LIGGGHTS
        left it after settling.  Started from rest (the exported velocities are
        not used: in the N = 2000 pile the median speed is below 1 mm/s) and
        settled for ``_beetdem_pile.DEFAULT_SETTLE_STEPS`` untimed steps so the
        tangential springs load again.
    n_steps : int
        Steps to time (2000, as each LIGGGHTS ``run``), at dt = 2.55487e-4 s, same
        material, interaction (e = 0.534, μs = 0.728, μr = 0.08, type A rolling),
        gravity 9.81 m/s² along −z and the five plane walls (z = 0, x = 0, 1.5 m,
        y = 0, 1.5 m; beet material, as ``primitive type 1`` in
        ``bench/liggghts/common_liggghts.in``).
    threads : int
        Numba threads for the run.

    Returns
    -------
    dict
        ``element_steps_per_s`` (elements × steps / wall time of the timed
        ``Simulation.advance(n_steps)`` only: set-up, the first step (Numba
        compilation or cache load) and the settle excluded, reported as
        ``setup_s``, ``first_step_s``, ``settle_wall_s``) and
        ``contacts_per_element`` (element–element contacts with overlap per
        element, counted for both partners like LIGGGHTS's ``contact/atom``;
        wall contacts separately in ``wall_contacts_per_element``).
    """
    record, _ = bp.run_pile(bp.read_xyzr(pack_file), n_steps, threads, runs=1)
    return record


def time_beetdem(pack_file: str, threads_list: list[int], budget_s: float | None = None) -> dict:
    """Per thread count: one Simulation, settled, then TIMED_RUNS consecutive
    ``advance(TIMED_STEPS_PER_RUN)`` calls (as LIGGGHTS's three ``run 2000``); never raises.

    Every thread count runs the same steps from the same start, so the final
    positions must be bitwise identical: see :func:`bitwise_identical`.  A thread
    count whose 100-step probe projects the timed runs beyond ``budget_s`` is
    reported as "over budget" with the probe's speed, not timed.
    """
    out = {}
    try:
        xyzr = bp.read_xyzr(pack_file)
    except (OSError, ValueError) as exc:
        return {str(t): {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
                for t in threads_list}
    for threads in threads_list:
        try:
            rec, _ = bp.run_pile(xyzr, TIMED_STEPS_PER_RUN, threads, runs=TIMED_RUNS,
                                 budget_s=budget_s)
        except bp.OverBudget as exc:
            out[str(threads)] = {"status": "over budget", "reason": str(exc)}
            continue
        except Exception as exc:  # report it, keep the LIGGGHTS figures
            out[str(threads)] = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
            continue
        out[str(threads)] = {"status": "ok", **rec}
    return out


def bitwise_identical(results: dict) -> bool | None:
    """True if every successful thread count ended with the same positions and
    quaternions (sha256 of their bytes); None if fewer than two ran."""
    digests = {r["positions_sha256"] for r in results.values() if r.get("status") == "ok"}
    n_ok = sum(1 for r in results.values() if r.get("status") == "ok")
    return None if n_ok < 2 else len(digests) == 1


# --------------------------------------------------------------------------
# LIGGGHTS side
# --------------------------------------------------------------------------
def default_nsettle(n: int) -> int:
    """Settling steps of the shared README: 6000 for N = 2,000, 10,000 for N = 10,000."""
    return 6000 if n <= 2000 else 10000


def settle_liggghts(binary: str, workdir: str, n: int, seed: int, nsettle: int,
                    reuse: bool) -> dict:
    """Generate, settle and export pile N in ``workdir``; returns what was done."""
    restart = os.path.join(workdir, f"settled_{n}.restart")
    stamp = os.path.join(workdir, f"settled_{n}.json")
    if reuse and os.path.exists(restart) and os.path.exists(stamp):
        with open(stamp, encoding="utf-8") as fh:
            info = json.load(fh)
        if info.get("seed") == seed and info.get("nsettle") == nsettle:
            info["reused"] = True
            return info
    lg.generate_pack(workdir, n, seed)
    t0 = time.perf_counter()
    log = lg.run_deck(binary, workdir, "in.s1_settle", {"N": n, "nsettle": nsettle},
                      f"log.settle_{n}")
    wall = time.perf_counter() - t0
    rows = lg.parse_thermo_runs(log)
    last = rows[-1][-1] if rows and rows[-1] else {}
    lg.run_deck(binary, workdir, "in.s1_export", {"N": n}, f"log.export_{n}")
    dump = lg.read_settled_dump(os.path.join(workdir, f"settled_{n}.dump"))
    if len(dump) != n:
        raise lg.LiggghtsError(f"settled dump has {len(dump)} atoms, expected {n}")
    lg.write_xyzr(os.path.join(workdir, f"settled_{n}.txt"), dump[:, 1:5])
    info = {"seed": seed, "nsettle": nsettle, "settle_wall_s": wall,
            "settle_loop": [vars(t) for t in lg.parse_loop_times(log)],
            "ke_end_of_settle_J": last.get("KinEng"), "rke_end_of_settle_J": last.get("rke"),
            "geometric_contacts": lg.count_contacts(dump[:, 1:5]),
            "max_speed_end_of_settle_m_s": float((dump[:, 5:8] ** 2).sum(axis=1).max() ** 0.5),
            "settled_txt": os.path.join(workdir, f"settled_{n}.txt"),
            "settled_dump": os.path.join(workdir, f"settled_{n}.dump"), "reused": False}
    with open(stamp, "w", encoding="utf-8") as fh:
        json.dump(info, fh, indent=1)
    return info


def time_liggghts(binary: str, workdir: str, n: int, np_procs: int) -> dict:
    """Run ``in.s1_time`` (3 × 2000 steps) on the settled pile; parse rates and contacts."""
    log = lg.run_deck(binary, workdir, "in.s1_time", {"N": n}, f"log.time_{n}_np{np_procs}",
                      np_procs=np_procs)
    loops = lg.parse_loop_times(log)
    runs = lg.parse_thermo_runs(log)
    if len(loops) != TIMED_RUNS or len(runs) != TIMED_RUNS:
        raise lg.LiggghtsError(f"expected {TIMED_RUNS} timed runs in log.time_{n}, "
                               f"found {len(loops)} loop lines and {len(runs)} thermo blocks")
    rates = [t.particle_steps_per_s for t in loops]
    cavg = [row["cavg"] for rows in runs for row in rows[1:]]   # end of each run
    return {"procs": np_procs, "runs": [vars(t) | {"particle_steps_per_s": r}
                                        for t, r in zip(loops, rates)],
            "median_particle_steps_per_s": statistics.median(rates),
            "best_particle_steps_per_s": max(rates),
            "contacts_per_particle": statistics.fmean(cavg),
            "ke_end_J": runs[-1][-1].get("KinEng"),
            "dangerous_builds": lg.dangerous_builds(log)}


# --------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------
def _threading_layer() -> str | None:
    """The threading layer Numba chose (None if no parallel kernel ran)."""
    import numba

    try:
        return numba.threading_layer()
    except ValueError:
        return None


def _mega(x: float | None) -> str:
    return "—" if x is None else f"{x / 1e6:.3f}"


def liggghts_reference(case: dict) -> float | None:
    """The LIGGGHTS figure beetdem is divided by: the median particle-steps/s of
    all LIGGGHTS timed runs of this N in this script run (before and, with
    ``--bracket``, after beetdem's)."""
    rates = [r["particle_steps_per_s"] for key in ("liggghts", "liggghts_after")
             for r in (case.get(key) or {}).get("runs", [])]
    return statistics.median(rates) if rates else None


def print_table(cases: list[dict]) -> None:
    """One line per N and code: M element-steps/s, contacts per element, ratio."""
    print()
    print(f"{'N':>6}  {'code':<22} {'Msteps/s':>9} {'contacts':>8}  {'beetdem/LIGGGHTS':>16}  note")
    for case in cases:
        n = case["n"]
        for key, when in (("liggghts", "before"), ("liggghts_after", "after")):
            lgr = case.get(key)
            if lgr and "median_particle_steps_per_s" in lgr:
                runs = ", ".join(_mega(r["particle_steps_per_s"]) for r in lgr["runs"])
                print(f"{n:>6}  {'LIGGGHTS np=%d %s' % (lgr['procs'], when):<22} "
                      f"{_mega(lgr['median_particle_steps_per_s']):>9} "
                      f"{lgr['contacts_per_particle']:>8.3f}  {'':>16}  runs {runs}")
            elif lgr:
                print(f"{n:>6}  {'LIGGGHTS':<22} {'—':>9} {'—':>8}  {'':>16}  {lgr.get('reason')}")
        for threads, res in case["beetdem"].items():
            label = f"beetdem {threads} thread{'s' if threads != '1' else ''}"
            if res.get("status") == "ok":
                ratio = case["ratios"].get(threads)
                runs = ", ".join(_mega(r["element_steps_per_s"]) for r in res["runs"])
                print(f"{n:>6}  {label:<22} {_mega(res['median_element_steps_per_s']):>9} "
                      f"{res['contacts_per_element']:>8.3f}  "
                      f"{('%.3f' % ratio) if ratio else '—':>16}  runs {runs}")
            else:
                print(f"{n:>6}  {label:<22} {'—':>9} {'—':>8}  {'—':>16}  {res['status']}")
                print(f"{'':>8}{res['reason']}")
        same = case.get("bitwise_identical_across_threads")
        if same is not None:
            print(f"{n:>6}  positions after the timed steps bitwise identical on "
                  f"{'/'.join(case['beetdem'])} threads: {'yes' if same else 'NO'}")
        elif case.get("determinism_check"):
            d = case["determinism_check"]
            print(f"{n:>6}  (not all thread counts timed) positions after {d['steps']} steps from the "
                  f"same start bitwise identical on {'/'.join(d['sha256'])} threads: "
                  f"{'yes' if d['identical'] else 'NO'}")
        ok = [r for r in case["beetdem"].values() if r.get("status") == "ok"]
        if ok:
            print(f"{n:>6}  beetdem set-up {ok[0]['setup_s']:.2f} s, first step "
                  f"{ok[0]['first_step_s']:.2f} s (cache load), untimed settle "
                  f"{ok[0]['settle_steps']} steps; load average "
                  f"{case['loadavg_before'][0]:.2f} before, {case['loadavg_after'][0]:.2f} after")
    print()


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default=None,
                   help="comma-separated N (default 2000,10000; --quick: 2000)")
    p.add_argument("--quick", action="store_true", help="N = 2000 only")
    p.add_argument("--seed", type=int, default=12345, help="gen_pack.py seed (default 12345)")
    p.add_argument("--nsettle", type=int, default=None,
                   help="settling steps (default 6000 for N <= 2000, else 10000)")
    p.add_argument("--threads", default="1,2", help="beetdem thread counts (default 1,2)")
    p.add_argument("--liggghts-np", type=int, default=1,
                   help="MPI processes for the LIGGGHTS timing (default 1)")
    p.add_argument("--workdir", default=None,
                   help="scratch directory (default: a new /tmp/beetdem-pile-*)")
    p.add_argument("--reuse-settled", action="store_true",
                   help="reuse settled_N.restart in --workdir if seed and nsettle match")
    p.add_argument("--out", default=None, help="JSON path (default bench/results/pile_<date>.json)")
    p.add_argument("--no-json", action="store_true", help="print only")
    p.add_argument("--budget", type=float, default=240.0,
                   help="skip a beetdem thread count whose probe projects its timed runs beyond "
                        "this many seconds (default 240; the host is shared)")
    p.add_argument("--threading-layer", choices=("default", "tbb", "omp", "workqueue"),
                   default="default", help="NUMBA_THREADING_LAYER for beetdem (default: beetdem's choice, OpenMP first; beetdem/_jit.py)")
    p.add_argument("--no-bracket", dest="bracket", action="store_false",
                   help="time LIGGGHTS only before beetdem (default: before and after)")
    p.add_argument("--no-compile-check", dest="compile_check", action="store_false",
                   help="skip the Numba compile-time check (a fresh process with an empty cache, "
                        "about 30 s of one core)")
    args = p.parse_args(argv)
    try:
        sizes = ([int(s) for s in args.sizes.split(",")] if args.sizes
                 else [2000] if args.quick else list(DEFAULT_SIZES))
        args.threads_list = [int(t) for t in args.threads.split(",")]
    except ValueError as exc:
        p.error(f"--sizes and --threads take comma-separated integers ({exc})")
    bad = [s for s in sizes if s <= 0] + [t for t in args.threads_list if t <= 0]
    if bad or (args.nsettle is not None and args.nsettle <= 0) or args.liggghts_np <= 0:
        p.error(f"sizes, threads, --nsettle and --liggghts-np must be positive (got {bad or args.nsettle})")
    args.sizes_list = sizes
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.threading_layer != "default":   # read when numba is first imported (lazily, below)
        os.environ["NUMBA_THREADING_LAYER"] = args.threading_layer
    started = utc_now()
    binary = lg.find_liggghts()
    workdir = args.workdir or tempfile.mkdtemp(prefix="beetdem-pile-")
    record = {"benchmark": "settled sphere pile (issue 3)", "started_utc": started.isoformat(),
              "machine": machine_info(), "beetdem_commit": git_commit(),
              "workdir": os.path.abspath(workdir), "timed_steps_per_run": TIMED_STEPS_PER_RUN,
              "timed_runs": TIMED_RUNS, "dt_s": bp.DT, "cases": []}
    if binary is None:
        print(lg.SKIP_MESSAGE)
        record["liggghts"] = {"status": "skipped", "reason": lg.SKIP_MESSAGE}
    else:
        problems = lg.verify_inputs()
        if problems:
            print("bench/liggghts inputs differ from the shared originals:\n  " + "\n  ".join(problems))
            return 1
        record["liggghts"] = {"binary": binary, "version": lg.liggghts_version(binary),
                              "debian_package": debian_package_version("liggghts")}
        print(f"{record['liggghts']['version']}  (workdir {workdir})")
        lg.prepare_workdir(workdir)
    for n in args.sizes_list:
        nsettle = args.nsettle or default_nsettle(n)
        case = {"n": n, "seed": args.seed, "nsettle": nsettle}
        if binary is None:
            case["liggghts"] = {"status": "skipped", "reason": lg.SKIP_MESSAGE}
            print(f"N={n}: no LIGGGHTS, so no settled pile; beetdem not timed either")
            case["beetdem"], case["ratios"] = {}, {}
            record["cases"].append(case)
            continue
        print(f"N={n}: settling {nsettle} steps in LIGGGHTS ...", flush=True)
        case["settle"] = settle_liggghts(binary, workdir, n, args.seed, nsettle, args.reuse_settled)
        print(f"N={n}: settled in {case['settle']['settle_wall_s']:.1f} s "
              f"(KE {case['settle']['ke_end_of_settle_J']} J); settled state {case['settle']['settled_txt']}")
        case["loadavg_before"] = list(os.getloadavg())
        print(f"N={n}: timing LIGGGHTS {TIMED_RUNS} x {TIMED_STEPS_PER_RUN} steps "
              f"(load average {case['loadavg_before'][0]:.2f}) ...", flush=True)
        case["liggghts"] = time_liggghts(binary, workdir, n, args.liggghts_np)
        print(f"N={n}: timing beetdem on {args.threads_list} threads ...", flush=True)
        case["beetdem"] = time_beetdem(case["settle"]["settled_txt"], args.threads_list,
                                       budget_s=args.budget)
        case["bitwise_identical_across_threads"] = bitwise_identical(case["beetdem"])
        if case["bitwise_identical_across_threads"] is None and len(args.threads_list) > 1:
            print(f"N={n}: short determinism check ({bp.DETERMINISM_STEPS} steps per thread count) ...",
                  flush=True)
            case["determinism_check"] = bp.determinism_check(
                bp.read_xyzr(case["settle"]["settled_txt"]), args.threads_list)
        if args.bracket:
            print(f"N={n}: timing LIGGGHTS again ...", flush=True)
            case["liggghts_after"] = time_liggghts(binary, workdir, n, args.liggghts_np)
        case["loadavg_after"] = list(os.getloadavg())
        ref = liggghts_reference(case)
        case["liggghts_reference_particle_steps_per_s"] = ref
        case["ratios"] = {t: r["median_element_steps_per_s"] / ref
                          for t, r in case["beetdem"].items() if r.get("status") == "ok"}
        record["cases"].append(case)
    if binary is not None and args.compile_check and record["cases"]:
        print("measuring Numba compile time (fresh process, empty cache) ...", flush=True)
        try:
            record["beetdem_compile"] = bp.measure_compile(record["cases"][0]["settle"]["settled_txt"])
        except Exception as exc:  # reported, not fatal
            record["beetdem_compile"] = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
    record["numba_threading_layer"] = _threading_layer()
    record["finished_utc"] = utc_now().isoformat()
    record["machine_loadavg_at_end"] = list(os.getloadavg())
    print_table(record["cases"])
    print(f"Numba threading layer: {record['numba_threading_layer']}")
    comp = record.get("beetdem_compile", {}).get("empty_cache")
    if comp:
        print(f"beetdem Numba compile (empty cache, one process): {comp['construct_s'] + comp['first_advance_s']:.1f} s "
              f"(set-up kernels {comp['construct_s']:.1f} s, step loop {comp['first_advance_s']:.1f} s); "
              f"with the warm cache {record['beetdem_compile']['warm_cache']['construct_s'] + record['beetdem_compile']['warm_cache']['first_advance_s']:.2f} s")
    if not args.no_json:
        path = args.out or result_path("pile", started)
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
