"""Cylinder-lifting angle-of-repose scene in Yade: the comparison side of issue 6's benchmark.

Run headless with the Debian package's binary (``-n`` no GUI, ``-x`` exit when
the script ends; script options follow the script name)::

    yade -n -x bench/yade_repose.py --trial          # 30 clumps, a few thousand steps
    yade -n -x bench/yade_repose.py --full           # 300 clumps, to rest (~10 min, one core)
    python3 bench/yade_repose.py --trial             # same: re-launches itself under yade

Scene: an open Q235-steel cylinder (facets, ``geom.facetCylinder``, side only)
standing on a steel base (``utils.wall``, infinite plane z = 0), filled with
clumps of the 14-sphere beet template (``--clump CSV`` or $BEETDEM_CLUMP_CSV,
else reference/geometry/beet_clump14.csv if committed, else the stand-in of
bench/_clump_template.py) by seeded random non-overlapping placement
(bench/_clump_fill.py), settled, then the cylinder is lifted at 0.05 m/s until
its lower edge clears the bed, and the pile settles until the mean kinetic
energy per clump falls below ``--ke-per-clump``.

Contact law: Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin
(Hertz normal, Mindlin no-slip tangential, Coulomb), damping from the
restitution coefficient (Yade: Thornton et al. 2013, Eq. B6, normal force
clipped at zero), rolling resistance ``includeMoment=True``: an elastic–plastic
rolling spring (stiffness ``krot``, moment capped at eta·R̄·|Fn|, R̄ the mean
of the two radii) — type C-like, not EDEM's type A; Yade has no constant-torque
rolling law for Hertz–Mindlin.  What cannot be matched is listed in
``DEVIATIONS`` and in bench/README.md.  Cundall damping is off (NewtonIntegrator
damping = 0).  Time step: 20 % of the Rayleigh time of the 20 mm sphere.

Prints and writes (``--out-dir``, default a new /tmp/beetdem-yade-repose-*):
``result.json`` (wall times of filling and of the lift run, sphere-steps per
second, Yade version, machine), ``fill_spheres.txt``, ``settled_spheres.txt``
and ``final_spheres.txt`` (``x y z r`` in metres, one element sphere a line,
14 consecutive lines per clump), ``fill_clumps.txt`` (initial pose of each clump:
cx cy cz qw qx qy qz) and ``template.csv`` (the template used, metres), so
another code can start from the same placement; ``--full`` also writes
bench/results/yade_repose_<date>.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0].endswith(".py") else __file__))
sys.path.insert(0, HERE)

SKIP_MESSAGE = "skipped: yade not installed (apt-get install yade)"

try:
    import yade  # noqa: F401  (only inside yade's interpreter)
    IN_YADE = True
except ImportError:
    IN_YADE = False
if IN_YADE:  # an ImportError below is a real error, not "run me under yade"
    from yade import O, Quaternion, Vector3, geom, utils  # noqa: F401
    from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb,  # noqa: F401
                              Bo1_Facet_Aabb, Bo1_Wall_Aabb, InteractionLoop,
                              Ig2_Sphere_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom, Ip2_FrictMat_FrictMat_MindlinPhys,
                              Law2_ScGeom_MindlinPhys_Mindlin, TranslationEngine,
                              NewtonIntegrator, FrictMat, MatchMaker)

from _yade_law import (BEET, BEET_BEET, BEET_STEEL, DEVIATIONS, GRAVITY,  # noqa: E402,F401
                       R_MIN_FOR_DT, STEEL, interaction_loop, materials, rayleigh_time,
                       representative_krot)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="yade -n -x bench/yade_repose.py",
                                description="Yade cylinder-lifting repose benchmark")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--trial", action="store_true",
                      help="short check: 30 clumps, 0.6 m x 0.8 m cylinder, at most 1500 steps per phase (default)")
    mode.add_argument("--full", action="store_true",
                      help="300 clumps, 1.0 m cylinder, run to rest; records bench/results/yade_repose_<date>.json")
    p.add_argument("--clumps", type=int, help="number of clumps (trial 30, full 300)")
    p.add_argument("--clump", help="clump template CSV (x,y,z,r metres, body frame)")
    p.add_argument("--cyl-diameter", type=float, help="inner diameter [m] (trial 0.6, full 1.0)")
    p.add_argument("--cyl-height", type=float,
                   help="height [m] (trial 0.8, full 1.2); raised to the fill column's top if lower")
    p.add_argument("--lift-speed", type=float, default=0.05, help="[m/s] (default 0.05)")
    p.add_argument("--lift-clearance", type=float, default=0.02,
                   help="the lift stops when the lower edge is this far above the settled bed's top [m] "
                        "(default 0.02; beetdem's repose test uses 0.05 above the current top)")
    p.add_argument("--ke-per-clump", type=float, default=1e-4,
                   help="rest threshold: mean kinetic energy per clump [J] (default 1e-4)")
    p.add_argument("--max-steps", type=int,
                   help="cap per phase: fill-settle, lift, final settle (trial 1500, full 400000)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--out-dir", help="output folder (default a new /tmp/beetdem-yade-repose-*)")
    args = p.parse_args(argv)
    full = args.full
    args.clumps = args.clumps or (300 if full else 30)
    args.cyl_diameter = args.cyl_diameter or (1.0 if full else 0.6)
    args.cyl_height = args.cyl_height or (1.2 if full else 0.8)
    args.max_steps = args.max_steps or (400_000 if full else 1500)
    for name in ("clumps", "cyl_diameter", "cyl_height", "lift_speed", "lift_clearance", "ke_per_clump",
                 "max_steps"):
        if not getattr(args, name) > 0:
            p.error(f"--{name.replace('_', '-')} must be positive, got {getattr(args, name)}")
    args.mode = "full" if full else "trial"
    return args


def build_scene(args, template, fill, krot):
    """Materials, base, cylinder, clumps and engines; returns (cylinder ids, clump ids)."""
    O.reset()
    import yade.wrapper as w
    beet, steel = materials(O, FrictMat)
    O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=steel))
    radius = args.cyl_diameter / 2
    height = max(args.cyl_height, fill.top + 0.05)
    facets = geom.facetCylinder(center=(0, 0, height / 2), radius=radius, height=height,
                                orientation=Quaternion.Identity, segmentsNumber=48,  # axis z (checked below)
                                wallMask=4, material=steel)
    cyl_ids = O.bodies.append(facets)
    k = len(template)
    clump_ids = []
    for i in range(len(fill.centres)):
        members = [utils.sphere(tuple(s[:3]), s[3], material=beet) for s in fill.spheres[i * k:(i + 1) * k]]
        cid, _ = O.bodies.appendClumped(members, discretization=30)  # union mass on a grid: within ~0.2 % of union_volume()
        clump_ids.append(cid)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()]),
        interaction_loop(w, beet, steel, krot),
        TranslationEngine(ids=list(cyl_ids), translationAxis=(0, 0, 1), velocity=0.0,
                          dead=True, label="lift"),
        NewtonIntegrator(damping=0.0, gravity=(0, 0, -GRAVITY), label="newton"),
    ]
    check_cylinder(list(cyl_ids), radius, height)
    O.dt = 0.2 * rayleigh_time(R_MIN_FOR_DT, BEET["rho"], BEET["G"], BEET["nu"])
    return list(cyl_ids), clump_ids, height


def cylinder_z_range(cyl_ids):
    """Lowest and highest vertex z of the cylinder's facets [m] (world frame)."""
    zs = [(b.state.pos + b.state.ori * v)[2] for b in (O.bodies[i] for i in cyl_ids) for v in b.shape.vertices]
    return min(zs), max(zs)


