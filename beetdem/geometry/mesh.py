"""Root meshes: loading, checking, the canonical principal frame, shape metrics.

Canonical body frame (the convention every clump and template in beetdem uses):

1. origin at the centre of mass of the solid (uniform density);
2. axes along the principal axes of inertia, ordered by *increasing* principal
   moment — x is the axis of least inertia, z that of greatest inertia (for an
   elongated root x is its long axis; the squat representative beet, L/W = 1.16
   with a heavy crown, has its width along x, its length along y, its
   thickness along z);
3. the signs of x and y are chosen so that the third central moment of the
   volume along each, ∫ u³ dV, is ≥ 0 (the volume is skewed towards the
   positive axis: the representative beet's slender tail points to +y);
4. z = x × y (right-handed).

Rules 2–3 fix the frame up to the symmetries of the body itself (if the body is
mirror-symmetric about a principal plane, either sign describes the same solid),
so rotating or translating an input mesh leaves its canonical mesh — and hence
its clump in the body frame — unchanged.  Bodies with two equal principal
moments (exact bodies of revolution) have no unique frame about their axis;
:func:`principal_frame` works but the orientation about that axis is arbitrary.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

SUPPORTED_SUFFIXES = (".stl", ".obj", ".ply")


class MeshError(ValueError):
    """A mesh that cannot be used as a solid (names the defect)."""


def load_mesh(path) -> trimesh.Trimesh:
    """Read an STL/OBJ/PLY file into one triangle mesh (units as stored, expected m)."""
    path = Path(path)
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise MeshError(f"{path}: unsupported mesh format {path.suffix!r}; use one of {SUPPORTED_SUFFIXES}")
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    mesh = trimesh.load(str(path), force="mesh", process=True)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"{path}: no triangles found")
    return mesh


def check_mesh(mesh: trimesh.Trimesh, repair: bool = True) -> trimesh.Trimesh:
    """A copy of ``mesh`` checked (and, with ``repair``, fixed) to be a closed solid.

    Repairs what trimesh can: merges duplicate vertices, drops degenerate and
    duplicate faces, fills small holes, makes the winding consistent and the
    normals point outwards.  Raises :class:`MeshError` naming the defect
    otherwise: non-manifold edges, holes, inconsistent winding, several bodies,
    zero volume.
    """
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError("mesh has no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshError("mesh has non-finite vertex coordinates (NaN/inf)")
    m = mesh.copy()
    m.merge_vertices()
    m.update_faces(m.nondegenerate_faces())
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    if len(m.faces) == 0:
        raise MeshError("mesh has only degenerate faces")
    edges = np.sort(m.edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts > 2):
        raise MeshError(f"mesh has {int(np.sum(counts > 2))} non-manifold edges (shared by more than two faces)")
    if not m.is_watertight and repair:
        trimesh.repair.fill_holes(m)
    if not m.is_watertight:
        n_open = int(np.sum(counts == 1))
        raise MeshError(f"mesh is not watertight: {n_open} boundary edges (holes"
                        f"{'' if repair else '; repair disabled'}{' trimesh could not fill' if repair else ''})")
    if not m.is_winding_consistent:
        if repair:
            trimesh.repair.fix_winding(m)
        if not m.is_winding_consistent:
            raise MeshError("mesh winding is inconsistent (faces not oriented alike)")
    if m.body_count > 1:
        raise MeshError(f"mesh has {m.body_count} disconnected bodies; give one solid")
    if m.volume < 0:
        if not repair:
            raise MeshError("mesh is inside out (negative volume; repair disabled)")
        trimesh.repair.fix_inversion(m)
    if not (m.volume > 0):
        raise MeshError(f"mesh encloses no volume (volume {m.volume:g} m^3)")
    return m


def mesh_sha256(mesh: trimesh.Trimesh) -> str:
    """SHA-256 of the vertex (float64) and face (int64) arrays."""
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype="<f8").tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype="<i8").tobytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class PrincipalFrame:
    """Canonical body frame of a solid: ``body = rotation @ (point - centre)``.

    centre   (3,) centre of mass in input coordinates [m]
    rotation (3, 3) rows are the body axes in input coordinates (proper rotation)
    moments  (3,) principal moments of inertia per unit density, ascending [m⁵]
    """

    centre: np.ndarray
    rotation: np.ndarray
    moments: np.ndarray

    def to_body(self, points) -> np.ndarray:
        return (np.asarray(points, float) - self.centre) @ self.rotation.T

    def to_input(self, points) -> np.ndarray:
        return np.asarray(points, float) @ self.rotation + self.centre


def third_moments(vertices: np.ndarray, faces: np.ndarray, origin, axes) -> np.ndarray:
    """∫ (e·(p − origin))³ dV over the solid for each row e of ``axes`` [m⁶].

    Sum over the signed tetrahedra (origin, a, b, c) of (V/20)·h₃(u_a, u_b, u_c),
    h₃ the complete homogeneous symmetric polynomial of degree 3 (exact for a
    linear u on a tetrahedron; ∫ λ^α dV = V·3!·α!/(3 + |α|)!).
    """
    tri = np.asarray(vertices, float)[np.asarray(faces)] - np.asarray(origin, float)
    vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    out = []
    for e in np.atleast_2d(axes):
        u = tri @ e
        a, b, c = u[:, 0], u[:, 1], u[:, 2]
        h3 = (a**3 + b**3 + c**3 + a * a * (b + c) + b * b * (a + c) + c * c * (a + b) + a * b * c)
        out.append(np.sum(vol * h3) / 20.0)
    return np.array(out)


def canonical_axes(inertia: np.ndarray, skew) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (rows = axes) and ascending moments from an inertia tensor.

    ``skew(axes)`` returns the third central moments along the given axes; x and y
    are flipped where it is negative, z = x × y (module docstring, rules 2–4).
    """
    moments, vecs = np.linalg.eigh(0.5 * (inertia + inertia.T))
    axes = vecs.T.copy()
    s = skew(axes[:2])
    for k in range(2):
        if s[k] < 0:
            axes[k] = -axes[k]
    axes[2] = np.cross(axes[0], axes[1])
    return axes, moments


