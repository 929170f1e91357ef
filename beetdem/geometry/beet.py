"""A deterministic, parametric representative sugar-beet root mesh.

The root is a body of revolution with a slightly elliptic cross-section: along
its axis x = s·L (s = 0 at the crown, s = 1 at the tail tip) the half-width and
half-thickness are (W/2)·g(s) and (T/2)·g(s) with the profile

    g(s) = (s/s_m)^a · ((1 − s)/(1 − s_m))^b,   s_m = a/(a + b),   max g = g(s_m) = 1,

a bulbous, blunt crown (a < 1) tapering to a slender tail (b > 1).  An optional
bend moves the cross-sections sideways by bend·L·s² (the tail curls towards +y).

Default (the paper's representative sample, Section 2.1.1): maximum diameter
W = 133.21 mm and sphericity index (L·W·T)^{1/3}/L = 0.88, which with T/W fixed
gives L = √(W·T/0.88³) ≈ 156 mm, inside the paper's 150–260 mm.  The mass that
follows at 1100 kg/m³ is larger than the paper's 500–610 g; see the section
"Representative beet geometry" of reference/paper/NOTES.md for why the default
keeps the diameter and sphericity and not the mass.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import trimesh

from beetdem.materials import BEET

PAPER_MAX_DIAMETER = 0.13321
"""Maximum diameter of the representative sample [m] (paper Section 2.1.1)."""
PAPER_SPHERICITY_INDEX = 0.88
"""Sphericity index of the representative sample [-] (paper Section 2.1.1)."""


@dataclass(frozen=True)
class BeetShape:
    """Parameters of the parametric root (SI units).

    length [m] along the axis; width [m] maximum diameter; thickness_ratio T/W;
    crown_exponent a; tail_exponent b; bend lateral tail offset / length;
    n_around, n_axial mesh resolution.
    """

    length: float
    width: float
    thickness_ratio: float = 0.92
    crown_exponent: float = 0.6
    tail_exponent: float = 1.4
    bend: float = 0.0
    n_around: int = 48
    n_axial: int = 40

    def __post_init__(self) -> None:
        for name in ("length", "width"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"beet {name} must be > 0 m, got {value}")
        if not (0 < self.thickness_ratio <= 1):
            raise ValueError(f"beet thickness_ratio T/W must lie in (0, 1], got {self.thickness_ratio}")
        if not (self.crown_exponent > 0 and self.tail_exponent > 0):
            raise ValueError(f"beet profile exponents must be > 0, got a={self.crown_exponent}, "
                             f"b={self.tail_exponent}")
        if not np.isfinite(self.bend) or abs(self.bend) > 0.5:
            raise ValueError(f"beet bend must lie in [-0.5, 0.5], got {self.bend}")
        if self.n_around < 8 or self.n_axial < 8:
            raise ValueError(f"beet mesh needs n_around, n_axial >= 8, got {self.n_around}, {self.n_axial}")

    @property
    def thickness(self) -> float:
        return self.width * self.thickness_ratio


def _stations(shape: BeetShape) -> np.ndarray:
    """Interior axial stations s in (0, 1), cosine-spaced, including s_m."""
    a, b = shape.crown_exponent, shape.tail_exponent
    s = 0.5 * (1 - np.cos(np.pi * np.arange(1, shape.n_axial) / shape.n_axial))
    s = np.union1d(s, [a / (a + b)])
    return s[(s > 0) & (s < 1)]


def profile(s, shape: BeetShape) -> np.ndarray:
    """g(s) of the module docstring, max 1 at s_m = a/(a + b)."""
    a, b = shape.crown_exponent, shape.tail_exponent
    sm = a / (a + b)
    s = np.asarray(s, float)
    return (s / sm) ** a * ((1 - s) / (1 - sm)) ** b


def beet_mesh(shape: BeetShape) -> trimesh.Trimesh:
    """Closed, outward-oriented triangle mesh of the root (crown at x = 0, tail at x = L)."""
    s = _stations(shape)
    g = profile(s, shape)
    theta = 2 * np.pi * np.arange(shape.n_around) / shape.n_around
    x = np.repeat(s * shape.length, shape.n_around)
    y = (0.5 * shape.width * g[:, None] * np.cos(theta)[None, :]).ravel()
    z = (0.5 * shape.thickness * g[:, None] * np.sin(theta)[None, :]).ravel()
    y = y + np.repeat(shape.bend * shape.length * s**2, shape.n_around)
    ring = np.stack([x, y, z], axis=1)
    crown = np.array([[0.0, 0.0, 0.0]])
    tail = np.array([[shape.length, shape.bend * shape.length, 0.0]])
    vertices = np.vstack([ring, crown, tail])
    n, m = len(s), shape.n_around
    ic, it = n * m, n * m + 1
    faces = []
    k = np.arange(m)
    k1 = (k + 1) % m
    faces.append(np.stack([np.full(m, ic), k1, k], axis=1))           # crown cap, normals to −x
    for i in range(n - 1):
        a0, b0 = i * m + k, i * m + k1
        a1, b1 = (i + 1) * m + k, (i + 1) * m + k1
        faces.append(np.stack([a0, b0, b1], axis=1))
        faces.append(np.stack([a0, b1, a1], axis=1))
    last = (n - 1) * m
    faces.append(np.stack([np.full(m, it), last + k, last + k1], axis=1))  # tail cap
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.vstack(faces), process=False)
    if mesh.volume < 0:  # pragma: no cover - construction is outward by design
        mesh.invert()
    return mesh


def default_shape() -> BeetShape:
    """The paper's representative sample: W = 133.21 mm, (LWT)^{1/3}/L = 0.88."""
    base = BeetShape(length=1.0, width=PAPER_MAX_DIAMETER)
    length = np.sqrt(base.width * base.thickness / PAPER_SPHERICITY_INDEX**3)
    return replace(base, length=float(length))


