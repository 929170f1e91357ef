"""Exact containment on grids, and the union's exposed surface, against independent answers."""

from dataclasses import replace

import numpy as np
import pytest
import trimesh

from beetdem.geometry import (ClumpParameters, beet_mesh, fill_spheres, representative_beet_mesh,
                              representative_shape)
from beetdem.geometry.quality import distance_to_mesh, surface_points, union_surface
from beetdem.geometry.voxels import grid_around, inside_mask

pytestmark = pytest.mark.physics


def winding_number(mesh, pts):
    """Σ solid angles / 4π (Van Oosterom & Strackee 1983): 1 inside a closed outward mesh, 0 outside."""
    total = np.zeros(len(pts))
    for a, b, c in np.asarray(mesh.triangles):
        a, b, c = a - pts, b - pts, c - pts
        la, lb, lc = (np.sqrt(np.einsum("pk,pk->p", v, v)) for v in (a, b, c))
        num = np.einsum("pk,pk->p", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("pk,pk->p", a, b) * lc + np.einsum("pk,pk->p", a, c) * lb
               + np.einsum("pk,pk->p", b, c) * la)
        total += 2 * np.arctan2(num, den)
    return total / (4 * np.pi)


@pytest.mark.parametrize("shift", [(0.0, 0.0, 0.0), (0.31, 0.77, 0.05)])
def test_ray_parity_containment_agrees_with_the_winding_number(shift):
    mesh = beet_mesh(replace(representative_shape(mass=0.5, bend=0.2), n_around=24, n_axial=16))
    grid = grid_around(*mesh.bounds, pitch=0.007, shift=shift)
    pts = grid.points()
    mine = inside_mask(mesh, grid).ravel()
    assert np.array_equal(mine, winding_number(mesh, pts) > 0.5)
    assert mine.sum() > 300


def test_box_volume_from_cell_counts_is_exact_for_aligned_cells():
    box = trimesh.creation.box((0.1, 0.06, 0.04))
    grid = grid_around(*box.bounds, pitch=0.005, shift=(0.3, 0.3, 0.3))
    assert inside_mask(box, grid).sum() * grid.cell_volume == pytest.approx(box.volume, rel=1e-12)


def test_union_surface_area_of_two_overlapping_spheres_matches_the_caps():
    """A = 4πr₁² + 4πr₂² − 2πr₁h₁ − 2πr₂h₂, h the heights of the caps hidden inside the other sphere."""
    r1, r2, d = 0.04, 0.03, 0.05
    x = (d * d + r1 * r1 - r2 * r2) / (2 * d)          # plane of the intersection circle
    h1, h2 = r1 - x, r2 - (d - x)
    exact = 4 * np.pi * (r1**2 + r2**2) - 2 * np.pi * (r1 * h1 + r2 * h2)
    _, area = union_surface(np.array([[0, 0, 0], [d, 0, 0]]), np.array([r1, r2]), n_points=40_000)
    assert area == pytest.approx(exact, rel=2e-3)


def test_surface_points_cover_the_mesh_area_exactly():
    mesh = representative_beet_mesh()
    pts, area = surface_points(mesh, 20_000)
    assert len(pts) >= 20_000 and area.sum() == pytest.approx(mesh.area, rel=1e-12)


def test_a_voxel_pitch_coarser_than_the_solid_is_a_clear_error():
    with pytest.raises(ValueError, match="too coarse"):
        fill_spheres(trimesh.creation.icosphere(radius=0.01), ClumpParameters(1, 0.005, 0.01, pitch=0.05))


def test_distance_to_mesh_is_the_brute_force_minimum_over_all_faces():
    mesh = beet_mesh(replace(representative_shape(mass=0.5), n_around=16, n_axial=12))
    rng = np.random.default_rng(5)
    pts = mesh.sample(200, seed=2) + rng.normal(scale=0.004, size=(200, 3))
    tri = np.asarray(mesh.triangles)
    brute = np.array([np.min(np.linalg.norm(trimesh.triangles.closest_point(tri, np.repeat(p[None], len(tri), 0))
                                            - p, axis=1)) for p in pts])
    assert distance_to_mesh(mesh, pts) == pytest.approx(brute, abs=1e-15)


def test_distance_to_union_inside_one_sphere_is_its_depth():
    """Inside a lone sphere the distance to the union's surface is r − |p − c| exactly."""
    from beetdem.geometry.quality import distance_to_union
    c, r = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]), np.array([0.05, 0.02])
    surf, _ = union_surface(c, r, n_points=2000)
    p = np.random.default_rng(1).uniform(-0.02, 0.02, size=(100, 3))
    assert distance_to_union(p, c, r, surf) == pytest.approx(0.05 - np.linalg.norm(p, axis=1), abs=1e-15)
