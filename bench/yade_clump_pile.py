"""Time Yade on a settled pile of clumps given as element spheres (the other side of clump_benchmark.py).

Run under Yade (``-n`` no GUI, ``-x`` exit at the end; ``-j N`` OpenMP threads)::

    yade -n -x bench/yade_clump_pile.py --spheres settled_spheres.txt --out yade.json

``--spheres``: rows ``x y z r`` [m], ``--clump-size`` (14) consecutive rows per
clump (``#`` lines ignored) — the pile as beetdem left it.  Each group becomes a
Yade clump (``appendClumped``, mass and inertia of the union on a grid,
``discretization=30``), resting on a steel ``utils.wall`` at z = 0 (infinite
plane, as beetdem's PlaneWall).  Contact law: ``_yade_law`` (Hertz–Mindlin
with Yade's moment law; its deviations from EDEM are listed in the JSON).
Starts from rest; runs ``--settle`` untimed steps, then ``--runs`` × ``--steps``
timed with ``O.run(n, True)`` (wall time by ``perf_counter``).  Contacts per
element = 2 × (real sphere–sphere interactions) / spheres, wall contacts apart.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0].endswith(".py") else __file__))
sys.path.insert(0, HERE)

SKIP_MESSAGE = "skipped: yade not installed (apt-get install yade)"

try:
    import yade  # noqa: F401  (only inside yade's interpreter)
    IN_YADE = True
except ImportError:
    IN_YADE = False


def read_spheres(path: str, clump_size: int) -> list[tuple[float, float, float, float]]:
    """Rows (x, y, z, r) [m]; refuses a count not divisible by ``clump_size`` or r <= 0."""
    rows = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.strip() and not line.lstrip().startswith("#"):
                x, y, z, r = map(float, line.split()[:4])
                if not r > 0:
                    raise ValueError(f"{path}: radius must be > 0 m, got {r}")
                rows.append((x, y, z, r))
    if not rows or len(rows) % clump_size:
        raise ValueError(f"{path}: {len(rows)} spheres is not a multiple of --clump-size {clump_size}")
    return rows


def count_contacts(O, sphere_ids: set) -> tuple[int, int]:
    """(real sphere–sphere interactions, real sphere–wall interactions)."""
    pairs = walls = 0
    for i in O.interactions:
        if not i.isReal:
            continue
        a, b = i.id1 in sphere_ids, i.id2 in sphere_ids
        if a and b:
            pairs += 1
        elif a or b:
            walls += 1
    return pairs, walls


def main(argv) -> int:
    from yade import O, utils
    import yade.wrapper as w
    from _machine import machine_info, utc_now
    from _yade_law import DEVIATIONS, GRAVITY, interaction_loop, materials, representative_krot, time_step

    p = argparse.ArgumentParser(prog="yade -n -x bench/yade_clump_pile.py")
    p.add_argument("--spheres", required=True)
    p.add_argument("--clump-size", type=int, default=14)
    p.add_argument("--settle", type=int, default=500)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    for name in ("clump_size", "steps", "runs"):
        if getattr(a, name) <= 0:
            p.error(f"--{name.replace('_', '-')} must be positive")
    rows = read_spheres(a.spheres, a.clump_size)
    started = utc_now()
    t0 = time.perf_counter()
    O.reset()
    beet, steel = materials(O, w.FrictMat)
    wall_id = O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=steel))
    clump_ids, sphere_ids = [], set()
    k = a.clump_size
    for c in range(len(rows) // k):
        members = [utils.sphere(r[:3], r[3], material=beet) for r in rows[c * k:(c + 1) * k]]
        cid, mids = O.bodies.appendClumped(members, discretization=30)
        clump_ids.append(cid)
        sphere_ids.update(mids)
    mass = O.bodies[clump_ids[0]].state.mass
    mean_r = sum(r[3] for r in rows[:k]) / k
    krot = representative_krot(0.080, mean_r, load=mass * GRAVITY)
    O.engines = [
        w.ForceResetter(),
        w.InsertionSortCollider([w.Bo1_Sphere_Aabb(), w.Bo1_Wall_Aabb()]),
        interaction_loop(w, beet, steel, krot),
        w.NewtonIntegrator(damping=0.0, gravity=(0, 0, -GRAVITY)),
    ]
    O.dt = time_step()
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    O.run(a.settle, True)
    settle = time.perf_counter() - t0
    n = len(rows)
    runs = []
    for _ in range(a.runs):
        t0, c0 = time.perf_counter(), time.process_time()
        O.run(a.steps, True)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        pairs, walls = count_contacts(O, sphere_ids)
        runs.append({"steps": a.steps, "wall_s": wall, "process_cpu_s": cpu,
                     "sphere_steps_per_s": n * a.steps / wall,
                     "contacts_per_element": 2.0 * pairs / n, "wall_contacts_per_element": walls / n,
                     "loadavg_1min_after": os.getloadavg()[0]})
    rates = sorted(r["sphere_steps_per_s"] for r in runs)
    record = {"code": "yade", "yade_version": str(yade.config.version), "omp_threads": O.numThreads,
              "started_utc": started.isoformat(), "machine": machine_info(),
              "clumps": len(clump_ids), "spheres": n, "clump_mass_kg": mass, "dt_s": O.dt,
              "krot_N_m_per_rad": krot, "build_s": build, "settle_steps": a.settle,
              "settle_wall_s": settle, "runs": runs,
              "median_sphere_steps_per_s": rates[len(rates) // 2],
              "contacts_per_element": runs[-1]["contacts_per_element"],
              "wall_contacts_per_element": runs[-1]["wall_contacts_per_element"],
              "wall_body_id": wall_id, "deviations_from_edem": DEVIATIONS}
    with open(a.out, "w", encoding="utf-8") as fh:
        json.dump(record, fh, indent=1)
    print(f"Yade {record['yade_version']} ({O.numThreads} thread(s)): {len(clump_ids)} clumps, {n} spheres; "
          f"median {record['median_sphere_steps_per_s'] / 1e6:.3f} M sphere-steps/s over {a.runs} x {a.steps} "
          f"steps; {record['contacts_per_element']:.3f} contacts per sphere; wrote {a.out}")
    return 0


if __name__ == "__main__" or IN_YADE:
    if IN_YADE:  # yade's execfile swallows exceptions: report and exit non-zero ourselves
        try:
            code = main(sys.argv[1:])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
        except Exception:
            import traceback
            traceback.print_exc()
            code = 1
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    print("run me under yade: yade -n -x bench/yade_clump_pile.py --spheres FILE --out FILE")
    sys.exit(2)
