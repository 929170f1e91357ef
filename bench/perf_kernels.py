#!/usr/bin/env python3
"""Where the fused time step spends its CPU time, kernel by kernel, from ``perf`` samples.

``profile_step.py`` times the kernels called one by one from Python; this script samples
the real fused loop (``Simulation.advance``) instead, so it also sees what the split loop
hides — e.g. a helper that LLVM did not inline and that is called per body (session 8
found ``_rolling_impulse_body`` at 6 % of the pile's step this way).

How: the script re-executes itself with an empty ``NUMBA_CACHE_DIR`` (Numba keeps the
LLVM modules, and so the symbol names, only of code it compiled in this process: about
30 s), builds the scene, advances ``--settle`` steps, writes ``/tmp/perf-<pid>.map``
(the addresses of every jitted function of ``advance`` and its callees, which ``perf``
reads for JIT code), then runs ``perf record -F <freq> -p <pid>`` around
``advance(--steps)`` alone and prints the share of samples per function, the parallel
loop bodies named after the kernel that owns them.  CPU-clock sampling only (no
hardware counters are needed).  Exits 0 with "skipped" when ``perf`` is missing.

Usage::

    python3 bench/perf_kernels.py /tmp/pile/settled_10000.txt --steps 3000
    python3 bench/perf_kernels.py --repose quick --steps 2000
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _machine import rerun_with_fresh_cache  # noqa: E402
KERNELS = ("pair_forces", "wall_forces", "reduce_forces", "kick_drift", "kick",
           "element_positions", "build_pairs", "build_wall_candidates", "update_wall_pose")


def _function_names(dispatcher) -> set[str]:
    """Names of the functions defined in the code libraries of a compiled kernel."""
    names = set()
    for cres in dispatcher.overloads.values():
        for f in cres.library._final_module.functions:
            if not f.is_declaration:
                names.add(f.name)
    return names


def _owners(kernels) -> dict[str, str]:
    """Mangled function name → the kernel whose own library defines it (first owner wins,
    in the order of ``kernels``: a parallel loop body belongs to the kernel it is in)."""
    owner = {}
    for label, disp in kernels:
        for name in _function_names(disp):
            owner.setdefault(name, label)
    return owner


def short_name(mangled: str) -> str:
    """The function's own name from Numba's mangled symbol (``_ZN<len><part>...B...``)."""
    if not mangled.startswith("_ZN"):
        return mangled
    i, parts = 3, []
    while i < len(mangled) and mangled[i].isdigit():
        j = i
        while mangled[j].isdigit():
            j += 1
        n = int(mangled[i:j])
        parts.append(mangled[j:j + n])
        i = j + n
    return parts[-1] if parts else mangled


def write_perf_map(advance_dispatcher, kernels) -> tuple[str, dict[str, str]]:
    """Write /tmp/perf-<pid>.map for the code ``advance`` runs; returns (path, labels)."""
    owner = _owners(kernels)
    addrs = []
    for cres in advance_dispatcher.overloads.values():
        lib = cres.library
        for f in lib._final_module.functions:
            if f.is_declaration:
                continue
            a = lib.get_pointer_to_function(f.name)
            if a:
                addrs.append((a, f.name))
    addrs.sort()
    labels = {}
    path = f"/tmp/perf-{os.getpid()}.map"
    with open(path, "w") as fh:
        for k, (a, name) in enumerate(addrs):
            size = (addrs[k + 1][0] - a) if k + 1 < len(addrs) else 0x10000
            label = owner.get(name)
            fn = "loop" if "parfor_gufunc" in name else short_name(name)
            short = fn if label is None else f"{label}:{fn}"
            if "cpython" in name or name.startswith("cfunc"):
                short = "wrapper:" + name[:40]
            labels[name] = short
            fh.write(f"{a:x} {size:x} {short}\n")
    return path, labels


def _build(args):
    sys.path.insert(0, HERE)
    from beetdem.engine.simulation import Simulation
    if args.repose:
        import profile_step
        return profile_step.repose_mid_lift(args.repose, args.lift_seconds)
    import _beetdem_pile as bp
    sim = Simulation(bp.pile_scene(bp.read_xyzr(args.pile)), dt=bp.DT, skin=bp.SKIN,
                     threads=args.threads)
    sim.advance(args.settle)
    return sim


def run(args) -> int:
    import numba

    from beetdem._jit import serial
    from beetdem.engine import contacts, integrate, neighbours, wall_candidates, wall_kernels

    sim = _build(args)
    twins = sim._k.advance.py_func.__qualname__.endswith("_serial")   # small one-thread scenes
    pick = serial if twins else (lambda k: k)
    modules = (contacts, integrate, neighbours, wall_candidates, wall_kernels)
    kernels = []
    for name in KERNELS:
        for m in modules:
            if hasattr(m, name):
                kernels.append((name, pick(getattr(m, name))))
                break
    path, _ = write_perf_map(sim._k.advance, kernels)
    data = os.path.join(args.workdir, "perf.data")
    perf = subprocess.Popen(["perf", "record", "-F", str(args.freq), "-o", data, "-p",
                             str(os.getpid())], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)   # let perf attach
    r0 = sim.rebuilds
    t0 = time.perf_counter()
    sim.advance(args.steps)
    wall = time.perf_counter() - t0
    perf.send_signal(signal.SIGINT)
    perf.wait()
    report = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "symbol",
                             "--stdio"], capture_output=True, text=True).stdout
    rows = []
    for line in report.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0].endswith("%") and parts[1] == "[.]":
            rows.append((float(parts[0][:-1]), " ".join(x for x in parts[2:] if x != "-")))
    print(f"{len(sim.elem_radius)} elements, {numba.get_num_threads()} thread(s), {args.steps} steps "
          f"in {wall:.2f} s ({1e6 * wall / args.steps:.0f} µs/step, {sim.rebuilds - r0} rebuilds); "
          f"perf samples at {args.freq} Hz; load {list(os.getloadavg())}")
    shown = 0.0
    for pct, sym in rows[:args.top]:
        print(f"  {pct:6.2f} %  {sym[:100]}")
        shown += pct
    print(f"  ({shown:.1f} % of the samples shown; the rest: Python, perf's own start-up, "
          "others below the list)")
    os.remove(path)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pile", nargs="?", help="x y z r file (settled_N.txt of pile_benchmark.py)")
    p.add_argument("--repose", choices=("quick", "full"),
                   help="sample a cylinder-lifting scene of this fidelity mid-lift instead")
    p.add_argument("--lift-seconds", type=float, default=3.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--settle", type=int, default=1000, help="untimed steps first (compile included)")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--freq", type=int, default=4000, help="perf sampling frequency [Hz]")
    p.add_argument("--top", type=int, default=15)
    p.add_argument("--workdir", default=None, help="where perf.data goes (default a temp dir)")
    a = p.parse_args(argv)
    if not a.pile and not a.repose:
        p.error("give a pile file or --repose")
    if shutil.which("perf") is None:
        print("skipped: perf not installed (apt-get install linux-perf)")
        return 0
    if os.environ.get("_BEETDEM_PERF_CHILD") != "1":
        return rerun_with_fresh_cache(__file__, argv if argv is not None else sys.argv[1:],
                                      "_BEETDEM_PERF_CHILD", a.workdir, "beetdem-perf",
                                      {"NUMBA_NUM_THREADS": str(a.threads)})
    return run(a)


if __name__ == "__main__":
    sys.exit(main())
