"""Helpers shared by the virtual bench tests: orientations, lowest points, phases, stop rules.

Everything here is plain numpy on top of the engine's public state arrays
(``Simulation.pos``, ``quat``, ``vel``, ``omega``, ``elem_pos``, ``elem_radius``,
``slot_n``, ``slot_delta``, ``slot_wall``); SI units throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Callable

import numpy as np

from beetdem.engine import fdot

__all__ = [
    "Phase", "PhaseRecord", "run_phases", "perturbed_orientation", "quat_multiply",
    "quat_from_axis_angle", "rotate", "lowest_point_offset", "lowest_point_height",
    "body_wall_overlap", "kinetic_energy_below", "summarise", "Summary", "root_diameter",
    "stable_flank_lengths", "TOE_DIAMETERS", "APEX_DIAMETERS",
]

TOE_DIAMETERS = 1.5
"""Lowest level of a pile's stable inclined region, in root diameters above the floor: above
the one-root-high apron of rolled-out roots (reference/paper/NOTES.md, "Why the angle grows
with the pile"; :func:`beetdem.measure.profile.stable_window`)."""
APEX_DIAMETERS = 1.0
"""Top root diameter of a pile: its rounded apex, left out of the stable inclined region."""


def root_diameter(template, density: float) -> float:
    """Equivalent-volume diameter of a root [m]: (6 m / (π ρ))^(1/3), m [kg] the template's
    mass and ρ [kg/m³] its density."""
    if not (template.mass > 0 and density > 0):
        raise ValueError(f"need a positive mass and density; got {template.mass!r}, {density!r}")
    return float((6.0 * template.mass / (math.pi * density)) ** (1.0 / 3.0))


def stable_flank_lengths(template, density: float, toe_diameters: float,
                         apex_diameters: float) -> tuple[float, float]:
    """(toe height, apex depth) [m] of the stable inclined region of a pile of these roots:
    ``toe_diameters`` and ``apex_diameters`` root diameters (:func:`root_diameter`)."""
    d = root_diameter(template, density)
    return toe_diameters * d, apex_diameters * d


# ---- orientations --------------------------------------------------------------------------
def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product a ⊗ b of unit quaternions (w, x, y, z): rotation b, then a."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def quat_from_axis_angle(axis, angle: float) -> np.ndarray:
    """Unit quaternion of a rotation by ``angle`` [rad] about ``axis``."""
    axis = np.asarray(axis, float)
    n = fdot.norm(axis)
    if n == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    half = 0.5 * angle
    return np.concatenate([[math.cos(half)], math.sin(half) * axis / n])


def rotate(quat, vectors) -> np.ndarray:
    """Rotate body-frame ``vectors`` (n, 3) by the unit quaternion ``quat`` (w, x, y, z)."""
    w, x, y, z = np.asarray(quat, float) / fdot.norm(np.asarray(quat, float))
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    v = np.asarray(vectors, float)   # (R·vᵢ)ⱼ with fdot.dot: the same rounding on every CPU
    return np.array([[fdot.dot(row, r) for r in rot] for row in v.reshape(-1, 3)]).reshape(v.shape)


def perturbed_orientation(base, seed: int, sigma: float) -> np.ndarray:
    """A seeded random perturbation of the orientation ``base`` (w, x, y, z).

    The perturbation is a rotation by the vector φ = σ·z, z ~ N(0, I₃) drawn by
    ``numpy.random.default_rng(seed)`` (an isotropic Gaussian rotation vector:
    uniformly distributed axis, angle |φ| with a Maxwell distribution of scale
    σ [rad]), applied in the world frame after ``base``.  ``sigma = 0`` returns
    ``base`` whatever the seed.
    """
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"orientation perturbation sigma must be >= 0 rad, got {sigma}")
    base = np.asarray(base, float)
    base = base / fdot.norm(base)
    if sigma == 0.0:
        return base
    phi = sigma * np.random.default_rng(int(seed)).standard_normal(3)
    return quat_multiply(quat_from_axis_angle(phi, fdot.norm(phi)), base)


# ---- lowest points -------------------------------------------------------------------------
def lowest_point_offset(template, quat, direction=(0.0, 0.0, 1.0)) -> float:
    """min over elements of (R·cᵢ)·n − rᵢ: how far the body's lowest surface point lies
    below its centre of mass along the unit ``direction`` n (negative number) [m]."""
    n = np.asarray(direction, float)
    n = n / fdot.norm(n)
    centres = rotate(quat, template.offsets)
    return float(np.min(centres @ n - template.radii))


def lowest_point_height(sim, body: int = 0, point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0)) -> float:
    """Height [m] of the body's lowest surface point above the plane (``point``, ``normal``):
    minᵢ ((xᵢ − p)·n − rᵢ) over the body's element spheres (exact for a union of spheres)."""
    a, b = sim.body_elem_start[body], sim.body_elem_start[body + 1]
    n = np.asarray(normal, float)
    n = n / fdot.norm(n)
    return float(np.min((sim.elem_pos[a:b] - np.asarray(point, float)) @ n - sim.elem_radius[a:b]))


