"""A scene is data: materials, interactions, bodies with initial states, walls."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from beetdem.bodies import BodyTemplate
from beetdem.engine import fdot
from beetdem.materials import BEET, BEET_BEET, BEET_STEEL, STEEL, Interaction, Material


def _default_materials() -> dict[str, Material]:
    return {"beet": BEET, "steel": STEEL}


def _default_interactions() -> dict[tuple[str, str], Interaction]:
    return {("beet", "beet"): BEET_BEET, ("beet", "steel"): BEET_STEEL}


@dataclass
class BodyPlacement:
    template: BodyTemplate
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


def _vec3(v, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64).reshape(3)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be finite, got {a}")
    return a


@dataclass
class Scene:
    """Everything a simulation starts from (SI units; gravity [m/s²] along −z by default).

    ``interactions`` maps a pair of material names (either order) to an
    :class:`~beetdem.materials.Interaction`; defaults are the paper's Table 1
    materials and its calibrated beet–beet and beet–steel parameters.
    """

    materials: dict[str, Material] = field(default_factory=_default_materials)
    interactions: dict[tuple[str, str], Interaction] = field(default_factory=_default_interactions)
    gravity: tuple = (0.0, 0.0, -9.81)
    bodies: list[BodyPlacement] = field(default_factory=list)
    walls: list = field(default_factory=list)

    def add_body(self, template: BodyTemplate, position, orientation=(1.0, 0.0, 0.0, 0.0),
                 velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0)) -> int:
        """Place a body (centre of mass at ``position``, unit quaternion (w, x, y, z))."""
        if template.material not in self.materials:
            raise ValueError(f"body material {template.material!r} is not one of {sorted(self.materials)}")
        q = np.asarray(orientation, dtype=np.float64).reshape(4)
        norm = fdot.norm(q)
        if not np.isfinite(norm) or norm == 0:
            raise ValueError(f"orientation must be a finite non-zero quaternion, got {q}")
        self.bodies.append(BodyPlacement(template, _vec3(position, "body position"), q / norm,
                                         _vec3(velocity, "body velocity"),
                                         _vec3(angular_velocity, "body angular velocity")))
        return len(self.bodies) - 1

    def add_wall(self, wall) -> int:
        if wall.material not in self.materials:
            raise ValueError(f"wall material {wall.material!r} is not one of {sorted(self.materials)}")
        self.walls.append(wall)
        return len(self.walls) - 1