def check_cylinder(cyl_ids, radius, height):
    """Refuse a cylinder whose facets are not where intended (axis z, base z = 0)."""
    lo, hi = cylinder_z_range(cyl_ids)
    world = [b.state.pos + b.state.ori * v for b in (O.bodies[i] for i in cyl_ids) for v in b.shape.vertices]
    rad = [math.hypot(w[0], w[1]) for w in world]
    if abs(lo) > 1e-9 or abs(hi - height) > 1e-9 or max(abs(r - radius) for r in rad) > 1e-6:
        raise RuntimeError(f"cylinder facets misplaced: z in [{lo}, {hi}], radii {min(rad)}..{max(rad)}")


def clump_kinetic_energy(clump_ids) -> float:
    """Σ ½ m v² + ½ ωᵀ I ω over clumps [J] (I principal in the body frame, ω rotated into it)."""
    total = 0.0
    for cid in clump_ids:
        st = O.bodies[cid].state
        w = st.ori.conjugate() * st.angVel
        total += 0.5 * st.mass * st.vel.squaredNorm() + 0.5 * sum(
            st.inertia[j] * w[j] ** 2 for j in range(3))
    return total


def run_phase(clump_ids, n_spheres, max_steps, done, chunk=250):
    """Run in chunks until ``done()`` or ``max_steps``; returns the phase record."""
    it0, t0, c0 = O.iter, time.perf_counter(), time.process_time()
    reached = False
    while O.iter - it0 < max_steps:
        O.run(min(chunk, max_steps - (O.iter - it0)), True)
        if done():
            reached = True
            break
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    steps = O.iter - it0
    return {"steps": steps, "sim_time_s": steps * O.dt, "wall_s": wall, "process_cpu_s": cpu,
            "sphere_steps_per_s": n_spheres * steps / wall if wall > 0 else None,
            "stop_rule_met": reached, "ke_end_J": clump_kinetic_energy(clump_ids)}


