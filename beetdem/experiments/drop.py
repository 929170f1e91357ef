"""Drop-rebound test on a horizontal Q235 steel plate (paper Section 2.2.1, Table 2, Eq. 1).

A body (the 14-sphere representative beet, or a single sphere) is released from
rest with its lowest surface point ``height`` H0 above a horizontal steel plane
and falls under gravity.  The response is the maximum height H1 that its lowest
point reaches after the first impact (what the paper's high-speed camera read
off the grid), e = √(H1/H0) by Eq. 1 being the bench's interpretation of it.

Open choices, stated (also in ``reference/paper/NOTES.md``):

* **Height reference**: both H0 and H1 are heights of the body's *lowest
  surface point* above the plate (min over elements of z − r), not of the
  centre of mass.  A tumbling clump's lowest point changes with orientation,
  which is part of the response, as on the bench.
* **First impact** is the episode from the first element–plate contact until
  the body is out of contact with its centre of mass moving up; a second
  element striking while the centre of mass still rises belongs to the same
  episode.  **Rebound flight** lasts until the next contact that begins with
  the centre of mass moving down (or with the plate never touched again within
  ``max_duration``); H1 is the maximum of the lowest-point height during it.
* **Orientation** (``orientation``; replicates differ only by ``seed``):

  - ``"principal"`` (default): the template's principal frame (identity
    quaternion: the root's long axis, template y, horizontal) perturbed by a
    seeded isotropic Gaussian rotation vector of ``orientation_sigma_deg``
    per component (default 10°, see
    :func:`~beetdem.experiments.common.perturbed_orientation`);
  - ``"crown-up"`` / ``"crown-down"``: the long axis vertical, the blunt
    crown end (template −y) up or down, then the same perturbation;
  - ``"uniform"``: uniformly random over SO(3) (Haar measure; Shoemake's
    method, :func:`uniform_random_quaternion`), ``orientation_sigma_deg``
    unused.

  The sphere is rotation invariant.  ``reference/regenerated/drop_study_orientation.csv``
  compares the models (``beetdem.calibrate.beet_steel_studies``).
* **Recorded too**: impact speed (−v_z of the centre of mass at the last step
  before contact), rebound speed (v_z at separation), contact duration (first
  contact to separation), peak overlap, peak normal force on the plate and the
  largest number of element–plate contacts at one step.
* **Contact model**: Hertz–Mindlin no-slip, EDEM standard (type A) rolling
  friction; total normal force not clipped (as in EDEM).
* **Time step**: ``dt_fraction`` 0.05 of the Rayleigh time of the smallest
  element (tests/paper/test_beet_steel_timestep.py shows halving it changes H1
  by < 0.5 %; at EDEM's 0.2 the impact is resolved by too few steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beetdem.bodies import sphere_template
from beetdem.engine.scene import Scene
from beetdem.engine.probe import TRACE_COLUMNS
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall
from beetdem.experiments.common import (lowest_point_offset, perturbed_orientation,
                                        replicate_params, summarise)
from beetdem.materials import BEET, BEET_BEET, BEET_STEEL, STEEL, Interaction

__all__ = ["DropParams", "DropResult", "build_scene", "ImpactTracker", "run_drop", "replicate_params",
           "run_drop_replicates", "ORIENTATIONS", "uniform_random_quaternion",
           "volume_equivalent_radius"]

ORIENTATIONS = ("principal", "crown-up", "crown-down", "uniform")

# base orientations (w, x, y, z): a quarter turn about world x maps template y to world −z
# (angle −90°: the tip, template +y, points down — crown up) or to +z (crown down).
_BASE = {"principal": (1.0, 0.0, 0.0, 0.0),
         "crown-up": (math.cos(-math.pi / 4), math.sin(-math.pi / 4), 0.0, 0.0),
         "crown-down": (math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0)}


@dataclass(frozen=True)
class DropParams:
    """Drop-rebound parameters (SI).  Defaults: paper Section 2.2.1 / 3.1.

    height                 H0, lowest point above the plate [m] (0.45)
    restitution            beet–steel e (0.508, the paper's calibrated value)
    static_friction        beet–steel μs (0.757)
    rolling_friction       beet–steel μr (0.099)
    shape                  "beet" (14-sphere clump) or "sphere"
    radius                 sphere radius [m] (0.04164 = the clump's mean element radius)
    seed                   orientation perturbation seed
    orientation            "principal" | "crown-up" | "crown-down" | "uniform" (module docstring)
    orientation_sigma_deg  per-component std of the perturbation rotation vector [deg]
    dt_fraction            time step as a fraction of the Rayleigh time (0.05)
    dt                     explicit time step [s] (overrides dt_fraction)
    max_duration           limit on the simulated time [s]
    """

    height: float = 0.45
    restitution: float = BEET_STEEL.restitution
    static_friction: float = BEET_STEEL.static_friction
    rolling_friction: float = BEET_STEEL.rolling_friction
    shape: str = "beet"
    radius: float = 0.04164
    seed: int = 0
    orientation: str = "principal"
    orientation_sigma_deg: float = 10.0
    dt_fraction: float = 0.05
    dt: float | None = None
    max_duration: float = 3.0

    def __post_init__(self):
        if not (math.isfinite(self.height) and self.height > 0):
            raise ValueError(f"drop height must be > 0 m, got {self.height}")
        if self.shape not in ("beet", "sphere"):
            raise ValueError(f"shape must be 'beet' or 'sphere', got {self.shape!r}")
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"sphere radius must be > 0 m, got {self.radius}")
        if self.orientation not in ORIENTATIONS:
            raise ValueError(f"orientation must be one of {', '.join(ORIENTATIONS)}, got {self.orientation!r}")
        Interaction(self.restitution, self.static_friction, self.rolling_friction)  # validates


@dataclass(frozen=True)
class DropResult:
    """Responses of one drop (SI: m, m/s, s, N)."""

    height: float             # H0 [m]
    rebound_height: float     # H1, max lowest-point height after the first impact [m]
    restitution_eq1: float    # √(H1/H0), paper Eq. 1
    impact_speed: float       # −v_z of the centre of mass just before contact [m/s]
    rebound_speed: float      # v_z of the centre of mass at separation [m/s]
    contact_duration: float   # first contact to separation [s]
    peak_overlap: float       # [m]
    peak_normal_force: float  # largest downward force of the body on the plate [N]
    peak_contacts: int        # most element–plate contacts at one step during the impact
    dt: float                 # time step used [s]
    seed: int
    sim_time: float           # simulated time [s]


def body_template(p: DropParams):
    if p.shape == "sphere":
        return sphere_template(p.radius, BEET.density, material="beet")
    from beetdem.geometry import representative_beet_template
    return representative_beet_template()


def uniform_random_quaternion(seed: int) -> np.ndarray:
    """A unit quaternion (w, x, y, z) uniformly distributed over SO(3) (Haar measure).

    Shoemake (1992), "Uniform random rotations", Graphics Gems III: with u₁, u₂, u₃
    ~ U[0, 1) from ``numpy.random.default_rng(seed)``,
    q = (√u₁ cos 2πu₃, √(1−u₁) sin 2πu₂, √(1−u₁) cos 2πu₂, √u₁ sin 2πu₃).
    """
    u1, u2, u3 = np.random.default_rng(int(seed)).random(3)
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    return np.array([b * math.cos(2 * math.pi * u3), a * math.sin(2 * math.pi * u2),
                     a * math.cos(2 * math.pi * u2), b * math.sin(2 * math.pi * u3)])


def volume_equivalent_radius(template) -> float:
    """Radius [m] of the sphere of the template's volume, (3 m / (4 π ρ))^(1/3) with ρ = BEET.density."""
    return (3.0 * template.mass / (4.0 * math.pi * BEET.density)) ** (1.0 / 3.0)


def initial_orientation(p: DropParams) -> np.ndarray:
    if p.orientation == "uniform":
        return uniform_random_quaternion(p.seed)
    return perturbed_orientation(_BASE[p.orientation], p.seed, math.radians(p.orientation_sigma_deg))


def build_scene(p: DropParams) -> Scene:
    """The plate z = 0 (steel plane) and the body at rest, lowest point at z = H0."""
    interactions = {("beet", "beet"): BEET_BEET,
                    ("beet", "steel"): Interaction(p.restitution, p.static_friction,
                                                   p.rolling_friction)}
    scene = Scene(materials={"beet": BEET, "steel": STEEL}, interactions=interactions)
    template = body_template(p)
    quat = initial_orientation(p)
    z_com = p.height - lowest_point_offset(template, quat)
    scene.add_body(template, (0.0, 0.0, z_com), quat)
    scene.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), name="plate"))
    return scene


