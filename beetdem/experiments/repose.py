"""Cylinder-lifting angle of repose (the paper's section 3.4, beet–beet calibration).

Scene: an open Q235-steel cylinder (inner radius ``cylinder_radius``, axis z;
the engine's analytic two-sided thin-shell :class:`~beetdem.engine.walls.CylinderWall`,
or with ``cylinder_wall="mesh"`` the regular prism of earlier runs) stands on an
infinite steel floor (z = 0) and is filled with ``n_beets``
randomly placed and oriented copies of the representative 14-sphere beet clump
(seeded, no initial overlap; :mod:`beetdem.experiments.packing`).  Phases
(:func:`repose_phases`, data with their stop rules):

1. ``fill-settle`` — the beets fall into the cylinder and settle until the mean
   kinetic energy per beet is below ``ke_per_beet`` [J] (at least
   ``fill_min_duration``, at most ``fill_max_duration``);
2. ``lift`` — the cylinder rises at ``lift_speed`` [m/s] until its lower edge is
   ``lift_clearance`` above the highest point of any beet (checked every 50
   steps; at most the time to clear the settled bed's top);
3. ``pile-settle`` — the free pile settles until the mean kinetic energy per
   beet is below ``ke_per_beet`` (at least ``pile_min_duration``, at most
   ``pile_max_duration``).

Beets still held in the lifted cylinder at the end (an arch against the wall:
:func:`retained_bodies`) are counted (``retained_beets``) and left out of the
measurement.  The angle is then measured on the element spheres as the paper measures it on
photographs (section 3.4.1): silhouettes in ``azimuths`` directions, upper
boundary, flank fits, mean ± std (:func:`beetdem.measure.angle_of_repose_from_spheres`;
detached roots are not part of the main pile and are ignored there).

Beet–steel parameters are fixed (the beet–steel calibration); beet–beet
(e, μs, μr) are the inputs.  SI units throughout; ``*_deg`` only in results.
"""

from __future__ import annotations

import time as _time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import CylinderWall, MeshWall, PlaneWall
from beetdem.experiments.common import APEX_DIAMETERS, TOE_DIAMETERS, stable_flank_lengths
from beetdem.experiments.packing import fill_cylinder
from beetdem.experiments.phases import Phase, PhaseRecord, run_phase, snapshot
from beetdem.geometry import representative_beet_template
from beetdem.materials import BEET, BEET_BEET, BEET_STEEL, Interaction
from beetdem.measure import angle_of_repose_from_spheres

FIDELITIES = ("quick", "full", "large")
CYLINDER_WALLS = ("analytic", "mesh")
"""``analytic``: the engine's CylinderWall (two-sided thin shell, one test per element);
``mesh``: a regular prism of ``cylinder_segments`` sides (the walls of runs before
2026-12-13 04:00 UTC; every element tested against all 2·segments triangles)."""