def body_wall_overlap(sim, body: int = 0) -> float:
    """Largest overlap [m] between the body's elements and any wall (0 when none touches)."""
    a, b = sim.body_elem_start[body], sim.body_elem_start[body + 1]
    n = sim.slot_n[a:b]
    if not np.any(n):
        return 0.0
    occupied = np.arange(sim.slot_delta.shape[1])[None, :] < n[:, None]
    return float(max(0.0, sim.slot_delta[a:b][occupied].max()))


# ---- phases and stop rules -----------------------------------------------------------------
@dataclass(frozen=True)
class Phase:
    """One declared phase of an experiment: run until ``stop(sim)`` is true (checked every
    ``check_every`` steps) but at most ``max_duration`` [s]; with ``stop=None`` run exactly
    ``max_duration``.  ``required``: a phase that hits ``max_duration`` without its stop
    rule firing is an error (the experiment did not do what it declares)."""

    name: str
    max_duration: float
    stop: Callable | None = None
    check_every: int = 50
    required: bool = True
    observers: tuple = ()


@dataclass(frozen=True)
class PhaseRecord:
    name: str
    reason: str      # "time" | "stopped"
    start_time: float
    end_time: float
    steps: int


def run_phases(sim, phases) -> list[PhaseRecord]:
    """Run the phases in order; RuntimeError if a required stop rule never fires."""
    records = []
    for phase in phases:
        t0 = sim.time
        if phase.stop is None:
            res = sim.run(phase.max_duration, observers=phase.observers)
        else:
            res = sim.run(stop=phase.stop, max_duration=phase.max_duration,
                          check_every=phase.check_every, observers=phase.observers)
            if phase.required and res.reason != "stopped":
                raise RuntimeError(f"phase {phase.name!r}: stop rule did not fire within "
                                   f"{phase.max_duration} s (t = {sim.time:.4g} s)")
        records.append(PhaseRecord(phase.name, res.reason, t0, sim.time, res.steps))
    return records


def kinetic_energy_below(threshold: float, hold: int = 1) -> Callable:
    """Stop rule: the total kinetic energy is below ``threshold`` [J] at ``hold``
    consecutive checks."""
    if not threshold > 0:
        raise ValueError(f"kinetic-energy threshold must be > 0 J, got {threshold}")
    count = [0]

    def stop(sim) -> bool:
        count[0] = count[0] + 1 if sim.kinetic_energy() < threshold else 0
        return count[0] >= hold

    return stop


# ---- replicate statistics ------------------------------------------------------------------
@dataclass(frozen=True)
class Summary:
    """Mean and sample standard deviation (ddof = 1; 0 for one run) of each numeric field
    over replicates, plus the individual values of the response."""

    n: int
    mean: dict
    std: dict
    values: tuple


def summarise(results, response: str) -> Summary:
    """Replicate statistics of a list of result dataclasses (``response`` names the main field)."""
    results = list(results)
    if not results:
        raise ValueError("no replicate results to summarise")
    mean, std = {}, {}
    for f in fields(results[0]):
        vals = [getattr(r, f.name) for r in results]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            arr = np.asarray(vals, float)
            mean[f.name] = float(arr.mean())
            std[f.name] = float(arr.std(ddof=1)) if len(arr) > 1 else 0.0
    if response not in mean:
        raise ValueError(f"response {response!r} is not a numeric field of {type(results[0]).__name__}")
    return Summary(len(results), mean, std, tuple(float(getattr(r, response)) for r in results))


_RESTING = {}   # resting_orientation's results by (elements, axis, step): every run of a sweep asks again


def resting_orientation(template, axis=(1.0, 0.0, 0.0), step_deg: float = 1.0) -> np.ndarray:
    """The rotation about the body ``axis`` (kept where it is, e.g. horizontal) that puts the
    centre of mass lowest above a horizontal plane: argmin over φ of −(lowest-point offset)
    on a ``step_deg`` grid over 360°.  This is the stable pose a body rolled about that
    axis comes to rest in; the quaternion maps the body frame to the world.  Computed once
    per template, axis and step in a process (360 rotations of the template)."""
    key = (np.asarray(template.offsets, float).tobytes(), np.asarray(template.radii, float).tobytes(),
           tuple(float(v) for v in axis), float(step_deg))
    if key not in _RESTING:
        angles = np.radians(np.arange(0.0, 360.0, step_deg))
        heights = [-lowest_point_offset(template, quat_from_axis_angle(axis, a)) for a in angles]
        _RESTING[key] = quat_from_axis_angle(axis, float(angles[int(np.argmin(heights))]))
    return _RESTING[key].copy()


def replicate_params(p, n: int) -> list:
    """n replicates of a params dataclass: seeds p.seed, p.seed + 1, …; nothing else differs."""
    if n < 1:
        raise ValueError(f"number of replicates must be >= 1, got {n}")
    return [replace(p, seed=p.seed + k) for k in range(n)]
