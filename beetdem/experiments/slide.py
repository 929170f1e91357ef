"""Tilting-plate sliding test of the two bonded beets (paper Section 2.2.1, Table 3, Eq. 2).

The 28-element bonded pair (:func:`beetdem.geometry.bonded_pair_template`) is
settled on a 300 mm × 300 mm Q235 steel plate, which then turns about one edge
at a slow constant rate; the response is the plate angle at the onset of
sliding (bench: μs = tan α, Eq. 2).

Open choices, stated (also in ``reference/paper/NOTES.md``):

* **Plate and pivot**: the plate is the square |x|, |y| ≤ 150 mm in z = 0
  (``walls.rectangle``, one two-triangle mesh); it turns about its edge
  x = −150 mm (the end that stays on the bench) with angular velocity
  (0, −ω, 0), so the x = +150 mm end rises and "downhill" is −x.
* **Body pose**: the pair's long axis (its principal x, the bonding direction)
  points down the slope, so rolling downhill would have to tip the elongated
  body end over end (the reason the paper bonded two roots); about that axis
  the pair is turned to its lowest resting pose on a horizontal plane
  (:func:`~beetdem.experiments.common.resting_orientation`, 1° grid; the
  principal frame itself is a *top-heavy* pose from which the pair rolls
  sideways off the plate with μr = 0); centre of mass above the plate centre;
  that pose perturbed by a seeded isotropic
  Gaussian rotation vector of ``orientation_sigma_deg`` per component (default
  3°), applied before placing the lowest point ``drop_gap`` above the plate.
* **Phases**: ``settle`` — on the horizontal, static plate the body drops the
  0.5 mm gap and comes to rest (stop rule: kinetic energy below
  ``settle_energy`` = 1e-5 J at 5 consecutive checks 50 steps apart, within
  ``settle_max_duration`` = 5 s); ``tilt`` — a second scene starts from the
  settled pose and velocities (the tangential springs of a body at rest on a
  horizontal plate hold next to nothing, so dropping that history is a
  negligible change) with the plate turning at ``tilt_rate`` (1°/s) from
  horizontal until sliding starts (stop rule below).
* **Onset of sliding**: the plate angle at which the centre of mass has moved
  ``slide_threshold`` = 0.5 mm *in the plane of the plate* (plate-frame x, y)
  since the tilt began, interpolated linearly between the two checks (50
  steps, 0.013° of tilt apart at the default step and rate) that bracket it.
  0.5 mm is about three times the elastic tangential creep of the Mindlin
  springs before gross slip (0.17 mm at 37°, measured),
  and small enough that the lag after slip starts — with μk = μs the body
  accelerates as g(sin α − μs cos α) ∝ t, so d = g ω t³ / (6 cos α) and
  Δα ≈ (6 d ω² cos α / g)^{1/3} — is about 0.2° at 1°/s (0.13° at 0.5°/s,
  within 0.1° of each other: tests/paper/test_beet_steel_slide.py).  The angle
  reported includes that lag.
* **Contact parameters**: e = 0.517 and μr = 0 (the paper's text), μs swept.
* **Time step**: 0.2 of the Rayleigh time (no impact is resolved here; the
  converged-step test shows halving it changes the angle by < 0.5 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import Motion, rectangle
from beetdem.experiments.common import (replicate_params, Phase, kinetic_energy_below, lowest_point_offset, perturbed_orientation,
                                        quat_from_axis_angle, resting_orientation, rotate, run_phases,
                                        summarise)
from beetdem.materials import BEET, BEET_BEET, STEEL, Interaction

__all__ = ["SlideParams", "SlideResult", "build_scene", "phases", "run_slide", "replicate_params",
           "run_slide_replicates"]

PAPER_SLIDE_RESTITUTION = 0.517
"""Section 2.2.1: 'the restitution coefficient was held at its calibrated value of 0.517'."""


@dataclass(frozen=True)
class SlideParams:
    """Tilting-plate parameters (SI; angles in rad, rates in rad/s).  Defaults: Section 2.2.1.

    static_friction        beet–steel μs (0.757, the paper's calibrated value)
    restitution            beet–steel e (0.517, the paper's setting for this test)
    rolling_friction       beet–steel μr (0, the paper's setting)
    plate_side             plate edge length [m] (0.300)
    tilt_rate              ω [rad/s] (1°/s)
    slide_threshold        in-plane displacement marking the onset [m] (0.5 mm)
    settle_max_duration    limit of the settling phase [s] (5)
    settle_energy          rest criterion of the settling phase [J] (1e-5)
    max_angle              give up (RuntimeError) if no sliding by this plate angle [rad] (70°)
    drop_gap               initial gap of the lowest point above the plate [m] (0.5 mm)
    seed, orientation_sigma_deg   orientation perturbation (see module docstring)
    dt_fraction, dt        time step (fraction of the Rayleigh time, or explicit [s])
    """

    static_friction: float = 0.757
    restitution: float = PAPER_SLIDE_RESTITUTION
    rolling_friction: float = 0.0
    plate_side: float = 0.300
    tilt_rate: float = math.radians(1.0)
    slide_threshold: float = 0.5e-3
    settle_max_duration: float = 5.0
    settle_energy: float = 1.0e-5
    max_angle: float = math.radians(70.0)
    drop_gap: float = 0.5e-3
    seed: int = 0
    orientation_sigma_deg: float = 3.0
    dt_fraction: float = 0.2
    dt: float | None = None

    def __post_init__(self):
        Interaction(self.restitution, self.static_friction, self.rolling_friction)  # validates
        for name in ("plate_side", "tilt_rate", "slide_threshold", "settle_max_duration", "settle_energy", "max_angle"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be > 0, got {v}")


@dataclass(frozen=True)
class SlideResult:
    sliding_angle: float       # plate angle at the onset of sliding [rad]
    sliding_angle_deg: float   # the same in degrees
    tan_angle: float           # tan α (Eq. 2 reads this as μs)
    settle_energy: float       # kinetic energy at the end of settling [J]
    tilt_rate: float           # [rad/s]
    dt: float
    seed: int
    sim_time: float


def pivot(p: SlideParams) -> np.ndarray:
    return np.array([-0.5 * p.plate_side, 0.0, 0.0])


def initial_orientation(p: SlideParams) -> np.ndarray:
    from beetdem.geometry import bonded_pair_template
    base = resting_orientation(bonded_pair_template(), axis=(1.0, 0.0, 0.0))
    return perturbed_orientation(base, p.seed, math.radians(p.orientation_sigma_deg))


def _scene(p: SlideParams) -> Scene:
    interactions = {("beet", "beet"): BEET_BEET,
                    ("beet", "steel"): Interaction(p.restitution, p.static_friction,
                                                   p.rolling_friction)}
    return Scene(materials={"beet": BEET, "steel": STEEL}, interactions=interactions)


def _plate(p: SlideParams, motion: Motion):
    return rectangle((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), p.plate_side,
                     p.plate_side, motion=motion, name="tilting plate")


def build_scene(p: SlideParams) -> Scene:
    """Settling scene: the static horizontal plate and the pair, lowest point ``drop_gap`` above it."""
    from beetdem.geometry import bonded_pair_template

    scene = _scene(p)
    template = bonded_pair_template()
    quat = initial_orientation(p)
    z_com = p.drop_gap - lowest_point_offset(template, quat)
    scene.add_body(template, (0.0, 0.0, z_com), quat)
    scene.add_wall(_plate(p, Motion()))
    return scene


def build_tilt_scene(p: SlideParams, position, orientation, velocity, angular_velocity) -> Scene:
    """Tilting scene: the settled pair and the plate turning about x = −side/2 from t = 0."""
    from beetdem.geometry import bonded_pair_template

    scene = _scene(p)
    scene.add_body(bonded_pair_template(), position, orientation, velocity, angular_velocity)
    scene.add_wall(_plate(p, Motion(angular_velocity=(0.0, -p.tilt_rate, 0.0),
                                    pivot=tuple(pivot(p)))))
    return scene


def plate_angle(p: SlideParams, t: float) -> float:
    """Plate angle [rad] at time t of the tilting scene."""
    return max(0.0, t) * p.tilt_rate


def in_plate_frame(p: SlideParams, x, angle: float) -> np.ndarray:
    """World point x expressed in the plate's frame (undo the tilt about the pivot)."""
    back = quat_from_axis_angle((0.0, 1.0, 0.0), angle)  # inverse of the rotation about −y
    return rotate(back, (np.asarray(x, float) - pivot(p))[None, :])[0]


class SlideDetector:
    """Stop rule of the tilt phase: in-plane displacement relative to the plate > threshold.

    The displacement that decides is computed exactly as :func:`in_plate_frame` does (its
    dot products rounded the same on every CPU); a check whose plain floating-point estimate
    is more than ``SCREEN_MARGIN`` below the threshold skips that work (its estimate is within
    about 1e-16 m of it), and the position is kept so that the check before a crossing can
    be evaluated exactly when the interpolation needs it.  So the onset angle is the one the
    exact computation at every check gives, bit for bit."""

    SCREEN_MARGIN = 1e-9   # [m]

    def __init__(self, p: SlideParams):
        self.p, self.origin, self.angle = p, None, math.nan
        self.prev = (0.0, 0.0)  # (angle, displacement or the position to compute it from)
        self._pivot = pivot(p)

    def _displacement(self, x, angle: float) -> float:
        local = in_plate_frame(self.p, x, angle)
        return float(np.hypot(*(local - self.origin)[:2]))

    def _clearly_below(self, x, angle: float) -> bool:
        c, s = math.cos(angle), math.sin(angle)   # the plate frame: undo a turn about −y
        rx, rz = x[0] - self._pivot[0], x[2] - self._pivot[2]
        dx = c * rx + s * rz - self.origin[0]
        dy = x[1] - self._pivot[1] - self.origin[1]
        return math.hypot(dx, dy) < self.p.slide_threshold - self.SCREEN_MARGIN

    def __call__(self, sim) -> bool:
        angle = plate_angle(self.p, sim.time)
        x = sim.pos[0]
        if self.origin is None:
            self.origin, self.prev = in_plate_frame(self.p, x, angle), (angle, 0.0)
            return False
        if angle > self.p.max_angle:
            raise RuntimeError(f"no sliding up to a plate angle of {math.degrees(angle):.1f}° "
                               f"(μs = {self.p.static_friction})")
        if self._clearly_below(x, angle):
            self.prev = (angle, np.array(x, dtype=float))
            return False
        d = self._displacement(x, angle)
        a0, d0 = self.prev
        if not isinstance(d0, float):
            d0 = self._displacement(d0, a0)
        self.prev = (angle, d)
        if d > self.p.slide_threshold:
            # linear interpolation between the two checks that bracket the threshold
            self.angle = a0 + (angle - a0) * (self.p.slide_threshold - d0) / (d - d0)
            return True
        return False


def phases(p: SlideParams, detector: SlideDetector) -> list[Phase]:
    """settle (on the first scene), tilt (on the second)."""
    return [Phase("settle", p.settle_max_duration,
                  stop=kinetic_energy_below(p.settle_energy, hold=5), check_every=50),
            Phase("tilt", p.max_angle / p.tilt_rate + 1.0, stop=detector, check_every=50)]


def run_slide(p: SlideParams = SlideParams()) -> SlideResult:
    """Run one tilting-plate test; RuntimeError if the body does not settle or never slides."""
    detector = SlideDetector(p)
    settle, tilt = phases(p, detector)
    sim = Simulation(build_scene(p), dt=p.dt, dt_fraction=p.dt_fraction, threads=1)
    run_phases(sim, [settle])
    ke, t_settle = sim.kinetic_energy(), sim.time
    sim = Simulation(build_tilt_scene(p, sim.pos[0], sim.quat[0], sim.vel[0], sim.omega[0]),
                     dt=sim.dt, threads=1)
    detector(sim)  # the settled position in the plate frame is the origin
    run_phases(sim, [tilt])
    a = detector.angle
    return SlideResult(sliding_angle=a, sliding_angle_deg=math.degrees(a), tan_angle=math.tan(a),
                       settle_energy=ke, tilt_rate=p.tilt_rate, dt=sim.dt, seed=p.seed,
                       sim_time=t_settle + sim.time)



def run_slide_replicates(p: SlideParams, n: int):
    """(results, Summary of sliding_angle_deg) over n seeded replicates, in this process."""
    results = [run_slide(q) for q in replicate_params(p, n)]
    return results, summarise(results, "sliding_angle_deg")