def sphere_rows(clump_ids):
    """Current element spheres: rows (x, y, z, r) [m], clump by clump."""
    rows = []
    for cid in clump_ids:
        for mid in O.bodies[cid].shape.members.keys():
            b = O.bodies[mid]
            rows.append((b.state.pos[0], b.state.pos[1], b.state.pos[2], b.shape.radius))
    return rows


def write_rows(path, rows):
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# x y z r [m], one element sphere a line, 14 consecutive lines per clump\n")
        for r in rows:
            fh.write("%.9f %.9f %.9f %.9f\n" % tuple(r))


def write_fill_poses(path, fill):
    """Initial clump poses: template origin (x, y, z) [m] and quaternion (w, x, y, z), body -> world."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# cx cy cz [m] qw qx qy qz: element i of clump j at c_j + R(q_j) @ template_i\n")
        for c, q in zip(fill.centres, fill.quats):
            fh.write("%.9f %.9f %.9f %.12f %.12f %.12f %.12f\n" % (*c, *q))


def main(argv):
    import _clump_fill as cf
    import _clump_template as ct
    from _machine import debian_package_version, git_commit, machine_info, result_path, utc_now

    args = parse_args(argv)
    out_dir = args.out_dir or tempfile.mkdtemp(prefix="beetdem-yade-repose-")
    os.makedirs(out_dir, exist_ok=True)
    template, source = ct.load_template(args.clump)
    started = utc_now()
    krot = representative_krot(BEET_BEET["mu_r"], float(template[:, 3].mean()),
                               load=ct.union_volume(template) * BEET["rho"] * GRAVITY)
    t_fill0 = time.perf_counter()
    fill = cf.fill_cylinder(template, args.clumps, args.cyl_diameter / 2, seed=args.seed)
    place_wall = time.perf_counter() - t_fill0
    cyl_ids, clump_ids, cyl_height = build_scene(args, template, fill, krot)
    build_wall = time.perf_counter() - t_fill0 - place_wall
    n_spheres = len(fill.spheres)
    write_rows(os.path.join(out_dir, "fill_spheres.txt"), fill.spheres)
    write_fill_poses(os.path.join(out_dir, "fill_clumps.txt"), fill)
    with open(os.path.join(out_dir, "template.csv"), "w", encoding="utf-8") as fh:
        fh.write("x,y,z,r\n" + "".join("%.9f,%.9f,%.9f,%.9f\n" % tuple(row) for row in template))
    threshold = args.ke_per_clump * len(clump_ids)
    t_fall = math.sqrt(2 * fill.top / GRAVITY) + 0.5   # nothing is at rest before everything has landed
    print(f"Yade {yade.config.version}: {len(clump_ids)} clumps ({n_spheres} spheres, template: {source}), "
          f"cylinder {args.cyl_diameter} m x {cyl_height:.3f} m, dt = {O.dt:.6g} s, krot = {krot:.4g} N m/rad",
          flush=True)
    settle = run_phase(clump_ids, n_spheres, args.max_steps,
                       lambda: O.time > t_fall and clump_kinetic_energy(clump_ids) < threshold)
    rows = sphere_rows(clump_ids)
    write_rows(os.path.join(out_dir, "settled_spheres.txt"), rows)
    bed_top = max(r[2] + r[3] for r in rows)
    print(f"fill: placement {place_wall:.1f} s, build {build_wall:.1f} s, settle {settle['steps']} steps "
          f"in {settle['wall_s']:.1f} s (rest reached: {settle['stop_rule_met']}); bed top {bed_top:.3f} m",
          flush=True)
    O.engines[3].velocity, O.engines[3].dead = args.lift_speed, False
    p0 = O.bodies[cyl_ids[0]].state.pos[2]
    edge = lambda: cylinder_z_range(cyl_ids)[0]  # noqa: E731  lower edge of the cylinder [m]
    z0, lift_to = edge(), bed_top + args.lift_clearance
    lift = run_phase(clump_ids, n_spheres, args.max_steps, lambda: edge() > lift_to)
    lift["cylinder_rise_m"] = O.bodies[cyl_ids[0]].state.pos[2] - p0
    O.engines[3].dead = True
    for i in cyl_ids:
        O.bodies[i].state.vel = Vector3(0, 0, 0)
    final = run_phase(clump_ids, n_spheres, args.max_steps,
                      lambda: clump_kinetic_energy(clump_ids) < threshold)
    rows = sphere_rows(clump_ids)
    write_rows(os.path.join(out_dir, "final_spheres.txt"), rows)
    lift_run_wall = lift["wall_s"] + final["wall_s"]
    lift_run_steps = lift["steps"] + final["steps"]
    record = {
        "benchmark": "Yade cylinder-lifting repose scene (issue 6)", "mode": args.mode,
        "started_utc": started.isoformat(), "finished_utc": utc_now().isoformat(),
        "machine": machine_info(), "beetdem_commit": git_commit(),
        "yade_version": str(yade.config.version), "yade_debian_package": debian_package_version("yade"),
        "omp_threads": O.numThreads, "clumps": len(clump_ids), "spheres": n_spheres,
        "clump_mass_kg": O.bodies[clump_ids[0]].state.mass,
        "clump_principal_inertia_kg_m2": list(O.bodies[clump_ids[0]].state.inertia),
        "template": {"source": source, **ct.summary(template)},
        "cylinder": {"inner_diameter_m": args.cyl_diameter, "height_m": cyl_height,
                     "lower_edge_start_m": z0, "lift_speed_m_s": args.lift_speed, "lifted_to_m": lift_to},
        "dt_s": O.dt, "krot_N_m_per_rad": krot, "ke_threshold_J": threshold, "seed": args.seed,
        "max_steps_per_phase": args.max_steps, "deviations_from_edem": DEVIATIONS,
        "fill": {"placement_wall_s": place_wall, "build_wall_s": build_wall,
                 "placement_attempts": fill.attempts, "fill_top_m": fill.top, "settle": settle,
                 "wall_s": place_wall + build_wall + settle["wall_s"], "bed_top_m": bed_top},
        "lift": lift, "final_settle": final,
        "lift_run": {"steps": lift_run_steps, "wall_s": lift_run_wall,
                     "sphere_steps_per_s": n_spheres * lift_run_steps / lift_run_wall},
        "files": {**{k: os.path.join(out_dir, k + "_spheres.txt") for k in ("fill", "settled", "final")},
                  "fill_clumps": os.path.join(out_dir, "fill_clumps.txt"),
                  "template": os.path.join(out_dir, "template.csv")},
    }
    paths = [os.path.join(out_dir, "result.json")]
    if args.full:
        paths.append(result_path("yade_repose", started))
    for path in paths:
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(record, fh, indent=1)
    print(f"fill {record['fill']['wall_s']:.1f} s wall; lift run {lift_run_steps} steps in {lift_run_wall:.1f} s "
          f"({record['lift_run']['sphere_steps_per_s'] / 1e6:.3f} M sphere-steps/s; lift rule met: "
          f"{lift['stop_rule_met']}, rest reached: {final['stop_rule_met']})")
    print("wrote " + ", ".join(paths) + f"; sphere files in {out_dir}")
    if not (settle["stop_rule_met"] and lift["stop_rule_met"] and final["stop_rule_met"]):
        print(f"note: a phase stopped at --max-steps {args.max_steps} before its stop rule "
              "(expected for --trial)")
    return 0


if __name__ == "__main__" or IN_YADE:
    if IN_YADE:  # yade's execfile swallows exceptions: report and exit non-zero ourselves
        try:
            code = main(sys.argv[1:])
        except SystemExit as exc:  # argparse --help / usage errors
            code = exc.code if isinstance(exc.code, int) else 2
        except Exception:
            import traceback
            traceback.print_exc()
            code = 1
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    yade_bin = shutil.which("yade")
    if yade_bin is None:
        print(SKIP_MESSAGE)
        sys.exit(0)
    sys.exit(subprocess.call([yade_bin, "-n", "-x", os.path.abspath(__file__)] + sys.argv[1:]))
