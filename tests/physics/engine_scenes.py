"""Tiny scene factories for the engine's physics tests (tests/physics/test_engine_*.py).

Materials are the paper's Table 1 (beet G = 3 MPa, ν = 0.4, ρ = 1100 kg/m³; Q235 steel
G = 77 GPa, ν = 0.3); interaction parameters are set per test.  SI units throughout.
Multi-sphere templates here are made of *non-overlapping* spheres, so their mass
properties are exact sums (parallel-axis theorem), not an approximation of a union.
"""

from __future__ import annotations

import math

import numpy as np

from beetdem.bodies import BodyTemplate, sphere_template
from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.materials import BEET, STEEL, Interaction
from tests.physics import reference_solutions as rs

RADIUS = 0.04
"""Element radius [m] of the test spheres (a beet-sized element, Section 2.1.2)."""
G_STEEL = STEEL.shear_modulus
E_BEET_STEEL = rs.effective_youngs_modulus(BEET.shear_modulus, BEET.poisson_ratio,
                                           STEEL.shear_modulus, STEEL.poisson_ratio)
G_BEET_STEEL = rs.effective_shear_modulus(BEET.shear_modulus, BEET.poisson_ratio,
                                          STEEL.shear_modulus, STEEL.poisson_ratio)
E_BEET_BEET = rs.effective_youngs_modulus(BEET.shear_modulus, BEET.poisson_ratio,
                                          BEET.shear_modulus, BEET.poisson_ratio)


def interactions(restitution=0.5, mu_s=0.5, mu_r=0.0, model="none") -> dict:
    """The same :class:`Interaction` for beet–beet and beet–steel."""
    inter = Interaction(restitution, mu_s, mu_r, model)
    return {("beet", "beet"): inter, ("beet", "steel"): inter}


def scene(gravity=(0.0, 0.0, -9.81), **inter) -> Scene:
    """An empty scene with Table 1 materials and :func:`interactions` (``inter`` keywords)."""
    return Scene(interactions=interactions(**inter), gravity=tuple(gravity))


def sphere(radius=RADIUS) -> BodyTemplate:
    """A solid beet sphere: m = 4/3 π r³ ρ, I = 2/5 m r²."""
    return sphere_template(radius, BEET.density)


def clump_template(offsets, radii, name="clump") -> BodyTemplate:
    """Rigid body of non-overlapping beet spheres, moved to its principal frame.

    Mass m = Σ mi; centre of mass Σ mi xi / m; inertia tensor Σ [2/5 mi ri² 1 + mi (|d|² 1 − d dᵀ)]
    (parallel-axis theorem, d = xi − c); offsets rotated onto its eigenvectors."""
    offsets = np.asarray(offsets, dtype=float)
    radii = np.asarray(radii, dtype=float)
    for a in range(len(radii)):
        for b in range(a):
            if np.linalg.norm(offsets[a] - offsets[b]) < radii[a] + radii[b]:
                raise ValueError(f"elements {a} and {b} overlap: the exact mass sum would not hold")
    masses = 4.0 / 3.0 * math.pi * radii**3 * BEET.density
    com = masses @ offsets / masses.sum()
    d = offsets - com
    tensor = np.zeros((3, 3))
    for mi, ri, di in zip(masses, radii, d):
        tensor += 0.4 * mi * ri**2 * np.eye(3) + mi * (di @ di * np.eye(3) - np.outer(di, di))
    moments, axes = np.linalg.eigh(tensor)
    if np.linalg.det(axes) < 0:
        axes[:, 0] *= -1.0
    return BodyTemplate(offsets=d @ axes, radii=radii, mass=float(masses.sum()), inertia=moments,
                        material="beet", name=name)


def square_block(radius=RADIUS) -> BodyTemplate:
    """Four equal spheres touching in a square (centres at (±r, ±r, 0)): the sliding block.

    Its lowest points are the four sphere bottoms, all at z = −r in the body frame."""
    r = radius * 1.0000001  # a hair apart so the exact mass sum holds
    return clump_template([[r, r, 0], [-r, r, 0], [-r, -r, 0], [r, -r, 0]], [radius] * 4,
                          name="square block")


def asymmetric_clump() -> BodyTemplate:
    """Three unequal spheres in a scalene triangle plus one above: I1 < I2 < I3 all distinct."""
    return clump_template([[0.0, 0.0, 0.0], [0.09, 0.0, 0.0], [0.02, 0.08, 0.0], [0.03, 0.03, 0.07]],
                          [0.04, 0.03, 0.035, 0.025], name="asymmetric clump")


def equilibrium_overlap(load, radius=RADIUS, e_star=E_BEET_STEEL) -> float:
    """Static Hertz overlap [m] of a sphere on a rigid plane under ``load`` [N]:
    δ = (F / (4/3 E* √R))^{2/3}."""
    return (load / (4.0 / 3.0 * e_star * math.sqrt(radius))) ** (2.0 / 3.0)


def run_recording(sim: Simulation, duration: float, quantity, every: int = 1) -> np.ndarray:
    """Run ``sim`` for ``duration`` [s] and return ``quantity(sim)`` sampled every ``every`` steps."""
    rows = []

    class _Recorder:
        def __call__(self, s):
            rows.append(np.array(quantity(s), dtype=float))

    recorder = _Recorder()
    recorder.every = int(every)
    sim.run(duration, observers=[recorder])
    return np.array(rows)


def wall_contact_totals(sim: Simulation) -> tuple[int, float, float]:
    """(number of element–wall contacts, largest wall overlap [m], |total wall force| [N])."""
    rep = sim.contact_report()
    n = len(rep["wall_element"])
    overlap = float(rep["wall_overlap"].max()) if n else 0.0
    force = float(np.linalg.norm(rep["wall_force"].sum(axis=0))) if n else 0.0
    return n, overlap, force


def body_omega_in_body_frame(sim: Simulation, b: int = 0) -> np.ndarray:
    """Angular velocity of body ``b`` in its principal frame [rad/s]: Rᵀ ω_world."""
    return rs.quat_to_matrix(sim.quat[b]).T @ sim.omega[b]


def matrix_to_quat(rot) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (Shepperd's method)."""
    m = np.asarray(rot, dtype=float)
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def clump_as_built(offsets, radii):
    """(template, orientation, centre of mass) placing :func:`clump_template`'s principal-frame
    body so that its elements sit exactly at ``offsets`` [m] (the frame they were given in)."""
    tpl = clump_template(offsets, radii)
    offsets = np.asarray(offsets, dtype=float)
    masses = np.asarray(radii, dtype=float) ** 3
    com = masses @ offsets / masses.sum()
    # world = R · body: solve R from body offsets to built offsets (exact for a rigid layout)
    u, _, vt = np.linalg.svd((offsets - com).T @ tpl.offsets)
    rot = u @ vt
    if np.linalg.det(rot) < 0:
        raise ValueError("clump layout is planar-degenerate; cannot recover its orientation")
    return tpl, matrix_to_quat(rot), com


def resting_tripod(radius=0.03):
    """Clump resting on three equal spheres (centres in the plane z = radius, a scalene
    triangle) with a fourth, smaller sphere above and off-centre: its centre of mass lies
    inside the triangle but on no symmetry axis.  Returns (template, orientation, centre of
    mass) for the body standing on the plane z = 0 without overlap."""
    layout = [[0.0, 0.0, radius], [0.10, 0.0, radius], [0.03, 0.085, radius], [0.05, 0.03, radius + 0.055]]
    return clump_as_built(layout, [radius, radius, radius, 0.025])
