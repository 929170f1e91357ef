"""Rotating and translating the input mesh leaves the clump (in the body frame) unchanged.

The canonical body frame (beetdem.geometry.mesh: centre of mass, axes by
increasing principal moment, signs by the third moment) removes the pose of the
input, and the clump generator's tie rules depend on positions, not on array
layout; so the clump and its quality figures must agree to rounding error.
"""

import functools

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from beetdem.geometry import ClumpParameters, clump_quality, fill_spheres, representative_beet_mesh

pytestmark = pytest.mark.property

PARAMS = ClumpParameters(6, rmin=0.012, rmax=0.04, pitch=0.004)


def _ellipsoid():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    return mesh.apply_scale([0.06, 0.04, 0.03])        # mirror-symmetric: sign choice is moot


MESHES = {"bent beet": lambda: representative_beet_mesh(bend=0.15, mass=0.6), "ellipsoid": _ellipsoid}


@functools.lru_cache(maxsize=None)
def reference(name):
    clump = fill_spheres(MESHES[name](), PARAMS)
    return clump, _quality(clump)


def _quality(clump):
    q = clump_quality(clump.mesh, clump.centres, clump.radii, 1100.0, pitch=0.004, n_shifts=2,
                      n_surface=1000)
    return np.array([q.volume_ratio, q.uncovered_fraction, q.protruding_fraction, q.mesh_to_clump_mean,
                     q.mesh_to_clump_max, q.clump_to_mesh_mean, q.clump_sphericity_index])


quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1)
translations = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3)


@settings(max_examples=4, deadline=None)
@given(name=st.sampled_from(sorted(MESHES)), quat=quaternions, shift=translations)
def test_rotated_and_translated_mesh_gives_the_same_clump_and_quality(name, quat, shift):
    ref_clump, ref_quality = reference(name)
    pose = trimesh.transformations.quaternion_matrix(np.asarray(quat) / np.linalg.norm(quat))
    pose[:3, 3] = shift
    clump = fill_spheres(MESHES[name]().apply_transform(pose), PARAMS)
    assert clump.centres == pytest.approx(ref_clump.centres, abs=1e-9)
    assert clump.radii == pytest.approx(ref_clump.radii, abs=1e-9)
    # 1e-5: trimesh's closest-point query (clump -> mesh distances) reproduces
    # distances of a rotated copy to ~10 nm only, well below the 4 mm voxel
    assert _quality(clump) == pytest.approx(ref_quality, rel=1e-5, abs=1e-9)
    # the frame takes the moved mesh's centre of mass back to the origin
    assert clump.frame.to_body(clump.frame.centre) == pytest.approx(np.zeros(3), abs=1e-12)
    assert clump.mesh.volume == pytest.approx(ref_clump.mesh.volume, rel=1e-12)
