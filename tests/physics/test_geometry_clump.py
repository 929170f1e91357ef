"""Multi-sphere filling checked on solids whose best clumps are known."""

import numpy as np
import pytest
import trimesh

from beetdem.geometry import ClumpParameters, clump_quality, fill_spheres

pytestmark = pytest.mark.physics


def ellipsoid(a=0.06, b=0.04, c=0.03):
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale([a, b, c])
    return mesh


def test_a_sphere_mesh_gives_one_sphere_of_its_radius_within_the_voxel_size():
    radius, pitch = 0.05, 0.0025
    mesh = trimesh.creation.icosphere(subdivisions=4, radius=radius)
    clump = fill_spheres(mesh, ClumpParameters(1, rmin=0.005, rmax=0.1, pitch=pitch))
    assert clump.radii.shape == (1,)
    assert abs(clump.radii[0] - radius) < pitch
    assert np.linalg.norm(clump.centres[0]) < pitch


def test_a_capsule_gives_spheres_on_its_axis():
    """Capsule of radius 20 mm, 100 mm between cap centres: axis = least-inertia axis x."""
    pitch = 0.002
    mesh = trimesh.creation.capsule(height=0.1, radius=0.02, count=[32, 32])
    clump = fill_spheres(mesh, ClumpParameters(4, rmin=0.01, rmax=0.03, pitch=pitch))
    off_axis = np.linalg.norm(clump.centres[:, 1:], axis=1)
    assert np.all(off_axis < 0.1 * pitch)
    assert np.ptp(clump.centres[:, 0]) > 0.05                  # spread along the axis, not bunched
    assert np.all(np.abs(clump.radii - 0.02) < pitch)           # about the capsule's radius


def test_ellipsoid_volume_error_does_not_grow_as_n_goes_from_4_to_32():
    """Symmetric-difference volume |mesh Δ union| / V, stated error ± 3 standard errors."""
    mesh = ellipsoid()
    errors, sigmas, net = [], [], []
    for n in (4, 8, 16, 32):
        clump = fill_spheres(mesh, ClumpParameters(n, rmin=0.008, rmax=0.04, pitch=0.003))
        q = clump_quality(clump.mesh, clump.centres, clump.radii, 1000.0, pitch=0.002, n_shifts=3,
                          n_surface=2000)
        errors.append(q.uncovered_fraction + q.protruding_fraction)
        sigmas.append(np.hypot(q.uncovered_fraction_error, q.protruding_fraction_error))
        net.append(abs(q.volume_ratio - 1))
    for k in range(3):
        assert errors[k + 1] <= errors[k] + 3 * (sigmas[k] + sigmas[k + 1]), errors
    assert errors[-1] < 0.5 * errors[0]
    assert max(net[1:]) <= max(net[0], 0.01), net                  # net volume stays within 1 %


def test_clump_is_deterministic_for_a_given_seed():
    mesh = ellipsoid()
    params = ClumpParameters(6, rmin=0.01, rmax=0.04, pitch=0.004, seed=7)
    a, b = fill_spheres(mesh, params), fill_spheres(mesh, params)
    assert np.array_equal(a.centres, b.centres) and np.array_equal(a.radii, b.radii)


def test_every_radius_respects_the_bounds_even_when_the_solid_is_thinner():
    """rmin larger than the ellipsoid's thinnest half-axis: radii are still clipped to [rmin, rmax]."""
    mesh = ellipsoid(0.06, 0.04, 0.015)
    clump = fill_spheres(mesh, ClumpParameters(5, rmin=0.02, rmax=0.025, pitch=0.004))
    assert np.all(clump.radii >= 0.02) and np.all(clump.radii <= 0.025)