def representative_shape(length: float | None = None, diameter: float | None = None,
                         mass: float | None = None, density: float = BEET.density,
                         **overrides) -> BeetShape:
    """Default shape resized by any two of length [m], diameter [m], target mass [kg].

    One figure given: the default is scaled uniformly (its sphericity index is
    kept).  Two given: length and diameter set directly, or the third solved from
    mass = ρ·c·L·W·T (c the volume coefficient of the discretised profile, exact
    for the mesh since scaling an axis scales its volume).  All three: error.
    ``overrides`` replace other :class:`BeetShape` fields (e.g. ``bend``).
    """
    given = {k: v for k, v in (("length", length), ("diameter", diameter), ("mass", mass)) if v is not None}
    for name, value in given.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"beet {name} must be > 0, got {value}")
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    if len(given) == 3:
        raise ValueError("give at most two of length, diameter and mass (the third follows)")
    shape = replace(default_shape(), **overrides)
    L0, W0 = shape.length, shape.width
    coeff = beet_mesh(replace(shape, length=1.0, width=1.0)).volume / shape.thickness_ratio
    if mass is None:
        if length is not None and diameter is not None:
            return replace(shape, length=length, width=diameter)
        if length is not None:
            return replace(shape, length=length, width=W0 * length / L0)
        if diameter is not None:
            return replace(shape, length=L0 * diameter / W0, width=diameter)
        return shape
    volume = mass / density
    tau = shape.thickness_ratio
    if length is not None:
        return replace(shape, length=length, width=float(np.sqrt(volume / (coeff * tau * length))))
    if diameter is not None:
        return replace(shape, length=float(volume / (coeff * tau * diameter**2)), width=diameter)
    k = (volume / (coeff * tau * L0 * W0 * W0)) ** (1 / 3)
    return replace(shape, length=L0 * k, width=W0 * k)


def representative_beet_mesh(**kwargs) -> trimesh.Trimesh:
    """Mesh of :func:`representative_shape` (same keyword arguments), in metres."""
    return beet_mesh(representative_shape(**kwargs))
