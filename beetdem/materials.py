"""Materials (per body or wall) and interactions (per pair of materials).

Defaults are the paper's Table 1 (sugar beet root and Q235 steel).  Interaction
parameters are the ones calibrated in the paper (Section 3): beet–steel
e = 0.508, μs = 0.757, μr = 0.099 and beet–beet e = 0.534, μs = 0.728, μr = 0.080.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ROLLING_MODELS = ("cdt", "epsd", "none")
"""Rolling-friction sub-models: ``cdt`` EDEM standard / type A constant directional
torque (Sakaguchi 1993); ``epsd`` type C elastic–plastic spring–dashpot (Ai et al.
2011, LIGGGHTS ``epsd``); ``none`` no rolling resistance."""


def _require(cond: bool, message: str) -> None:
    if not cond:
        raise ValueError(message)


def _finite(name: str, value: float) -> float:
    value = float(value)
    _require(math.isfinite(value), f"{name} must be finite, got {value!r}")
    return value


@dataclass(frozen=True)
class Material:
    """Elastic solid: shear modulus G [Pa], Poisson ratio ν [-], density ρ [kg/m³]."""

    name: str
    shear_modulus: float
    poisson_ratio: float
    density: float

    def __post_init__(self) -> None:
        _require(_finite("shear_modulus", self.shear_modulus) > 0,
                 f"material {self.name!r}: shear modulus must be > 0 Pa, got {self.shear_modulus}")
        nu = _finite("poisson_ratio", self.poisson_ratio)
        _require(-1.0 < nu < 0.5, f"material {self.name!r}: Poisson ratio must lie in (-1, 0.5), got {nu}")
        _require(_finite("density", self.density) > 0,
                 f"material {self.name!r}: density must be > 0 kg/m^3, got {self.density}")

    @property
    def youngs_modulus(self) -> float:
        """E = 2G(1 + ν) [Pa]."""
        return 2.0 * self.shear_modulus * (1.0 + self.poisson_ratio)


@dataclass(frozen=True)
class Interaction:
    """Contact parameters of one pair of materials.

    restitution e in (0, 1]; static friction μs >= 0; rolling friction μr >= 0;
    ``rolling_model`` one of :data:`ROLLING_MODELS`; ``rolling_damping`` the
    viscous damping ratio of the ``epsd`` rolling dashpot (LIGGGHTS
    ``coefficientRollingViscousDamping``, ignored by ``cdt``).
    """

    restitution: float
    static_friction: float
    rolling_friction: float = 0.0
    rolling_model: str = "cdt"
    rolling_damping: float = 0.3

    def __post_init__(self) -> None:
        e = _finite("restitution", self.restitution)
        _require(0.0 < e <= 1.0, f"restitution must lie in (0, 1], got {e}")
        _require(_finite("static_friction", self.static_friction) >= 0,
                 f"static friction must be >= 0, got {self.static_friction}")
        _require(_finite("rolling_friction", self.rolling_friction) >= 0,
                 f"rolling friction must be >= 0, got {self.rolling_friction}")
        _require(self.rolling_model in ROLLING_MODELS,
                 f"rolling model must be one of {ROLLING_MODELS}, got {self.rolling_model!r}")
        _require(_finite("rolling_damping", self.rolling_damping) >= 0,
                 f"rolling damping must be >= 0, got {self.rolling_damping}")


BEET = Material("beet", shear_modulus=3.0e6, poisson_ratio=0.4, density=1100.0)
"""Sugar beet root, paper Table 1."""

STEEL = Material("steel", shear_modulus=7.7e10, poisson_ratio=0.3, density=7850.0)
"""Q235 steel plate, paper Table 1."""

BEET_STEEL = Interaction(restitution=0.508, static_friction=0.757, rolling_friction=0.099)
"""Paper's calibrated beet–steel parameters (Sections 3.1–3.3, Conclusion 2)."""

BEET_BEET = Interaction(restitution=0.534, static_friction=0.728, rolling_friction=0.080)
"""Paper's calibrated beet–beet parameters (Section 3.4.5)."""


def rayleigh_time(radius: float, material: Material) -> float:
    """Rayleigh time T_R = π R √(ρ/G) / (0.1631 ν + 0.8766) [s] (EDEM help, 'Time Step')."""
    _require(radius > 0, f"radius must be > 0 m, got {radius}")
    return (math.pi * radius * math.sqrt(material.density / material.shear_modulus)
            / (0.1631 * material.poisson_ratio + 0.8766))