@dataclass(frozen=True)
class ReposeParams:
    """Inputs of one cylinder-lifting run (SI units).

    Defaults are the full fidelity (issue 6: at most 2 min of one core; 22–30 s
    of CPU measured); :func:`repose_params` gives the quick one.  The paper does
    not state its cylinder, number of beets or lift speed; these are beetdem's
    choices by the insensitivity study (reference/paper/NOTES.md, "Beet–beet
    experiments"), repeated with 25 seeds per point at beetdem's CCD centre
    (``reference/regenerated/repose_study_lift_s9.csv``, "Lift study refreshed"):
    halving 0.05 m/s changed the mean by +1.60° (2·SE_Δ 1.93°), a 0.55 m instead
    of 0.45 m radius by −0.03° (1.78°) — no difference detectable, 0.5° not
    resolved — but 400 instead of 250 beets by **+2.48°** (1.73°): the angle still
    grows with the number of beets, so 250 is a choice of cost, not a converged
    pile size (a 400-beet run costs about twice as much).  That study read the piles in the
    15–85 % window; most of the growth was that window reaching into the one-beet apron of
    rolled-out roots (``pile_profile_study.csv``: 250 → 600 beets +4.51° in it, −0.19° in
    the window in root diameters, ``toe_diameters``/``apex_diameters``, which the runs now
    measure in).
    """

    beet_beet: Interaction = BEET_BEET
    beet_steel: Interaction = BEET_STEEL
    n_beets: int = 250
    cylinder_radius: float = 0.45        # [m] inner radius
    lift_speed: float = 0.05             # [m/s] fastest speed whose halving is insensitive (NOTES.md)
    lift_clearance: float = 0.05         # [m] lower edge above the bed's top at the end of the lift
    seed: int = 0
    ke_per_beet: float = 1e-3            # [J] rest threshold (mean kinetic energy per beet)
    fill_min_duration: float = 0.6       # [s]
    fill_max_duration: float = 3.0       # [s]
    pile_min_duration: float = 0.5       # [s]
    pile_max_duration: float = 6.0       # [s]
    cylinder_wall: str = "analytic"      # CYLINDER_WALLS
    cylinder_segments: int = 12          # sides of the prism (cylinder_wall="mesh" only)
    azimuths: int = 8
    toe_diameters: float = TOE_DIAMETERS    # stable flank from this many root diameters up ...
    apex_diameters: float = APEX_DIAMETERS  # ... to this many below the apex (common.py)
    dt_fraction: float = 0.2             # of the Rayleigh time of the smallest element sphere
    fidelity: str = "full"

    def __post_init__(self) -> None:
        if int(self.n_beets) != self.n_beets or self.n_beets < 10:
            raise ValueError(f"n_beets must be an integer >= 10, got {self.n_beets!r}")
        for name in ("cylinder_radius", "lift_speed", "lift_clearance", "ke_per_beet"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("toe_diameters", "apex_diameters"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.fidelity not in FIDELITIES:
            raise ValueError(f"fidelity must be one of {FIDELITIES}, got {self.fidelity!r}")
        if self.cylinder_wall not in CYLINDER_WALLS:
            raise ValueError(f"cylinder_wall must be one of {CYLINDER_WALLS}, got {self.cylinder_wall!r}")

    def as_dict(self) -> dict:
        """Plain, JSON-serialisable description (the key of a stored run)."""
        d = asdict(self)
        d["beet_beet"] = asdict(self.beet_beet)
        d["beet_steel"] = asdict(self.beet_steel)
        return d


QUICK = dict(n_beets=200, cylinder_radius=0.40)
"""Quick fidelity: 200 beets instead of 250 in a narrower cylinder (0.40 m instead
of 0.45 m inner radius, both at least 5 beet diameters across so that
high-friction beets do not arch in it); same lift speed, rest threshold, time
step and measurement.  About 0.75 of the cost of a full run (18.5 s of CPU against
25.1 s per run in the 25-seed study).  Chosen by the first insensitivity study
(NOTES.md, "Beet–beet experiments"): 200 beets gave 30.35 ± 1.05° against full's 31.67 ± 0.52° (5 seeds; Δ −1.32°, 2·SE_Δ
2.33°: insensitive by the declared rule); the earlier 150 beets gave 26.63 ± 1.42°
(biased low).  The 25-seed repeat at beetdem's CCD centre ("Lift study refreshed")
found quick **biased low**: 30.95 ± 0.68° against 33.38 ± 0.72° (Δ −2.43°, 2·SE_Δ
1.99°), the same pile-size effect as 250 → 400 beets; quick results are a cheaper
preview, not full results."""


LARGE = dict(n_beets=1000, cylinder_radius=0.714)
"""Large fidelity: 1000 beets in a 0.714 m cylinder — the full pile scaled up
geometrically (beets ∝ radius³: 0.45 m · 4^(1/3)), at the full lift speed of 50 mm/s;
all else as full.  Chosen by the session-11 spread study (NOTES.md, "Where the spread
between piles comes from", ``repose_study_spread_s11.csv``): the spread between piles
fell from 4.58° (250 beets) to 1.19° (1000 beets), both drops resolved by the declared
F test; at 1000 beets 100 mm/s read −4.01 ± 0.50° below 50 mm/s while 25 mm/s read
+0.56 ± 0.75° above it (insensitive by the rule).  About 400 CPU-s per pile against
about 50 s for a full pile on the same host."""
_FIDELITY_BASE = dict(quick=QUICK, full={}, large=LARGE)


def repose_params(fidelity: str = "full", **overrides) -> ReposeParams:
    """Parameters of the given fidelity, with ``overrides`` (field names of ReposeParams)."""
    if fidelity not in FIDELITIES:
        raise ValueError(f"fidelity must be one of {FIDELITIES}, got {fidelity!r}")
    base = dict(_FIDELITY_BASE[fidelity])
    base.update(overrides)
    return ReposeParams(fidelity=fidelity, **base)


def with_beet_beet(params: ReposeParams, restitution: float, static_friction: float,
                   rolling_friction: float, seed: int | None = None) -> ReposeParams:
    """``params`` with beet–beet (e, μs, μr) replaced (and the seed, if given)."""
    bb = replace(params.beet_beet, restitution=float(restitution),
                 static_friction=float(static_friction), rolling_friction=float(rolling_friction))
    return replace(params, beet_beet=bb, seed=params.seed if seed is None else int(seed))


@dataclass(frozen=True)
class ReposeResult:
    """Angle of repose (mean ± std over flanks of all views) and what the run did."""

    angle_deg: float
    std_deg: float
    flank_angles_deg: tuple
    phases: tuple
    n_beets: int
    wall_seconds: float
    dt: float
    element_positions: np.ndarray = field(repr=False, compare=False)
    element_radii: np.ndarray = field(repr=False, compare=False)
    retained_beets: int = 0
    """Beets still held in the lifted cylinder at the end (excluded from the measurement)."""
    min_stability_ratio: float = float("inf")
    """Smallest stable step of the contacts over the run's health checks, in time steps
    (:mod:`beetdem.engine.stability`; the run stops below 0.67)."""

    def summary(self) -> dict:
        """JSON-serialisable summary (no arrays of positions)."""
        return dict(angle_deg=self.angle_deg, std_deg=self.std_deg,
                    flank_angles_deg=list(self.flank_angles_deg), n_beets=self.n_beets,
                    wall_seconds=self.wall_seconds, dt=self.dt, retained_beets=self.retained_beets,
                    min_stability_ratio=(self.min_stability_ratio
                                         if np.isfinite(self.min_stability_ratio) else None),
                    phases=[p.as_dict() for p in self.phases])


def cylinder_mesh(radius: float, height: float, segments: int) -> MeshWall:
    """Open steel cylinder (side only, axis z, base z = 0) as a regular prism of
    ``segments`` sides whose *inscribed* radius is ``radius`` [m].

    The wall of runs made before the engine's
    :class:`~beetdem.engine.walls.CylinderWall` acted from both sides (it then
    pushed elements *outside* it inwards); kept for comparison
    (``cylinder_wall="mesh"``).  Cost: the mesh is tested triangle by triangle
    (2·segments per element per step), about 5× the step cost of the plain scene.
    """
    if int(segments) != segments or segments < 6:
        raise ValueError(f"cylinder segments must be an integer >= 6, got {segments!r}")
    n = int(segments)
    rc = radius / np.cos(np.pi / n)
    a = 2.0 * np.pi * (np.arange(n) + 0.5) / n
    ring = np.column_stack([rc * np.cos(a), rc * np.sin(a)])
    verts = np.vstack([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, height)])])
    i = np.arange(n)
    j = (i + 1) % n
    faces = np.vstack([np.column_stack([i, j, n + j]), np.column_stack([i, n + j, n + i])])
    return MeshWall(vertices=verts, faces=faces, name="cylinder")