def principal_frame(mesh: trimesh.Trimesh) -> PrincipalFrame:
    """Canonical body frame of a checked mesh (uniform density), see module docstring."""
    props = mesh.mass_properties  # density 1 by default
    centre = np.asarray(props["center_mass"], float)
    inertia = np.asarray(props["inertia"], float) / float(props["density"])
    rotation, moments = canonical_axes(
        inertia, lambda axes: third_moments(mesh.vertices, mesh.faces, centre, axes))
    return PrincipalFrame(centre=centre, rotation=rotation, moments=moments)


def to_principal_frame(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, PrincipalFrame]:
    """The mesh moved to its canonical body frame, and that frame."""
    frame = principal_frame(mesh)
    body = trimesh.Trimesh(vertices=frame.to_body(mesh.vertices), faces=np.array(mesh.faces), process=False)
    return body, frame


def principal_dimensions(points: np.ndarray) -> np.ndarray:
    """Extents of a body-frame point set along x, y, z [m]."""
    points = np.asarray(points, float)
    return points.max(axis=0) - points.min(axis=0)


def wadell_sphericity(volume: float, area: float) -> float:
    """Wadell (1935): ψ = π^{1/3} (6V)^{2/3} / A, surface of the equal-volume sphere over A."""
    return float(np.pi ** (1 / 3) * (6 * volume) ** (2 / 3) / area)


def sphericity_index(dimensions) -> float:
    """Geometric-mean sphericity Φ = (L·W·T)^{1/3} / L (Mohsenin 1986), L the largest."""
    d = np.sort(np.asarray(dimensions, float))[::-1]
    return float(np.prod(d) ** (1 / 3) / d[0])


@dataclass(frozen=True)
class ShapeMetrics:
    """Size and shape of a solid (SI units); L ≥ W ≥ T the principal-frame extents."""

    volume: float
    area: float
    length: float
    width: float
    thickness: float
    wadell_sphericity: float
    sphericity_index: float
    mass: float
    density: float

    def as_dict(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items()}


def shape_metrics(mesh: trimesh.Trimesh, density: float) -> ShapeMetrics:
    """Volume, area, principal dimensions, both sphericities and mass ρV of a checked mesh."""
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    body, _ = to_principal_frame(mesh)
    dims = np.sort(principal_dimensions(body.vertices))[::-1]
    volume, area = float(mesh.volume), float(mesh.area)
    return ShapeMetrics(volume=volume, area=area, length=float(dims[0]), width=float(dims[1]),
                        thickness=float(dims[2]), wadell_sphericity=wadell_sphericity(volume, area),
                        sphericity_index=sphericity_index(dims), mass=density * volume,
                        density=float(density))
