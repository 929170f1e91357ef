"""Walls (infinite-mass, infinite-radius contact partners) and their prescribed motions.

Three kinds: an infinite plane, the inside of an open cylinder, and a triangle
mesh (a finite rectangular plate is a two-triangle mesh).  Each wall has one
:class:`Motion`: a translation at constant velocity plus a rotation at constant
angular velocity about an axis through ``pivot`` (which moves with the
translation), active between ``start`` and ``stop`` [s].  Geometry is given in
the wall's reference pose at time 0 (SI units).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from beetdem.engine import fdot

WALL_PLANE, WALL_CYLINDER, WALL_MESH = 0, 1, 2
N_GEOM = 8  # plane: point(3) normal(3); cylinder: base(3) axis(3) radius height
N_MOTION = 11  # velocity(3) omega(3) pivot(3) start stop


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(3)
    n = fdot.norm(v)
    if not np.isfinite(n) or n == 0:
        raise ValueError(f"{what} must be a finite non-zero 3-vector, got {v}")
    return v / n


def _vec(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(3)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be finite, got {v}")
    return v


@dataclass(frozen=True)
class Motion:
    """Prescribed rigid motion: x(t) = pivot + T(τ) + Rot(ω̂, |ω|τ)(x0 − pivot),
    T(τ) = velocity·τ, τ = clamp(t, start, stop) − start."""

    velocity: tuple = (0.0, 0.0, 0.0)
    angular_velocity: tuple = (0.0, 0.0, 0.0)
    pivot: tuple = (0.0, 0.0, 0.0)
    start: float = 0.0
    stop: float = np.inf

    def as_row(self) -> np.ndarray:
        if not (self.stop >= self.start):
            raise ValueError(f"motion stop ({self.stop} s) must not precede start ({self.start} s)")
        return np.concatenate([_vec(self.velocity, "wall velocity"),
                               _vec(self.angular_velocity, "wall angular velocity"),
                               _vec(self.pivot, "wall pivot"), [self.start, self.stop]])


STATIC = Motion()


@dataclass(frozen=True)
class PlaneWall:
    """Infinite plane through ``point`` with unit ``normal`` (elements sit on the + side)."""

    point: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, 1.0)
    material: str = "steel"
    motion: Motion = STATIC
    name: str = "plane"

    def geometry_row(self) -> np.ndarray:
        row = np.zeros(N_GEOM)
        row[0:3] = _vec(self.point, "plane point")
        row[3:6] = _unit(self.normal, "plane normal")
        return row


@dataclass(frozen=True)
class CylinderWall:
    """Lateral surface of an open thin-walled cylinder (both sides act): axis from
    ``base`` along ``axis``, length ``height``."""

    base: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    radius: float = 0.3
    height: float = 1.0
    material: str = "steel"
    motion: Motion = STATIC
    name: str = "cylinder"

    def geometry_row(self) -> np.ndarray:
        if not (self.radius > 0 and self.height > 0):
            raise ValueError(f"cylinder radius and height must be > 0 m, got {self.radius}, {self.height}")
        row = np.zeros(N_GEOM)
        row[0:3] = _vec(self.base, "cylinder base")
        row[3:6] = _unit(self.axis, "cylinder axis")
        row[6] = self.radius
        row[7] = self.height
        return row


@dataclass(frozen=True)
class MeshWall:
    """Triangle mesh: ``vertices`` (nv, 3) [m], ``faces`` (nf, 3) vertex indices."""

    vertices: np.ndarray
    faces: np.ndarray
    material: str = "steel"
    motion: Motion = STATIC
    name: str = "mesh"
    coplanar_tolerance: float = field(default=1e-9, repr=False)

    def __post_init__(self):
        v = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        f = np.ascontiguousarray(self.faces, dtype=np.int64).reshape(-1, 3)
        if len(f) == 0 or not np.all(np.isfinite(v)):
            raise ValueError(f"mesh wall {self.name!r}: needs finite vertices and at least one face")
        if f.min() < 0 or f.max() >= len(v):
            raise ValueError(f"mesh wall {self.name!r}: face indices out of range")
        area2 = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
        if np.any(area2 <= 0):
            raise ValueError(f"mesh wall {self.name!r}: degenerate (zero-area) faces {np.where(area2 <= 0)[0][:5]}")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @classmethod
    def from_file(cls, path, scale: float = 1.0, **kw) -> "MeshWall":
        """Load STL/OBJ/PLY with trimesh; ``scale`` converts file units to metres."""
        import trimesh

        mesh = trimesh.load(path, force="mesh", process=True)
        return cls(vertices=np.asarray(mesh.vertices) * scale, faces=np.asarray(mesh.faces), **kw)


def rectangle(center, normal, u_axis, length: float, width: float, **kw) -> MeshWall:
    """A finite rectangular plate as a two-triangle mesh: ``length`` along ``u_axis``,
    ``width`` along normal × u_axis, centred on ``center`` [m]."""
    if not (length > 0 and width > 0):
        raise ValueError(f"plate length and width must be > 0 m, got {length}, {width}")
    n = _unit(normal, "plate normal")
    u = _vec(u_axis, "plate u axis")
    u = _unit(u - fdot.dot(u, n) * n, "plate u axis (not parallel to the normal)")
    w = np.cross(n, u)
    c = _vec(center, "plate centre")
    hl, hw = 0.5 * length, 0.5 * width
    verts = np.array([c - hl * u - hw * w, c + hl * u - hw * w, c + hl * u + hw * w, c - hl * u + hw * w])
    return MeshWall(vertices=verts, faces=np.array([[0, 1, 2], [0, 2, 3]]), **kw)