def cylinder_wall(kind: str, radius: float, height: float, segments: int = 12, base_z: float = 0.0,
                  name: str = "cylinder"):
    """Open steel cylinder of inner ``radius`` [m], axis z, from ``base_z`` to
    ``base_z + height`` [m], as the wall ``kind`` (:data:`CYLINDER_WALLS`) says."""
    if kind == "analytic":
        return CylinderWall(base=(0.0, 0.0, base_z), axis=(0.0, 0.0, 1.0), radius=radius,
                            height=height, name=name)
    if kind != "mesh":
        raise ValueError(f"cylinder wall must be one of {CYLINDER_WALLS}, got {kind!r}")
    m = cylinder_mesh(radius, height, segments)
    return replace(m, vertices=m.vertices + np.array([0.0, 0.0, base_z]), name=name)


def build_scene(params: ReposeParams, cylinder_height: float | None = None):
    """The scene (floor, cylinder, beets) and the cylinder's wall index.

    The cylinder is as tall as the initial fill plus one bounding radius unless
    ``cylinder_height`` [m] is given.  Returns (scene, cylinder_wall_index, fill).
    """
    template = representative_beet_template()
    fill = fill_cylinder(template, params.n_beets, params.cylinder_radius, params.seed)
    height = cylinder_height or fill.top + template.bounding_radius
    scene = Scene(interactions={("beet", "beet"): params.beet_beet,
                                ("beet", "steel"): params.beet_steel})
    scene.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), name="floor"))
    cyl = scene.add_wall(cylinder_wall(params.cylinder_wall, params.cylinder_radius, height,
                                       params.cylinder_segments))
    for p, q in zip(fill.positions, fill.orientations):
        scene.add_body(template, p, q)
    return scene, cyl, fill


