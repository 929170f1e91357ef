"""One clump scene stepped on 1 and 2 threads under each Numba threading layer, in one run.

    python3 bench/threading_layers.py                 # quick repose scene, layers omp, tbb, workqueue
    python3 bench/threading_layers.py --layers omp,tbb --chunks 12 --json

The scene is the quick cylinder-lifting scene (200 fourteen-sphere clumps, 2,800 elements,
``beetdem.experiments.repose``) from its fill: after ``--warm`` steps, ``--chunks`` chunks of
``--steps`` steps are timed one after the other, so that a layer whose cost per step grows
during a run shows it.  Every (layer, threads) case runs in its own interpreter, because
Numba fixes its layer at the first parallel launch; ``threads=1`` is the kernels' serial
twins (what the experiments run), which use no layer.  The final state's sha256 is printed
per case: the layer must change no result.  Also reported per case: the CPU seconds the
process's threads other than the main one used while the main thread slept for 2 s after the
run (a worker that keeps spinning when idle).  Nothing here gates CI.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASE = r"""
import hashlib, json, os, sys, time, threading
import numba, numpy as np
from beetdem.engine.simulation import Simulation
from beetdem.experiments import repose
threads, warm, chunks, steps = (int(v) for v in sys.argv[1:5])
params = repose.repose_params("quick")
scene, cyl, _ = repose.build_scene(params)
sim = Simulation(scene, dt_fraction=params.dt_fraction, threads=threads)
sim.advance(warm)
per_step = []
for _ in range(chunks):
    t0 = time.perf_counter()
    sim.advance(steps)
    per_step.append((time.perf_counter() - t0) / steps * 1e6)
def others_cpu():
    me = threading.get_native_id()
    tot = 0
    for t in os.listdir(f"/proc/{os.getpid()}/task"):
        if int(t) != me:
            f = open(f"/proc/{os.getpid()}/task/{t}/stat").read().rsplit(")", 1)[1].split()
            tot += int(f[11]) + int(f[12])
    return tot / os.sysconf("SC_CLK_TCK")
c0 = others_cpu(); time.sleep(2.0); idle = others_cpu() - c0
h = hashlib.sha256()
for a in (sim.pos, sim.quat, sim.vel, sim.angmom):
    h.update(np.ascontiguousarray(a).tobytes())
layer = numba.threading_layer() if threads > 1 else "none (serial twins)"
print(json.dumps(dict(layer=layer, threads=threads, us_per_step=per_step,
                      idle_cpu_s_of_other_threads=idle, sha256=h.hexdigest())))
"""


def run_case(layer: str, threads: int, warm: int, chunks: int, steps: int) -> dict:
    env = dict(os.environ, NUMBA_THREADING_LAYER=layer, NUMBA_NUM_THREADS="2",
               PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", CASE, str(threads), str(warm), str(chunks),
                          str(steps)], env=env, cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        return dict(layer=layer, threads=threads, error=out.stderr.strip().splitlines()[-1])
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layers", default="omp,tbb,workqueue")
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--chunks", type=int, default=8)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--json", action="store_true", help="write bench/results/threading_layers_<utc>.json")
    a = ap.parse_args(argv)
    if min(a.warm, a.chunks, a.steps) < 1:
        ap.error("--warm, --chunks and --steps must be >= 1")
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    cases = [run_case("workqueue", 1, a.warm, a.chunks, a.steps)]
    cases += [run_case(layer, 2, a.warm, a.chunks, a.steps) for layer in a.layers.split(",")]
    for c in cases:
        if "error" in c:
            print(f"{c['layer']:>20} {c['threads']} thread(s): not run ({c['error']})")
            continue
        us = c["us_per_step"]
        print(f"{c['layer']:>20} {c['threads']} thread(s): µs/step first {us[0]:.0f}, last {us[-1]:.0f}, "
              f"median {sorted(us)[len(us) // 2]:.0f}; other threads' CPU while idle "
              f"{c['idle_cpu_s_of_other_threads']:.2f} s of 2 s; sha256 {c['sha256'][:12]}")
    hashes = {c["sha256"] for c in cases if "sha256" in c}
    print("final state the same in every case:", "yes" if len(hashes) == 1 else "NO")
    if a.json:
        out = ROOT / "bench" / "results" / f"threading_layers_{started.replace(':', '')}.json"
        out.write_text(json.dumps(dict(benchmark="threading_layers", started_utc=started,
                                       finished_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                                       loadavg=os.getloadavg(), settings=vars(a), cases=cases), indent=1))
        print(f"wrote {out.relative_to(ROOT)}")
    return 0 if len(hashes) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
