#!/usr/bin/env python3
"""Bitwise-neutrality check of engine changes: sha256 of the final state of three small scenes.

Not a test: run it on the unmodified engine, record the printed hashes, and run it
again after an engine change that is meant to leave every result unchanged (same
floating-point operations in the same order).  One thread, fixed seeds.

* ``clumps-cylinder``: 30 copies of ``representative_beet_template()`` placed by
  ``_clump_fill.fill_cylinder`` (seed 7) in the analytic steel ``CylinderWall`` of
  ``beetdem.experiments.repose`` (radius 0.3 m) on a steel plane, Table 1's
  interactions (type A rolling), settled ``--steps`` steps, then the cylinder
  lifted at 0.05 m/s for ``--steps`` more steps;
* ``clumps-mesh-epsd``: the same fill in the 12-sided *mesh* cylinder
  (``cylinder_wall("mesh", ...)``) with the beet–beet rolling model switched to
  ``epsd`` (type C), lifted the same way;
* ``tilting-plate``: 8 clumps dropped on the two-triangle steel plate of
  ``beetdem.experiments.slide`` (``walls.rectangle``, 0.6 m) turning about a
  horizontal axis through its edge at 0.1 rad/s.

Printed per scene: sha256 over pos, quat, vel, angmom (float64 bytes), the step
count and the contact count.  Usage::

    PYTHONPATH=. python3 bench/bitwise_check.py [--steps 1500] [--threads 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _clump_fill import fill_cylinder  # noqa: E402

from beetdem.engine.scene import Scene  # noqa: E402
from beetdem.engine.simulation import Simulation  # noqa: E402
from beetdem.engine.walls import Motion, PlaneWall, rectangle  # noqa: E402
from beetdem.experiments.repose import (cylinder_wall, start_wall_motion_now,  # noqa: E402
                                        stop_wall_motion_now)
from beetdem.geometry import representative_beet_template  # noqa: E402
from beetdem.materials import BEET_BEET, BEET_STEEL  # noqa: E402

LIFT_SPEED = 0.05   # [m/s]
RADIUS = 0.3        # [m] cylinder inner radius


def state_digest(sim: Simulation) -> str:
    """sha256 of positions, quaternions, velocities and angular momenta."""
    h = hashlib.sha256()
    for arr in (sim.pos, sim.quat, sim.vel, sim.angmom):
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _template_xyzr(template) -> np.ndarray:
    return np.column_stack([template.offsets, template.radii])


def _fill(n: int, radius: float, seed: int):
    template = representative_beet_template()
    return template, fill_cylinder(_template_xyzr(template), n, radius, seed)


def cylinder_scene(kind: str, beet_beet) -> tuple[Scene, int]:
    template, fill = _fill(30, RADIUS, 7)
    height = fill.top + template.bounding_radius
    scene = Scene(interactions={("beet", "beet"): beet_beet, ("beet", "steel"): BEET_STEEL})
    scene.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), name="floor"))
    cyl = scene.add_wall(cylinder_wall(kind, RADIUS, height, 12))
    for c, q in zip(fill.centres, fill.quats):
        scene.add_body(template, c, q)
    return scene, cyl


def tilting_scene() -> Scene:
    template, fill = _fill(8, 0.2, 11)
    scene = Scene(interactions={("beet", "beet"): BEET_BEET, ("beet", "steel"): BEET_STEEL})
    scene.add_wall(rectangle((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.6, 0.6,
                             motion=Motion(angular_velocity=(0.0, -0.1, 0.0), pivot=(-0.3, 0.0, 0.0)),
                             name="tilting plate"))
    for c, q in zip(fill.centres, fill.quats):
        scene.add_body(template, c + np.array([0.0, 0.0, 0.01]), q)
    return scene


def run_case(name: str, steps: int, threads: int = 1) -> dict:
    t0 = time.perf_counter()
    if name == "tilting-plate":
        sim = Simulation(tilting_scene(), threads=threads)
        sim.advance(2 * steps)
    else:
        kind, bb = (("analytic", BEET_BEET) if name == "clumps-cylinder"
                    else ("mesh", dataclasses.replace(BEET_BEET, rolling_model="epsd")))
        scene, cyl = cylinder_scene(kind, bb)
        sim = Simulation(scene, threads=threads)
        sim.advance(steps)
        start_wall_motion_now(sim, cyl, (0.0, 0.0, LIFT_SPEED), 10.0)
        sim.advance(steps)
        stop_wall_motion_now(sim, cyl)
        sim.advance(100)
    return {"case": name, "steps": sim.step_count, "contacts": sim.contact_count(),
            "sha256": state_digest(sim), "seconds": time.perf_counter() - t0}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=1500, help="steps per phase (default 1500)")
    p.add_argument("--threads", type=int, default=1,
                   help="Numba threads (1: the serial twins; 2: the parallel kernels, which must give the same hashes)")
    args = p.parse_args(argv)
    for name in ("clumps-cylinder", "clumps-mesh-epsd", "tilting-plate"):
        r = run_case(name, args.steps, args.threads)
        print(f"{r['case']:18s} steps {r['steps']:6d} contacts {r['contacts']}  sha256 {r['sha256']}"
              f"  ({r['seconds']:.1f} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