LIFT_RULE = "lower edge of the cylinder above the highest beet point plus lift_clearance"


def repose_phases(params: ReposeParams, lift_duration: float) -> tuple[Phase, ...]:
    """The declared phases of a cylinder-lifting run (module docstring); ``lift_duration``
    [s] is the longest lift (the settled bed's top cleared)."""
    return (Phase("fill-settle", params.fill_min_duration, params.fill_max_duration, params.ke_per_beet),
            Phase("lift", 0.0, lift_duration, None, rule=LIFT_RULE),
            Phase("pile-settle", params.pile_min_duration, params.pile_max_duration, params.ke_per_beet))


def start_wall_motion_now(sim: Simulation, wall: int, velocity, duration: float) -> None:
    """Make wall ``wall`` translate at ``velocity`` [m/s] from the current time for
    ``duration`` [s].

    The engine's :class:`~beetdem.engine.walls.Motion` is scheduled in absolute
    time at scene build; a lift that starts when the fill has settled (a stop
    rule, not a fixed time) is scheduled here by rewriting that wall's packed
    motion row (velocity, start, stop) through :meth:`Simulation.set_wall_motion`.
    """
    row = sim.walls.motion[wall]
    if np.any(row[0:6] != 0.0) and row[9] < sim.time:
        raise ValueError(f"wall {wall} already moved; cannot reschedule its motion")
    sim.set_wall_motion(wall, velocity=velocity, start=sim.time, stop=sim.time + float(duration))


def stop_wall_motion_now(sim: Simulation, wall: int) -> None:
    """End the scheduled motion of wall ``wall`` at the current time (it stays where it is)."""
    sim.set_wall_motion(wall, stop=min(sim.walls.motion[wall, 10], sim.time))


def beet_top(sim: Simulation) -> float:
    """Highest point of any element sphere [m]."""
    return float(np.max(sim.elem_pos[:, 2] + sim.elem_radius))


