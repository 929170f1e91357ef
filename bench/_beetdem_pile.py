"""beetdem's side of the settled sphere-pile benchmark: the scene of ``common_liggghts.in``.

The LIGGGHTS deck (``bench/liggghts/common_liggghts.in``) defines one material,
atom type 1 (E = 8.4e6 Pa, ν = 0.4, ρ = 1100 kg/m³ — Table 1's beet), one
interaction 1–1 (e = 0.534, μs = 0.728, μr = 0.08, ``rolling_friction cdt``)
and five ``wall/gran ... primitive type 1`` planes: z = 0, x = 0, x = 1.5 m,
y = 0, y = 1.5 m.  ``type 1`` makes the walls of the *particles'* material, so
here the walls are beet too and every contact uses the beet–beet interaction
(no steel in this scene).  Gravity 9.81 m/s² along −z; dt = 2.55487e-4 s
(``params.DT``, 20 % of the Rayleigh time of the 20 mm sphere); Verlet skin
0.01 m (``neighbor 0.01 bin``; beetdem's default, half the smallest radius, is
the same 0.01 m).

Each sphere is a one-element body (``bodies.sphere_template``): m = 4/3 π r³ ρ,
I = 2/5 m r².  The run starts from rest at the exported positions, so a short
untimed settle (default 500 steps) lets the contacts load their tangential
springs again before the timed steps.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("_liggghts_params",
                                               os.path.join(HERE, "liggghts", "params.py"))
_deck = importlib.util.module_from_spec(_spec)   # bench/liggghts/params.py, the shared parameters
_spec.loader.exec_module(_deck)

BOX_SIDE = 1.5          # [m] side walls x, y in {0, 1.5} of common_liggghts.in
DT = _deck.DT           # [s] 2.55487e-4, the deck's "timestep"
SKIN = 0.01             # [m] the deck's "neighbor 0.01 bin"
DEFAULT_SETTLE_STEPS = 500


def read_xyzr(path: str) -> np.ndarray:
    """Rows ``x y z r`` [m] (``settled_N.txt`` / ``pack_N.txt``); refuses bad radii."""
    xyzr = np.loadtxt(path, ndmin=2)
    if xyzr.shape[1] != 4:
        raise ValueError(f"{path}: expected 4 columns x y z r, found {xyzr.shape[1]}")
    if not np.all(np.isfinite(xyzr)):
        raise ValueError(f"{path}: non-finite value in row {int(np.where(~np.isfinite(xyzr))[0][0])}")
    if np.any(xyzr[:, 3] <= 0):
        raise ValueError(f"{path}: radius must be > 0 m, got {xyzr[:, 3].min()}")
    return xyzr


def pile_scene(xyzr: np.ndarray):
    """The deck's scene: one beet sphere body per row, five beet plane walls."""
    from beetdem.bodies import sphere_template
    from beetdem.engine.scene import Scene
    from beetdem.engine.walls import PlaneWall
    from beetdem.materials import BEET, Interaction

    beet_beet = Interaction(restitution=_deck.E_REST, static_friction=_deck.MU_S,
                            rolling_friction=_deck.MU_R, rolling_model="cdt")
    scene = Scene(materials={"beet": BEET}, interactions={("beet", "beet"): beet_beet},
                  gravity=(0.0, 0.0, -_deck.GRAV))
    if not (BEET.shear_modulus == _deck.G and BEET.poisson_ratio == _deck.NU
            and BEET.density == _deck.RHO):
        raise RuntimeError("beetdem's Table 1 beet differs from bench/liggghts/params.py")
    templates: dict[float, object] = {}
    for x, y, z, r in xyzr:
        t = templates.get(r)
        if t is None:
            t = templates[r] = sphere_template(float(r), BEET.density, "beet")
        scene.add_body(t, (x, y, z))
    for point, normal, name in (((0, 0, 0), (0, 0, 1), "z0"),
                                ((0, 0, 0), (1, 0, 0), "x0"), ((BOX_SIDE, 0, 0), (-1, 0, 0), "x1"),
                                ((0, 0, 0), (0, 1, 0), "y0"), ((0, BOX_SIDE, 0), (0, -1, 0), "y1")):
        scene.add_wall(PlaneWall(point=point, normal=normal, material="beet", name=name))
    return scene


