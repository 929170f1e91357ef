"""How well a clump of spheres represents its mesh.

All figures are computed in the mesh's canonical body frame:

* volumes — union volume by the control-variate integral of
  :func:`~.massprops.union_mass_properties` (standard error over random lattice
  shifts); the parts of the mesh left uncovered and of the union protruding from
  the mesh on ``n_shifts`` randomly shifted grids (exact mesh containment,
  :mod:`.voxels`), each with its standard error;
* surface deviation — the mesh surface is covered by at least ``n_surface``
  points, the centroids of each face split into k² equal sub-triangles, weighted
  by their areas (a midpoint rule for the area-weighted mean; deterministic and
  independent of the mesh's pose): distance to the union's surface (exact,
  min_i |p − c_i| − r_i, for points outside the union; for points inside, the
  smaller of the nearest point of a dense sampling of the union's exposed
  surface and the exact distance to every sphere whose radial projection of the
  point is exposed); and up to
  ``n_surface`` points of the union's exposed surface: exact distance to the
  mesh (:func:`distance_to_mesh`);
* shape — extents of the union along the mesh's principal axes, its sphericity
  index and Wadell sphericity (exposed area from the fraction of
  Fibonacci-lattice points on each sphere not inside another);
* inertia — principal moments of the union against the mesh's, same density.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from .massprops import mesh_mass_properties, union_mass_properties
from .mesh import principal_dimensions, sphericity_index, wadell_sphericity
from .voxels import grid_around, inside_mask


def fibonacci_sphere(n: int) -> np.ndarray:
    """n nearly uniform unit vectors (golden-angle spiral), deterministic."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (3.0 - np.sqrt(5.0)) * k
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)


def union_surface(centres, radii, n_points: int = 40_000):
    """Points on the exposed surface of the union and the exposed area [m²].

    Each sphere gets points ∝ r²; a point is exposed if no other sphere contains
    it; exposed area = Σ 4πr_i² × exposed fraction_i.
    """
    area_i = 4 * np.pi * radii**2
    counts = np.maximum(64, np.round(n_points * area_i / area_i.sum())).astype(int)
    pts, area = [], 0.0
    for i, (c, r) in enumerate(zip(centres, radii)):
        p = c + r * fibonacci_sphere(counts[i])
        others = np.delete(np.arange(len(radii)), i)
        inside = np.zeros(len(p), bool)
        for j in others:
            inside |= np.sum((p - centres[j]) ** 2, axis=1) < radii[j] ** 2
        pts.append(p[~inside])
        area += area_i[i] * np.mean(~inside)
    return np.vstack(pts), float(area)


