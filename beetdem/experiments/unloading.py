"""Unloading pile: beets released from a cylindrical container at a fixed height
(the paper's section 3.4.6 stand-in for the natural discharge from a transport vehicle).

Scene: an open steel cylinder (inner radius ``container_radius``; the analytic
``CylinderWall`` or a prism mesh as in :mod:`beetdem.experiments.repose`) whose bottom is a square steel plate at
height ``release_height`` [m] above an infinite floor (z = 0; steel, or beet
material with the beet–beet contact as a stand-in for ground: ``floor``); the beets
(``n_beets`` copies of the representative clump, seeded random placement
without overlap) fill the container.  Phases (:func:`unloading_phases`):

1. ``fill-settle`` — the beets settle on the plate until the mean kinetic energy
   per beet is below ``ke_per_beet`` [J];
2. ``release`` — the plate slides sideways (+x) at ``door_speed`` until the
   bottom is fully open, so the container empties progressively from one side,
   as a load leaves an opened tailboard, and the beets fall ``release_height``
   onto the growing pile;
3. ``pile-settle`` — the pile settles until the mean kinetic energy per beet is
   below ``ke_per_beet``.

The pile's angle is measured as in the cylinder-lifting test (beets left in the
container, an arch over the opening, are counted and left out).  This is an
independent check of the calibrated beet–beet parameters: nothing is tuned to
its measured value (31.76°).

Default design (``full``): **1000 beets in a 0.65 m container, released 0.8 m above a
steel floor, door 0.5 m/s** — candidate U4 of the third unloading study (NOTES.md,
"Third unloading study", declared before its runs), the first candidate whose heap
met the declared pile rule (height >= 3 beet diameters, at most 10 % lone beets, no
beet left in the container; mean of seeds 0–2).  The earlier design, 250 beets in a
0.45 m container (which formed no pile by that rule), stays reachable:
``unloading_params("full", **SMALL_DESIGN)``.  The ``quick`` fidelity (150 beets,
0.40 m) was not part of the study and was never checked against the rule.
Caveat: the study's criterion (iii) failed — with 1400 beets instead of 1000 the
angle rose by 3.9° (2·SE 0.9°), so this design's angle still depends on the number
of beets; it is a pile by the shape rule, not a converged unloading angle.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import Motion, PlaneWall, rectangle
from beetdem.experiments.packing import fill_cylinder
from beetdem.experiments.phases import Phase, run_phase, snapshot
from beetdem.experiments.repose import CYLINDER_WALLS, ReposeResult, cylinder_wall, flank_window
from beetdem.geometry import representative_beet_template
from beetdem.experiments.common import APEX_DIAMETERS, TOE_DIAMETERS
from beetdem.materials import BEET_BEET, BEET_STEEL, Interaction
from beetdem.measure import angle_of_repose_from_spheres

FIDELITIES = ("quick", "full", "large")
FLOORS = ("steel", "beet")
"""Floor materials: the steel plate of the bench tests, or a stand-in for ground under a
field pile that takes the beet–beet contact (beet material, the beet–beet e, μs, μr)."""
DOOR_SIDE = 2.4
"""Side of the square door plate, in container radii."""
NOT_SCHEDULED = 1e9
"""[s] start = stop of a motion scheduled later by the run (the door stays shut till then)."""


@dataclass(frozen=True)
class UnloadingParams:
    """Inputs of one unloading run (SI units).  The paper gives neither the container
    nor the height nor the number of beets; these are beetdem's choices (NOTES.md,
    "Beet–beet experiments": the defaults are candidate U4 of the third unloading
    study, the first that formed a pile by the declared rule; the earlier 250-beet
    design is :data:`SMALL_DESIGN`)."""

    beet_beet: Interaction = BEET_BEET
    beet_steel: Interaction = BEET_STEEL
    n_beets: int = 1000                  # third unloading study, U4 (was 250: SMALL_DESIGN)
    container_radius: float = 0.65       # [m] U4 (was 0.45 m: a 1000-beet column would be ~2.8 m)
    release_height: float = 0.80         # [m] container bottom above the floor
    door_speed: float = 0.5              # [m/s] the bottom plate slides open at this speed
    floor: str = "steel"                 # FLOORS: the floor's material (NOTES.md, unloading study)
    seed: int = 0
    ke_per_beet: float = 1e-3            # [J]
    fill_min_duration: float = 0.6
    fill_max_duration: float = 3.0
    pile_min_duration: float = 1.0
    pile_max_duration: float = 6.0
    cylinder_wall: str = "analytic"      # repose.CYLINDER_WALLS
    cylinder_segments: int = 12          # cylinder_wall="mesh" only
    azimuths: int = 8
    toe_diameters: float = TOE_DIAMETERS    # stable flank from this many root diameters up ...
    apex_diameters: float = APEX_DIAMETERS  # ... to this many below the apex (common.py)
    dt_fraction: float = 0.2
    fidelity: str = "full"

    def __post_init__(self) -> None:
        if int(self.n_beets) != self.n_beets or self.n_beets < 10:
            raise ValueError(f"n_beets must be an integer >= 10, got {self.n_beets!r}")
        for name in ("container_radius", "release_height", "door_speed", "ke_per_beet"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("toe_diameters", "apex_diameters"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.fidelity not in FIDELITIES:
            raise ValueError(f"fidelity must be one of {FIDELITIES}, got {self.fidelity!r}")
        if self.floor not in FLOORS:
            raise ValueError(f"floor must be one of {FLOORS}, got {self.floor!r}")
        if self.cylinder_wall not in CYLINDER_WALLS:
            raise ValueError(f"cylinder_wall must be one of {CYLINDER_WALLS}, got {self.cylinder_wall!r}")


SMALL_DESIGN = dict(n_beets=250, container_radius=0.45, release_height=0.80, floor="steel")
"""The design before the third unloading study (the full default until then): 250 beets,
0.45 m container, 0.8 m above steel.  By the declared rule it forms no pile (2.9 beet
diameters high, 22 % lone beets; NOTES.md, unloading study); kept for comparison:
``unloading_params("full", **SMALL_DESIGN)``."""
QUICK = dict(n_beets=150, container_radius=0.40, toe_diameters=0.0, apex_diameters=0.0)
"""Quick fidelity: 150 beets in a 0.40 m container (the quick cylinder-lifting
test's before it became 200 beets).  Not part of the third unloading study and not
changed by it; it was never checked against the pile rule (the 250-beet design failed
it), so a quick unloading angle is a smoke test only.  Its heap is about 2.5 root
diameters high, too low for the stable region in root diameters (1.5 d above the floor
to 1 d below the apex), so it is read with the 15–85 % window alone — mound and apron
together, not comparable with the full unloading angle."""


def unloading_params(fidelity: str = "full", **overrides) -> UnloadingParams:
    if fidelity not in FIDELITIES:
        raise ValueError(f"fidelity must be one of {FIDELITIES}, got {fidelity!r}")
    base = dict(QUICK) if fidelity == "quick" else {}  # large: the full design (already 1000 beets)
    base.update(overrides)
    return UnloadingParams(fidelity=fidelity, **base)


def build_scene(params: UnloadingParams):
    """Returns (scene, door_wall_index, fill)."""
    template = representative_beet_template()
    z0 = params.release_height
    fill = fill_cylinder(template, params.n_beets, params.container_radius, params.seed, floor_z=z0)
    height = fill.top - z0 + template.bounding_radius
    scene = Scene(interactions={("beet", "beet"): params.beet_beet,
                                ("beet", "steel"): params.beet_steel})
    scene.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=params.floor,
                             name="floor"))
    scene.add_wall(cylinder_wall(params.cylinder_wall, params.container_radius, height,
                                 params.cylinder_segments, base_z=z0, name="container"))
    side = DOOR_SIDE * params.container_radius
    door = scene.add_wall(rectangle((0.0, 0.0, z0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), side, side,
                                    name="door", motion=Motion(velocity=(params.door_speed, 0.0, 0.0),
                                                               start=NOT_SCHEDULED, stop=NOT_SCHEDULED)))
    for p, q in zip(fill.positions, fill.orientations):
        scene.add_body(template, p, q)
    return scene, door, fill


def unloading_phases(params: UnloadingParams) -> tuple[Phase, ...]:
    """The declared phases (module docstring)."""
    release = DOOR_SIDE * params.container_radius / params.door_speed
    return (Phase("fill-settle", params.fill_min_duration, params.fill_max_duration, params.ke_per_beet),
            Phase("release", release, release, None, rule="door slid by its own width (bottom fully open)"),
            Phase("pile-settle", params.pile_min_duration, params.pile_max_duration, params.ke_per_beet))


def run_unloading(params: UnloadingParams, progress: bool = False, observers=(),
                  threads: int = 1) -> ReposeResult:
    """Run one unloading test and measure the pile's angle of repose (``observers`` and
    ``threads`` as in :func:`beetdem.experiments.repose.run_repose`)."""
    start = _time.perf_counter()
    scene, door, _ = build_scene(params)
    sim = Simulation(scene, dt_fraction=params.dt_fraction, threads=threads)
    snapshot(sim, observers)
    fill_phase, release, pile = unloading_phases(params)
    records = [run_phase(sim, fill_phase, observers=observers)]
    sim.set_wall_motion(door, start=sim.time, stop=sim.time + release.max_duration)  # open the door now
    records.append(run_phase(sim, release, observers=observers))
    records.append(run_phase(sim, pile, observers=observers))
    snapshot(sim, observers)
    if progress:
        for r in records:
            print(f"  {r.name}: {r.reason}, {r.sim_time:.2f} s simulated, {r.wall_seconds:.1f} s wall, "
                  f"KE/beet {r.ke_per_body_end:.2e} J")
    centres, radii = sim.elem_pos.copy(), sim.elem_radius.copy()
    low = centres[:, 2] - radii
    body_low = np.full(len(sim.pos), np.inf)
    np.minimum.at(body_low, sim.elem_body, low)
    held = (body_low > params.release_height - 1e-3) & (np.hypot(sim.pos[:, 0], sim.pos[:, 1])
                                                        < params.container_radius)
    free = ~held[sim.elem_body]
    toe, apex = flank_window(params)
    angle = angle_of_repose_from_spheres(centres[free], radii[free], floor_z=0.0,
                                         azimuths=params.azimuths, toe_height=toe, apex_depth=apex)
    return ReposeResult(angle_deg=angle.mean_deg, std_deg=angle.std_deg,
                        flank_angles_deg=tuple(float(a) for a in angle.flank_angles_deg),
                        phases=tuple(records), n_beets=params.n_beets,
                        wall_seconds=_time.perf_counter() - start, dt=sim.dt,
                        element_positions=centres, element_radii=radii, retained_beets=int(held.sum()),
                        min_stability_ratio=float(sim.min_stability_ratio))

