#!/usr/bin/env python3
"""Convergence order of a damped Hertz impact's rebound speed: beetdem next to LIGGGHTS.

tests/physics/test_engine_normal_impact.py holds a strict xfail: beetdem's damped
(e = 0.508) sphere–plate rebound converges at order ≈ 1.25 in the time step, not 2,
and the reason given is the law itself (the EDEM/LIGGGHTS dashpot coefficient
2√(5/6)β√(Sn m*) scales as δ^{1/4}, so the force is not smooth where the contact
starts and ends inside a step).  If that is so, LIGGGHTS — velocity Verlet with the
same normal law — must show the same order.  This script runs the same impact in
LIGGGHTS (`liggghts_impact/in.impact`: 40 mm beet sphere, steel plane, 2.97 m/s,
gravity off) and in beetdem at dt = t_c/10, t_c/20, t_c/40, each at 16 onset phases
(the contact starting (j + ½)/16 of a step after t = 0), takes the envelope of
|rebound ratio − ODE| over the phases (the ODE: DOP853 of the same law,
tests/physics/reference_solutions.py) and prints the observed orders log2(err_n/err_2n).

    python3 bench/impact_order.py [--e 0.508] [--out bench/results/impact_order_<date>.json]

Prints ``skipped: liggghts not installed`` and exits 0 without the binary.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from bench._liggghts import find_liggghts  # noqa: E402
from tests.physics import engine_scenes as es  # noqa: E402
from tests.physics import reference_solutions as rs  # noqa: E402

DECK = ROOT / "bench" / "liggghts_impact" / "in.impact"
STEPS_PER_CONTACT = (10, 20, 40)
PHASES = 16
V0 = math.sqrt(2 * 9.81 * 0.45)   # the paper's 450 mm drop (Section 2.2.1) [m/s]


def liggghts_rebound(binary: str, e: float, dt: float, gap: float, duration: float, workdir: str) -> float:
    """Rebound speed ratio −v_z(end)/v0 of one LIGGGHTS run."""
    n = int(math.ceil((gap / V0 + duration) / dt))
    cmd = [binary, "-in", str(DECK), "-log", "none", "-echo", "none",
           "-var", "e", f"{e:.17g}", "-var", "dt", f"{dt:.17g}", "-var", "z0", f"{es.RADIUS + gap:.17g}",
           "-var", "v0", f"{V0:.17g}", "-var", "n", str(n)]
    out = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, check=True).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("VZFINAL"))
    return float(line.split()[1]) / V0


def beetdem_rebound(e: float, dt: float, gap: float, duration: float) -> float:
    from beetdem.engine.simulation import Simulation
    from beetdem.engine.walls import PlaneWall

    sc = es.scene(gravity=(0, 0, 0), restitution=e)
    sc.add_body(es.sphere(), (0, 0, es.RADIUS + gap), velocity=(0, 0, -V0))
    sc.add_wall(PlaneWall())
    sim = Simulation(sc, dt=dt)
    sim.run(gap / V0 + duration)
    return sim.vel[0, 2] / V0


def envelopes(e: float, binary: str, workdir: str):
    hertz = rs.hertz_elastic_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, V0)
    ode = rs.damped_hertz_normal_impact(es.E_BEET_STEEL, es.RADIUS, es.sphere().mass, V0, e).restitution
    t_c = hertz.duration
    out = {"liggghts": [], "beetdem": []}
    for n in STEPS_PER_CONTACT:
        dt = t_c / n
        gaps = [(j + 0.5) / PHASES * V0 * dt for j in range(PHASES)]
        out["liggghts"].append(max(abs(liggghts_rebound(binary, e, dt, g, 3 * t_c, workdir) - ode) for g in gaps))
        out["beetdem"].append(max(abs(beetdem_rebound(e, dt, g, 3 * t_c) - ode) for g in gaps))
    return out, ode, t_c


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--e", type=float, default=0.508, help="restitution (default 0.508, Section 3.1)")
    ap.add_argument("--out", default=None, help="JSON result (default bench/results/impact_order_<date>.json)")
    a = ap.parse_args(argv)
    binary = find_liggghts()
    if binary is None:
        print("skipped: liggghts not installed (apt-get install liggghts)")
        return 0
    with tempfile.TemporaryDirectory() as work:
        env, ode, t_c = envelopes(a.e, binary, work)
    orders = {k: [float(math.log2(v[i] / v[i + 1])) for i in range(len(v) - 1)] for k, v in env.items()}
    for k in env:
        print(f"{k:9s} envelope |ratio - ODE| at t_c/{STEPS_PER_CONTACT}: "
              + ", ".join(f"{x:.3e}" for x in env[k]) + "  orders " + ", ".join(f"{o:.2f}" for o in orders[k]))
    result = {"date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
              "restitution": a.e, "v0_m_s": V0, "contact_time_s": t_c, "ode_restitution": ode,
              "steps_per_contact": STEPS_PER_CONTACT, "phases": PHASES, "envelopes": env, "orders": orders,
              "load_average": list(os.getloadavg())}
    path = Path(a.out) if a.out else ROOT / "bench" / "results" / f"impact_order_{result['date_utc'][:10]}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