TRACE_CHUNK = 2000
"""Steps per :meth:`Simulation.trace` call (the run overshoots its stop by less than this)."""


class ImpactTracker:
    """The impact and rebound state machine, fed with the body's per-step trace
    (:mod:`beetdem.engine.probe`: the state at the end of every step)."""

    def __init__(self):
        self.state = "fall"
        self.prev_vz = 0.0
        self.impact_speed = self.rebound_speed = math.nan
        self.t_contact = self.t_sep = math.nan
        self.peak_overlap = self.peak_force = 0.0
        self.peak_contacts = 0
        self.max_height = -math.inf
        self.stop_time = math.nan

    def update(self, t, vz, contacts, overlap, force_z, lowest) -> None:
        """One step: time [s], v_z of the centre of mass [m/s], element–plate contacts,
        largest overlap [m], plate force on the body along z [N], lowest-point height [m]."""
        touching = contacts > 0
        if self.state == "fall":
            if touching:
                self.state, self.t_contact, self.impact_speed = "impact", t, -self.prev_vz
        elif self.state == "impact":
            if not touching and vz > 0:
                self.state, self.t_sep, self.rebound_speed = "flight", t, vz
                self.max_height = -math.inf
        elif self.state == "flight":
            if touching:
                self.state = "done" if vz <= 0 else "impact"
        if self.state == "impact":
            self.peak_force = max(self.peak_force, force_z)
            self.peak_overlap = max(self.peak_overlap, overlap)
            self.peak_contacts = max(self.peak_contacts, int(contacts))
        if self.state == "flight":
            self.max_height = max(self.max_height, lowest)
        self.prev_vz = vz
        if self.state == "done":
            self.stop_time = t

    def feed(self, rows) -> bool:
        """Update with trace rows in order until done; True once done."""
        c = {name: k for k, name in enumerate(TRACE_COLUMNS)}
        cols = (c["time"], c["vz"], c["wall_contacts"], c["max_wall_overlap"], c["wall_fz"],
                c["lowest_z"])
        for row in rows[:, cols].tolist():
            self.update(*row)
            if self.state == "done":
                return True
        return False

    def done(self) -> bool:
        return self.state == "done"