def positions_digest(sim) -> str:
    """sha256 of the body positions and quaternions (bitwise identity check)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(sim.pos).tobytes())
    h.update(np.ascontiguousarray(sim.quat).tobytes())
    return h.hexdigest()


def contacts_per_element(sim) -> tuple[float, float]:
    """(element–element contacts per element counted for both partners — LIGGGHTS's
    ``contact/atom`` averaged —, element–wall contacts per element)."""
    pairs, walls = sim.contact_count()
    n = len(sim.elem_radius)
    return 2.0 * pairs / n, walls / n


def timed_runs(sim, n_steps: int, runs: int) -> list[dict]:
    """``runs`` consecutive ``sim.advance(n_steps)`` calls, each timed alone."""
    out = []
    n_elem = len(sim.elem_radius)
    for _ in range(runs):
        r0 = sim.rebuilds
        t0 = time.perf_counter()
        c0 = time.process_time()
        sim.advance(n_steps)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0
        pp, pw = contacts_per_element(sim)
        out.append({"steps": n_steps, "wall_s": wall, "process_cpu_s": cpu,
                    "element_steps_per_s": n_elem * n_steps / wall,
                    "contacts_per_element": pp, "wall_contacts_per_element": pw,
                    "candidate_pairs": sim.n_pairs, "rebuilds": sim.rebuilds - r0,
                    "loadavg_1min_after": os.getloadavg()[0]})
    return out


class OverBudget(RuntimeError):
    """The timed runs would take longer than the caller's budget at the current speed."""


PROBE_STEPS = 100


def run_pile(xyzr: np.ndarray, n_steps: int, threads: int, runs: int = 1,
             settle_steps: int = DEFAULT_SETTLE_STEPS,
             budget_s: float | None = None) -> tuple[dict, np.ndarray]:
    """:func:`time_scene` on the deck's scene built from ``xyzr`` (dt and skin of the deck)."""
    t0 = time.perf_counter()
    scene = pile_scene(xyzr)
    return time_scene(scene, n_steps, threads, runs, settle_steps, budget_s,
                      scene_s=time.perf_counter() - t0, dt=DT, skin=SKIN)


