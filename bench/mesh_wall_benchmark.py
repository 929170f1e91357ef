"""Cost of a mesh-wall contact against a plane-wall contact: the tilting-plate scene.

    python3 bench/mesh_wall_benchmark.py [--steps 4000] [--repeats 5] [--json OUT]

The bonded pair of the sliding test (28 elements, :mod:`beetdem.experiments.slide`) is settled
on the horizontal plate, then the same settled state is stepped ``--steps`` steps on one
thread in four scenes:

* ``tilting mesh`` — the paper's test: the two-triangle plate turning at 1°/s (``build_tilt_scene``);
* ``static mesh``  — the same plate, not moving;
* ``plane``        — the plate replaced by an infinite :class:`~beetdem.engine.walls.PlaneWall`
  through the same surface (same contacts while nothing reaches the plate's edge);
* ``roll``         — the incline-rolling scene's settle phase for comparison (a four-triangle
  mesh, one 14-element root).

Each case prints the best and the median of ``--repeats`` timings in µs per step (a fresh
simulation from the same state each time, compiled before the first timing) and a hash of the
final state (positions, orientations, velocities, angular momenta): a kernel change that
claims to be result-neutral must leave every hash as it was.  Ratios between cases are
measured in one run; absolute figures depend on the host's load.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from beetdem.engine.simulation import Simulation  # noqa: E402
from beetdem.engine.walls import PlaneWall  # noqa: E402
from beetdem.experiments import roll, slide  # noqa: E402
from beetdem.experiments.common import kinetic_energy_below  # noqa: E402


def state_hash(sim) -> str:
    h = hashlib.sha256()
    for a in (sim.pos, sim.quat, sim.vel, sim.angmom):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:12]


def settled_pair(p: slide.SlideParams):
    sim = Simulation(slide.build_scene(p), dt_fraction=p.dt_fraction, threads=1)
    sim.run(p.settle_max_duration, stop=kinetic_energy_below(p.settle_energy, 5))
    return sim.dt, sim.pos[0].copy(), sim.quat[0].copy(), sim.vel[0].copy(), sim.omega[0].copy()


def scenes(p: slide.SlideParams, state):
    dt, pos, quat, vel, angvel = state
    tilting = lambda: slide.build_tilt_scene(p, pos, quat, vel, angvel)  # noqa: E731

    def static():
        s = slide.build_tilt_scene(p, pos, quat, vel, angvel)
        s.walls[0] = slide._plate(p, slide.Motion())
        return s

    def plane():
        s = slide.build_tilt_scene(p, pos, quat, vel, angvel)
        s.walls[0] = PlaneWall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
        return s

    def rolling():
        return roll.build_scene(roll.RollParams())

    return {"tilting mesh": (tilting, dt), "static mesh": (static, dt), "plane": (plane, dt),
            "roll": (rolling, None)}


def time_case(make, dt, steps: int, repeats: int):
    times, hashes = [], set()
    for k in range(repeats + 1):
        sim = Simulation(make(), dt=dt, threads=1)
        t0 = time.perf_counter()
        sim.advance(steps)
        elapsed = time.perf_counter() - t0
        hashes.add(state_hash(sim))
        if k > 0:  # the first run compiles
            times.append(elapsed / steps * 1e6)
    if len(hashes) != 1:
        raise SystemExit(f"the same case gave different states: {sorted(hashes)}")
    return min(times), statistics.median(times), hashes.pop()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the figures to this JSON file")
    args = ap.parse_args(argv)
    if args.steps < 1 or args.repeats < 1:
        ap.error("--steps and --repeats must be >= 1")
    p = slide.SlideParams()
    results = {}
    for name, (make, dt) in scenes(p, settled_pair(p)).items():
        best, median, digest = time_case(make, dt, args.steps, args.repeats)
        results[name] = {"best_us_per_step": best, "median_us_per_step": median, "state_hash": digest}
        print(f"{name:13s} best {best:6.2f} µs/step  median {median:6.2f}  state {digest}", flush=True)
    ratio = results["tilting mesh"]["best_us_per_step"] / results["plane"]["best_us_per_step"]
    print(f"tilting mesh / plane (best): {ratio:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"steps": args.steps, "repeats": args.repeats,
                                               "cases": results}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