PHASE = "fall, impact and rebound flight"
"""The drop's one phase; its stop rule is the next contact that begins moving down."""


def run_drop(p: DropParams = DropParams()) -> DropResult:
    """Run one drop; RuntimeError if the body never rebounds and comes down again in time."""
    sim = Simulation(build_scene(p), dt=p.dt, dt_fraction=p.dt_fraction, threads=1)
    tracker = ImpactTracker()
    n_max = int(round(p.max_duration / sim.dt))
    while not tracker.done():
        if sim.step_count >= n_max:
            raise RuntimeError(f"phase {PHASE!r}: stop rule did not fire within "
                               f"{p.max_duration} s (t = {sim.time:.4g} s)")
        tracker.feed(sim.trace(min(TRACE_CHUNK, n_max - sim.step_count)))
    h1 = tracker.max_height
    return DropResult(height=p.height, rebound_height=h1, restitution_eq1=math.sqrt(max(h1, 0.0) / p.height),
                      impact_speed=tracker.impact_speed, rebound_speed=tracker.rebound_speed,
                      contact_duration=tracker.t_sep - tracker.t_contact,
                      peak_overlap=tracker.peak_overlap, peak_normal_force=tracker.peak_force,
                      peak_contacts=tracker.peak_contacts,
                      dt=sim.dt, seed=p.seed, sim_time=tracker.stop_time)


def run_drop_replicates(p: DropParams, n: int):
    """(results, Summary of rebound_height) over n seeded replicates, run in this process
    (``beetdem.calibrate.runner.run_many`` runs them in parallel)."""
    results = [run_drop(q) for q in replicate_params(p, n)]
    return results, summarise(results, "rebound_height")