def run_repose(params: ReposeParams, progress: bool = False, observers=(),
               threads: int = 1) -> ReposeResult:
    """Run one cylinder-lifting test and measure its angle of repose.  ``observers``
    (read-only, e.g. a :class:`beetdem.output.VtkWriter`) watch every phase; one with a
    ``write(sim)`` method is also given the initial and the final state.  ``threads``: Numba
    threads of the simulation (1, as every sweep runs; the result is the same bit for bit on
    any number, only the wall time changes)."""
    start = _time.perf_counter()
    scene, cyl, fill = build_scene(params)
    sim = Simulation(scene, dt_fraction=params.dt_fraction, threads=threads)
    snapshot(sim, observers)
    fill_phase, _, pile_phase = repose_phases(params, 0.0)
    records: list[PhaseRecord] = [run_phase(sim, fill_phase, observers=observers)]
    lift_distance = beet_top(sim) + params.lift_clearance
    lift_duration = lift_distance / params.lift_speed
    lift = repose_phases(params, lift_duration)[1]
    t_lift = sim.time
    start_wall_motion_now(sim, cyl, (0.0, 0.0, params.lift_speed), lift_duration)

    def cleared(s: Simulation) -> bool:
        return params.lift_speed * (s.time - t_lift) > beet_top(s) + params.lift_clearance

    rec = run_phase(sim, lift, stop=cleared, observers=observers)
    records.append(replace(rec, reason="rule" if rec.reason == "rule" else "max"))
    stop_wall_motion_now(sim, cyl)
    records.append(run_phase(sim, pile_phase, observers=observers))
    snapshot(sim, observers)
    if progress:
        for r in records:
            print(f"  {r.name}: {r.reason}, {r.sim_time:.2f} s simulated, {r.wall_seconds:.1f} s wall, "
                  f"KE/beet {r.ke_per_body_end:.2e} J")
    centres, radii = sim.elem_pos.copy(), sim.elem_radius.copy()
    edge = params.lift_speed * (sim.time - t_lift if rec.reason == "rule" else lift_duration)
    edge = min(edge, params.lift_speed * lift_duration)
    held = retained_bodies(sim, edge, params.cylinder_radius)
    free = ~np.isin(sim.elem_body, np.flatnonzero(held))
    toe, apex = flank_window(params)
    angle = angle_of_repose_from_spheres(centres[free], radii[free], floor_z=0.0,
                                         azimuths=params.azimuths, toe_height=toe, apex_depth=apex)
    return ReposeResult(angle_deg=angle.mean_deg, std_deg=angle.std_deg,
                        flank_angles_deg=tuple(float(a) for a in angle.flank_angles_deg),
                        phases=tuple(records), n_beets=params.n_beets,
                        wall_seconds=_time.perf_counter() - start, dt=sim.dt,
                        element_positions=centres, element_radii=radii,
                        retained_beets=int(held.sum()),
                        min_stability_ratio=float(sim.min_stability_ratio))


def flank_window(params) -> tuple[float, float]:
    """(toe height, apex depth) [m] of the stable inclined region a pile of ``params``
    (:class:`ReposeParams` or :class:`~beetdem.experiments.unloading.UnloadingParams`) is
    measured in: ``toe_diameters`` and ``apex_diameters`` diameters of the representative
    beet (:func:`beetdem.experiments.common.stable_flank_lengths`)."""
    return stable_flank_lengths(representative_beet_template(), BEET.density,
                                params.toe_diameters, params.apex_diameters)


def retained_bodies(sim: Simulation, lower_edge: float, radius: float) -> np.ndarray:
    """(nb,) bool: beets wholly above the lifted cylinder's lower edge [m] with their centre
    of mass within its inner ``radius`` [m] — held in the cylinder by an arch (wall
    friction), not part of the pile."""
    low = sim.elem_pos[:, 2] - sim.elem_radius
    body_low = np.full(len(sim.pos), np.inf)
    np.minimum.at(body_low, sim.elem_body, low)
    r_axis = np.hypot(sim.pos[:, 0], sim.pos[:, 1])
    return (body_low > lower_edge - 1e-3) & (r_axis < radius)
