"""Incline rolling test onto a horizontal steel plate (paper Section 2.2.1, Table 4, Eqs. 3–4).

A 20° Q235 steel plate joined along its lower edge to a horizontal steel plate
(one :class:`~beetdem.engine.walls.MeshWall` of four triangles sharing the
joint edge, so an element crossing the joint is not counted twice); the
14-sphere beet is released from rest S = 300 mm up the slope and rolls down;
the response is its rolling distance L on the horizontal plate when it has
come to rest.

Open choices, stated (also in ``reference/paper/NOTES.md``):

* **Geometry**: the joint is the line x = 0, z = 0 (along y); the incline
  rises towards −x (normal (sin β, 0, cos β)), ``incline_length`` 0.6 m; the
  horizontal plate runs from x = 0 to ``flat_length`` = 4 m; both
  ``plate_width`` = 3 m wide (the tapered root rolls on a curve, up to
  ~0.5 m sideways at low μr).  A body leaving the plates is an error.
* **S and L are measured at the centre of mass**: S is the distance along the
  slope from the joint line to the foot of the perpendicular from the centre
  of mass onto the incline; L is the x distance from the joint line to the
  centre of mass at rest (negative if it stopped on the incline) — what a
  tape from the joint to the resting root reads.  The tapered root rolls on a
  curve (0.1–0.5 m sideways), so the lateral offset and the length of the
  horizontal path of the centre of mass beyond the joint line (sampled every
  ``path_sample`` = 5 ms) are recorded too; Eq. 3's energy balance strictly
  concerns the path, but the path length depends on the sampling of the
  root's wobble, and the straight distance is the bench's reading.
* **Orientation ("oriented to roll")**: the root's long principal direction
  (template y, its largest extent) horizontal across the slope (world y), so
  the root rolls about its long axis; about that axis it is turned to its
  lowest resting pose on a flat plate
  (:func:`~beetdem.experiments.common.resting_orientation`), then tilted with
  the incline; that pose is perturbed by a seeded isotropic Gaussian rotation
  vector of ``orientation_sigma_deg`` (3°) per component.  The lowest point
  starts ``gap`` = 0.1 mm above the incline, at rest.
* **Rest criterion**: kinetic energy below ``rest_energy`` = 1e-5 J (about
  4 mm/s for the 1.08 kg root) at ``rest_checks`` = 10 consecutive checks
  50 steps apart (0.13 s at the default step); at most ``max_duration`` 20 s.
* **Contact parameters**: e = 0.517, μs = 0.757 (the paper's text), μr swept;
  EDEM standard (type A, constant directional torque) rolling friction.
* **Time step**: 0.2 of the Rayleigh time (the converged-step test shows
  halving it changes L by < 0.5 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import MeshWall
from beetdem.experiments.phases import snapshot
from beetdem.experiments.common import (replicate_params, Phase, kinetic_energy_below, lowest_point_offset,
                                        perturbed_orientation, quat_from_axis_angle,
                                        quat_multiply, resting_orientation, run_phases, summarise)
from beetdem.materials import BEET, BEET_BEET, STEEL, Interaction

__all__ = ["RollParams", "RollResult", "build_scene", "incline_mesh", "phases", "run_roll",
           "replicate_params", "run_roll_replicates"]

PAPER_ROLL_RESTITUTION = 0.517
PAPER_ROLL_STATIC_FRICTION = 0.757


@dataclass(frozen=True)
class RollParams:
    """Incline-rolling parameters (SI, angles in rad).  Defaults: Section 2.2.1.

    rolling_friction   beet–steel μr (0.099, the paper's calibrated value)
    restitution        beet–steel e (0.517, the paper's setting for this test)
    static_friction    beet–steel μs (0.757)
    incline_angle      β [rad] (20°)
    start_distance     S [m] (0.300), see the module docstring
    incline_length, flat_length, plate_width   plate sizes [m] (0.6, 4.0, 3.0)
    gap                initial gap of the lowest point above the incline [m] (1e-4)
    rest_energy, rest_checks   rest criterion (1e-5 J, 10 checks)
    path_sample        sampling interval of the centre-of-mass path [s] (0.005)
    max_duration       [s] (20)
    seed, orientation_sigma_deg   orientation perturbation
    dt_fraction, dt    time step
    """

    rolling_friction: float = 0.099
    restitution: float = PAPER_ROLL_RESTITUTION
    static_friction: float = PAPER_ROLL_STATIC_FRICTION
    incline_angle: float = math.radians(20.0)
    start_distance: float = 0.300
    incline_length: float = 0.6
    flat_length: float = 4.0
    plate_width: float = 3.0
    gap: float = 1.0e-4
    rest_energy: float = 1.0e-5
    rest_checks: int = 10
    path_sample: float = 0.005
    max_duration: float = 20.0
    seed: int = 0
    orientation_sigma_deg: float = 3.0
    dt_fraction: float = 0.2
    dt: float | None = None

    def __post_init__(self):
        Interaction(self.restitution, self.static_friction, self.rolling_friction)  # validates
        if not (0 < self.incline_angle < math.pi / 2):
            raise ValueError(f"incline angle must lie in (0, 90°), got {math.degrees(self.incline_angle)}°")
        if not (0 < self.start_distance < self.incline_length - 0.1):
            raise ValueError(f"start distance must lie in (0, incline_length − 0.1 m), got "
                             f"{self.start_distance} m")


@dataclass(frozen=True)
class RollResult:
    rolling_distance: float      # L [m]: x of the centre of mass at rest, from the joint line
    path_length: float           # horizontal path of the centre of mass beyond x = 0 [m]
    lateral_offset: float        # y of the centre of mass at rest [m]
    rest_time: float             # time from release to rest [s]
    mu_r_eq4: float              # S sin β / (S cos β + L), paper Eq. 4 (bench reading)
    dt: float
    seed: int


def incline_mesh(p: RollParams, **kw) -> MeshWall:
    """One mesh: incline (4 vertices) and horizontal plate sharing the joint edge x = 0."""
    cb, sb = math.cos(p.incline_angle), math.sin(p.incline_angle)
    hw = 0.5 * p.plate_width
    top = p.incline_length
    v = np.array([[-top * cb, -hw, top * sb], [-top * cb, hw, top * sb],   # 0, 1 incline top
                  [0.0, -hw, 0.0], [0.0, hw, 0.0],                         # 2, 3 joint
                  [p.flat_length, -hw, 0.0], [p.flat_length, hw, 0.0]])    # 4, 5 far end
    faces = np.array([[0, 2, 3], [0, 3, 1], [2, 4, 5], [2, 5, 3]])  # counter-clockwise from above
    return MeshWall(vertices=v, faces=faces, name="incline + horizontal plate", **kw)


def initial_orientation(p: RollParams) -> np.ndarray:
    from beetdem.geometry import representative_beet_template
    rest = resting_orientation(representative_beet_template(), axis=(0.0, 1.0, 0.0))
    tilted = quat_multiply(quat_from_axis_angle((0.0, 1.0, 0.0), p.incline_angle), rest)
    return perturbed_orientation(tilted, p.seed, math.radians(p.orientation_sigma_deg))


def build_scene(p: RollParams) -> Scene:
    from beetdem.geometry import representative_beet_template

    interactions = {("beet", "beet"): BEET_BEET,
                    ("beet", "steel"): Interaction(p.restitution, p.static_friction,
                                                   p.rolling_friction)}
    scene = Scene(materials={"beet": BEET, "steel": STEEL}, interactions=interactions)
    template = representative_beet_template()
    quat = initial_orientation(p)
    cb, sb = math.cos(p.incline_angle), math.sin(p.incline_angle)
    normal = np.array([sb, 0.0, cb])
    foot = np.array([-p.start_distance * cb, 0.0, p.start_distance * sb])
    height = p.gap - lowest_point_offset(template, quat, normal)
    scene.add_body(template, foot + height * normal, quat)
    scene.add_wall(incline_mesh(p))
    return scene


def off_plate(p: RollParams, pos) -> bool:
    return bool(abs(pos[1]) > 0.5 * p.plate_width or pos[0] > p.flat_length or pos[2] < -0.05)


class PathTracker:
    """Observer: horizontal path length [m] of the centre of mass beyond the joint line x = 0."""

    def __init__(self, every: int):
        self.every, self.length, self.prev = int(every), 0.0, None

    def __call__(self, sim) -> None:
        xy = np.array(sim.pos[0, :2])
        prev, self.prev = self.prev, xy
        if prev is None or xy[0] <= 0.0:
            return
        if prev[0] < 0.0:  # crossed the joint line: count from the crossing point
            prev = prev + (xy - prev) * (-prev[0] / (xy[0] - prev[0]))
        self.length += float(np.hypot(*(xy - prev)))


def phases(p: RollParams, tracker: PathTracker, observers=()) -> list[Phase]:
    rest = kinetic_energy_below(p.rest_energy, hold=p.rest_checks)
    moving = [False]

    def stop(sim) -> bool:
        if off_plate(p, sim.pos[0]):
            raise RuntimeError(f"the root left the plates at {np.round(sim.pos[0], 3)} m")
        moving[0] = moving[0] or sim.kinetic_energy() > 100 * p.rest_energy
        return moving[0] and rest(sim)

    return [Phase("roll down and come to rest", p.max_duration, stop=stop, check_every=50,
                  observers=(tracker, *observers))]


def run_roll(p: RollParams = RollParams(), observers=()) -> RollResult:
    """Run one rolling test; RuntimeError if the root leaves the plates or never rests.

    ``observers``: extra read-only observers (callables with an ``every`` attribute,
    called as ``observer(sim)``) for diagnostics; they do not change the run.  One with a
    ``write(sim)`` method (a :class:`beetdem.output.VtkWriter`) is also given the initial and
    the final state."""
    sim = Simulation(build_scene(p), dt=p.dt, dt_fraction=p.dt_fraction, threads=1)
    snapshot(sim, observers)
    tracker = PathTracker(max(1, round(p.path_sample / sim.dt)))
    run_phases(sim, phases(p, tracker, observers))
    tracker(sim)
    snapshot(sim, observers)
    L = float(sim.pos[0, 0])
    S, b = p.start_distance, p.incline_angle
    return RollResult(rolling_distance=L, path_length=tracker.length,
                      lateral_offset=float(sim.pos[0, 1]), rest_time=sim.time,
                      mu_r_eq4=S * math.sin(b) / (S * math.cos(b) + L), dt=sim.dt, seed=p.seed)



def run_roll_replicates(p: RollParams, n: int):
    """(results, Summary of rolling_distance) over n seeded replicates, in this process."""
    results = [run_roll(q) for q in replicate_params(p, n)]
    return results, summarise(results, "rolling_distance")