def surface_points(mesh, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Sub-triangle centroids covering the mesh (≥ n_points) and their areas [m²]."""
    k = max(1, int(np.ceil(np.sqrt(n_points / len(mesh.faces)))))
    tri = np.asarray(mesh.triangles)                                 # (F, 3, 3)
    bary = []
    for i in range(k):                                               # k² sub-triangles
        for j in range(k - i):
            bary.append(((i + 1 / 3) / k, (j + 1 / 3) / k))          # "upright" sub-triangle
            if i + j < k - 1:
                bary.append(((i + 2 / 3) / k, (j + 2 / 3) / k))      # "inverted" sub-triangle
    bary = np.array(bary)
    w = np.stack([1 - bary.sum(axis=1), bary[:, 0], bary[:, 1]], axis=1)   # (k², 3)
    pts = np.einsum("sv,fvk->fsk", w, tri).reshape(-1, 3)
    area = np.repeat(np.asarray(mesh.area_faces) / k**2, len(bary))
    return pts, area


def distance_to_mesh(mesh, points) -> np.ndarray:
    """Exact distance from points to the mesh surface [m].

    The nearest vertex bounds the distance by d_v; only faces whose centroid lies
    within d_v + (largest face circumradius about its centroid) can be closer,
    and those are tested exactly (trimesh.triangles.closest_point).  (trimesh's
    own proximity query was seen to miss the closest face.)
    """
    points = np.asarray(points, float)
    tri = np.asarray(mesh.triangles)
    centroid = tri.mean(axis=1)
    reach = float(np.max(np.linalg.norm(tri - centroid[:, None, :], axis=2)))
    bound = cKDTree(mesh.vertices).query(points)[0]
    near = cKDTree(centroid).query_ball_point(points, bound + reach)
    counts = np.array([len(n) for n in near])
    which = np.repeat(np.arange(len(points)), counts)
    faces = np.concatenate([np.asarray(n, dtype=np.int64) for n in near])
    closest = trimesh.triangles.closest_point(tri[faces], points[which])
    dist = np.linalg.norm(closest - points[which], axis=1)
    out = bound.copy()
    np.minimum.at(out, which, dist)
    return out


def distance_to_union(points, centres, radii, surface_points) -> np.ndarray:
    """Unsigned distance from points to the union's surface [m] (module docstring)."""
    d = np.linalg.norm(points[:, None, :] - centres[None], axis=2) - radii[None]
    signed = d.min(axis=1)
    out = np.abs(signed)
    inside = np.flatnonzero(signed < 0)
    if inside.size:
        # an upper bound from the sampled surface, improved by every sphere whose
        # radial projection of p is exposed (then |d_i| is exact for that patch)
        best = cKDTree(surface_points).query(points[inside])[0]
        for i, (c, r) in enumerate(zip(centres, radii)):
            v = points[inside] - c
            norm = np.maximum(np.linalg.norm(v, axis=1), 1e-300)
            proj = c + v * (r / norm)[:, None]
            others = np.delete(np.arange(len(radii)), i)
            exposed = np.all(np.linalg.norm(proj[:, None, :] - centres[others][None], axis=2)
                             >= radii[others][None], axis=1)
            best = np.where(exposed, np.minimum(best, np.abs(d[inside, i])), best)
        out[inside] = best
    return out


@dataclass(frozen=True)
class ClumpQuality:
    """Figures of merit of a clump (SI units; *_error are standard errors)."""

    n_spheres: int
    radius_min: float
    radius_max: float
    radius_mean: float
    mesh_volume: float
    union_volume: float
    union_volume_error: float
    volume_ratio: float
    uncovered_fraction: float
    uncovered_fraction_error: float
    protruding_fraction: float
    protruding_fraction_error: float
    mesh_to_clump_mean: float
    mesh_to_clump_max: float
    clump_to_mesh_mean: float
    clump_to_mesh_max: float
    mesh_dimensions: tuple
    clump_dimensions: tuple
    mesh_sphericity_index: float
    clump_sphericity_index: float
    mesh_wadell_sphericity: float
    clump_wadell_sphericity: float
    mesh_inertia: tuple
    clump_inertia: tuple
    density: float
    pitch: float

    @property
    def inertia_ratio(self) -> tuple:
        return tuple(float(a / b) for a, b in zip(self.clump_inertia, self.mesh_inertia))

    def as_dict(self) -> dict:
        out = {}
        for k, v in self.__dict__.items():
            out[k] = [float(x) for x in v] if isinstance(v, (tuple, list, np.ndarray)) else (
                int(v) if k == "n_spheres" else float(v))
        out["inertia_ratio"] = list(self.inertia_ratio)
        return out

    def table(self) -> str:
        """Human-readable quality table (mm, %, kg m²)."""
        mm = 1e3
        rows = [
            ("spheres", f"{self.n_spheres}"),
            ("radius min / mean / max [mm]",
             f"{self.radius_min * mm:.2f} / {self.radius_mean * mm:.2f} / {self.radius_max * mm:.2f}"),
            ("mesh volume [cm^3]", f"{self.mesh_volume * 1e6:.1f}"),
            ("union volume [cm^3]", f"{self.union_volume * 1e6:.1f} ± {self.union_volume_error * 1e6:.1f}"),
            ("union / mesh volume [%]", f"{100 * self.volume_ratio:.2f}"),
            ("mesh not covered [% of mesh]",
             f"{100 * self.uncovered_fraction:.2f} ± {100 * self.uncovered_fraction_error:.2f}"),
            ("union outside mesh [% of mesh]",
             f"{100 * self.protruding_fraction:.2f} ± {100 * self.protruding_fraction_error:.2f}"),
            ("mesh -> clump surface mean / max [mm]",
             f"{self.mesh_to_clump_mean * mm:.2f} / {self.mesh_to_clump_max * mm:.2f}"),
            ("clump -> mesh surface mean / max [mm]",
             f"{self.clump_to_mesh_mean * mm:.2f} / {self.clump_to_mesh_max * mm:.2f}"),
            ("L x W x T mesh [mm]", " x ".join(f"{v * mm:.1f}" for v in self.mesh_dimensions)),
            ("L x W x T clump [mm]", " x ".join(f"{v * mm:.1f}" for v in self.clump_dimensions)),
            ("sphericity index mesh / clump",
             f"{self.mesh_sphericity_index:.3f} / {self.clump_sphericity_index:.3f}"),
            ("Wadell sphericity mesh / clump",
             f"{self.mesh_wadell_sphericity:.3f} / {self.clump_wadell_sphericity:.3f}"),
            ("principal inertia mesh [kg m^2]", " ".join(f"{v:.4e}" for v in self.mesh_inertia)),
            ("principal inertia clump [kg m^2]", " ".join(f"{v:.4e}" for v in self.clump_inertia)),
            ("inertia clump / mesh", " ".join(f"{v:.3f}" for v in self.inertia_ratio)),
        ]
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def clump_quality(mesh, centres, radii, density: float, pitch: float | None = None,
                  n_shifts: int = 4, n_surface: int = 20_000, seed: int = 0) -> ClumpQuality:
    """Quality of spheres (centres, radii) given in the canonical frame of ``mesh``.

    pitch [m] of the volume grids defaults to the mesh's longest extent / 100.
    """
    centres = np.asarray(centres, float).reshape(-1, 3)
    radii = np.asarray(radii, float).reshape(-1)
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    lo = np.minimum(mesh.bounds[0], np.min(centres - radii[:, None], axis=0))
    hi = np.maximum(mesh.bounds[1], np.max(centres + radii[:, None], axis=0))
    h = float(pitch) if pitch is not None else float(np.max(mesh.extents)) / 100.0
    rng = np.random.default_rng(seed)
    union = union_mass_properties(centres, radii, density, pitch=h, n_shifts=n_shifts, seed=seed)
    volume = float(mesh.volume)
    uncovered, protruding = [], []
    for _ in range(n_shifts):
        grid = grid_around(lo, hi, h, pad=1, shift=rng.random(3))
        inside = inside_mask(mesh, grid).ravel()
        pts = grid.points()
        in_union = np.zeros(len(pts), bool)
        for c, r in zip(centres, radii):
            in_union |= np.sum((pts - c) ** 2, axis=1) <= r * r
        uncovered.append(np.sum(inside & ~in_union) * h**3 / volume)
        protruding.append(np.sum(in_union & ~inside) * h**3 / volume)
    surf_pts, surf_area = union_surface(centres, radii)
    mesh_pts, mesh_area = surface_points(mesh, n_surface)
    m2c = distance_to_union(mesh_pts, centres, radii, surf_pts)
    pick = surf_pts[rng.permutation(len(surf_pts))[:n_surface]]
    c2m = distance_to_mesh(mesh, pick)
    mesh_dims = np.sort(principal_dimensions(mesh.vertices))[::-1]
    clump_dims = np.sort(np.max(centres + radii[:, None], axis=0)
                         - np.min(centres - radii[:, None], axis=0))[::-1]
    mesh_props = mesh_mass_properties(mesh, density)
    se = lambda v: float(np.std(v, ddof=1) / np.sqrt(len(v)))  # noqa: E731
    return ClumpQuality(
        n_spheres=len(radii), radius_min=float(radii.min()), radius_max=float(radii.max()),
        radius_mean=float(radii.mean()), mesh_volume=volume, union_volume=union.volume,
        union_volume_error=union.volume_error, volume_ratio=union.volume / volume,
        uncovered_fraction=float(np.mean(uncovered)), uncovered_fraction_error=se(uncovered),
        protruding_fraction=float(np.mean(protruding)), protruding_fraction_error=se(protruding),
        mesh_to_clump_mean=float(np.sum(m2c * mesh_area) / np.sum(mesh_area)),
        mesh_to_clump_max=float(m2c.max()),
        clump_to_mesh_mean=float(c2m.mean()), clump_to_mesh_max=float(c2m.max()),
        mesh_dimensions=tuple(float(v) for v in mesh_dims),
        clump_dimensions=tuple(float(v) for v in clump_dims),
        mesh_sphericity_index=sphericity_index(mesh_dims),
        clump_sphericity_index=sphericity_index(clump_dims),
        mesh_wadell_sphericity=wadell_sphericity(volume, float(mesh.area)),
        clump_wadell_sphericity=wadell_sphericity(union.volume, surf_area),
        mesh_inertia=tuple(float(v) for v in mesh_props.principal),
        clump_inertia=tuple(float(v) for v in union.principal),
        density=float(density), pitch=h)