def time_scene(scene, n_steps: int, threads: int, runs: int = 1,
               settle_steps: int = DEFAULT_SETTLE_STEPS, budget_s: float | None = None,
               scene_s: float = 0.0, dt: float = DT, skin: float | None = SKIN
               ) -> tuple[dict, np.ndarray]:
    """Build a Simulation of ``scene``, warm up, settle briefly, then time ``runs`` × ``n_steps``.

    Returns (record, final body positions).  The record's ``first_step_s`` is
    the wall time of the very first ``advance(1)`` in this process (Numba
    dispatch: compiling or loading the cached kernels); ``setup_s`` the scene
    and Simulation construction; neither is in the timed figure.  The settle is
    ``settle_steps`` − PROBE_STEPS steps and then a timed probe of PROBE_STEPS
    steps; if ``budget_s`` is given and the probe's speed projects the timed runs
    beyond it, :class:`OverBudget` is raised (the machine is shared: a loaded
    host can slow a multi-threaded run tenfold) with the probe's figures.
    """
    from beetdem.engine.simulation import Simulation

    if settle_steps < PROBE_STEPS:
        raise ValueError(f"settle_steps must be >= {PROBE_STEPS}, got {settle_steps}")
    t0 = time.perf_counter()
    sim = Simulation(scene, dt=dt, skin=skin, threads=threads)
    setup = scene_s + time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.advance(1)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.advance(settle_steps - PROBE_STEPS)
    t1 = time.perf_counter()
    sim.advance(PROBE_STEPS)
    t2 = time.perf_counter()
    n_elem = len(sim.elem_radius)
    probe_rate = n_elem * PROBE_STEPS / (t2 - t1)
    projected = runs * n_steps * n_elem / probe_rate
    if budget_s is not None and projected > budget_s:
        raise OverBudget(f"{threads} thread(s): the probe ran {probe_rate / 1e6:.3f} M element-steps/s "
                         f"(load average {os.getloadavg()[0]:.2f}), so {runs} x {n_steps} steps would "
                         f"take ~{projected:.0f} s > budget {budget_s:.0f} s")
    timed = timed_runs(sim, n_steps, runs)
    rates = sorted(r["element_steps_per_s"] for r in timed)
    record = {"threads": threads, "bodies": len(sim.mass), "elements": n_elem, "setup_s": setup,
              "first_step_s": first, "settle_steps": settle_steps, "settle_wall_s": t2 - t0,
              "probe_element_steps_per_s": probe_rate,
              "runs": timed, "median_element_steps_per_s": rates[len(rates) // 2],
              "element_steps_per_s": rates[len(rates) // 2],
              "contacts_per_element": timed[-1]["contacts_per_element"],
              "wall_contacts_per_element": timed[-1]["wall_contacts_per_element"],
              "kinetic_energy_end_J": sim.kinetic_energy(),
              "steps_total": sim.step_count, "positions_sha256": positions_digest(sim)}
    return record, sim.pos.copy()


DETERMINISM_STEPS = 300


def determinism_check(xyzr: np.ndarray, threads_list: list[int], steps: int = DETERMINISM_STEPS) -> dict:
    """Run the same ``steps`` from the same start on each thread count; returns the
    sha256 of positions and quaternions per thread count and whether they agree."""
    from beetdem.engine.simulation import Simulation

    digests = {}
    for threads in threads_list:
        sim = Simulation(pile_scene(xyzr), dt=DT, skin=SKIN, threads=threads)
        sim.advance(steps)
        digests[str(threads)] = positions_digest(sim)
    return {"steps": steps, "sha256": digests, "identical": len(set(digests.values())) == 1}


_COMPILE_SNIPPET = r"""
import sys, time, json
t0 = time.perf_counter()
sys.path.insert(0, {bench!r})
import numpy as np
import _beetdem_pile as bp
from beetdem.engine.simulation import Simulation
t1 = time.perf_counter()
sim = Simulation(bp.pile_scene(bp.read_xyzr({pack!r})[:{n}]), dt=bp.DT, skin=bp.SKIN, threads=1)
t2 = time.perf_counter()
sim.advance(1)
t3 = time.perf_counter()
print(json.dumps({{"import_s": t1 - t0, "construct_s": t2 - t1, "first_advance_s": t3 - t2}}))
"""


def measure_compile(pack_file: str, n_spheres: int = 200) -> dict:
    """Numba compile time of the engine, measured in a fresh process with an
    empty ``NUMBA_CACHE_DIR`` (so nothing is loaded from the disk cache), and the
    same with the warm cache; a small pile (``n_spheres`` of ``pack_file``).

    ``construct_s`` compiles the set-up kernels (neighbour build, forces, kick),
    ``first_advance_s`` the step loop; ``total_s`` is the process's wall time.
    """
    import json
    import subprocess
    import sys
    import tempfile

    out = {}
    with tempfile.TemporaryDirectory(prefix="beetdem-numba-cache-") as cache:
        for label in ("empty_cache", "warm_cache"):
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            code = _COMPILE_SNIPPET.format(bench=HERE, pack=os.path.abspath(pack_file), n=n_spheres)
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                  text=True, timeout=900)
            wall = time.perf_counter() - t0
            if proc.returncode != 0:
                raise RuntimeError(f"compile check failed: {proc.stderr.strip().splitlines()[-1:]}")
            out[label] = {**json.loads(proc.stdout.strip().splitlines()[-1]), "total_s": wall}
    return out
