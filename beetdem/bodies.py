"""Rigid-body templates: one or more element spheres fixed in a body frame.

A single sphere is a one-element body, a beet a 14-element clump, the paper's two
bonded beets one 28-element body.  The body frame is the principal frame: the
centre of mass at the origin and the axes along the principal axes of inertia,
as EDEM requires of multi-sphere templates.  The engine integrates the pose
(position of the centre of mass, unit quaternion) of each body.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class BodyTemplate:
    """Element spheres of a rigid body, in its principal frame (SI units).

    offsets  (k, 3) element centres in the body frame [m]
    radii    (k,)   element radii [m]
    mass     body mass [kg]
    inertia  (3,)   principal moments of inertia about the centre of mass [kg m²]
    material name of the body's :class:`beetdem.materials.Material`
    """

    offsets: np.ndarray
    radii: np.ndarray
    mass: float
    inertia: np.ndarray
    material: str = "beet"
    name: str = ""
    metadata: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        offsets = np.ascontiguousarray(self.offsets, dtype=np.float64).reshape(-1, 3)
        radii = np.ascontiguousarray(self.radii, dtype=np.float64).reshape(-1)
        inertia = np.ascontiguousarray(self.inertia, dtype=np.float64).reshape(-1)
        label = self.name or "body template"
        if offsets.shape[0] == 0:
            raise ValueError(f"{label}: a body needs at least one element sphere")
        if radii.shape[0] != offsets.shape[0]:
            raise ValueError(f"{label}: {offsets.shape[0]} offsets but {radii.shape[0]} radii")
        if not (np.all(np.isfinite(offsets)) and np.all(np.isfinite(radii))):
            raise ValueError(f"{label}: element offsets and radii must be finite (got NaN/inf)")
        if np.any(radii <= 0):
            raise ValueError(f"{label}: element radii must be > 0 m, got min {radii.min()}")
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"{label}: mass must be > 0 kg, got {self.mass}")
        if inertia.shape != (3,) or not np.all(np.isfinite(inertia)) or np.any(inertia <= 0):
            raise ValueError(f"{label}: principal inertia must be three positive numbers, got {inertia}")
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "radii", radii)
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "mass", float(self.mass))

    @property
    def n_elements(self) -> int:
        return int(self.radii.shape[0])

    @property
    def bounding_radius(self) -> float:
        """Largest distance from the centre of mass to an element surface [m]."""
        return float(np.max(np.linalg.norm(self.offsets, axis=1) + self.radii))


def sphere_template(radius: float, density: float, material: str = "beet") -> BodyTemplate:
    """A solid sphere: m = 4/3 π r³ ρ, I = 2/5 m r²."""
    if not (radius > 0):
        raise ValueError(f"sphere radius must be > 0 m, got {radius}")
    if not (density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    mass = 4.0 / 3.0 * np.pi * radius**3 * density
    moment = 0.4 * mass * radius**2
    return BodyTemplate(offsets=np.zeros((1, 3)), radii=np.array([radius]), mass=mass,
                        inertia=np.full(3, moment), material=material, name=f"sphere r={radius:g} m")
