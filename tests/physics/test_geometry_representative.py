"""The representative beet and its 14-sphere clump against the paper (Sections 2.1.1–2.1.2).

The clump is rebuilt here from the committed STL (once per module) with the
generator of ``scripts/regenerate_geometry.py``, so every claim is checked on
what the code produces now, and the committed files are checked to be exactly
what it writes.
"""

import json

import numpy as np
import pytest

from beetdem.geometry import check_mesh, load_mesh, shape_metrics, to_principal_frame
from beetdem.geometry.templates import (CLUMP_FILE, MESH_FILE, PAIR_FILE, REFERENCE_DIR,
                                        bonded_pair_template, regenerate,
                                        representative_beet_template)
from beetdem.materials import BEET
from beetdem.reference import quantities

pytestmark = pytest.mark.physics

MM = 1e-3


@pytest.fixture(scope="module")
def facts():
    return {k: float(v) for k, v in quantities("clump_facts").items()}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    return regenerate(tmp_path_factory.mktemp("geometry"))


def test_representative_mesh_has_the_papers_diameter_sphericity_and_length(facts):
    m = shape_metrics(load_mesh(REFERENCE_DIR / MESH_FILE), BEET.density)
    assert m.width == pytest.approx(facts["max_diameter_mm"] * MM, rel=1e-6)
    assert m.sphericity_index == pytest.approx(facts["sphericity_index"], abs=5e-4)
    assert facts["length_min_mm"] * MM <= m.length <= facts["length_max_mm"] * MM


def test_clump_has_14_spheres(built, facts):
    assert built["template"].n_elements == int(facts["n_spheres"])


def test_every_radius_lies_within_20_and_56_mm(built, facts):
    r = built["template"].radii
    assert np.all(r >= facts["sphere_radius_min_mm"] * MM - 1e-12)
    assert np.all(r <= facts["sphere_radius_max_mm"] * MM + 1e-12)


def test_mean_radius_is_the_papers_41_64_mm_within_1_5_mm(built, facts):
    assert built["template"].radii.mean() == pytest.approx(facts["sphere_radius_mean_mm"] * MM, abs=1.5 * MM)


def test_clump_fits_within_the_mesh_bounding_dimensions(built):
    """The union's bounding box lies inside the mesh's (same body frame), up to one voxel pitch."""
    t = built["template"]
    pitch = t.metadata["parameters"]["pitch_used"]
    body, _ = to_principal_frame(check_mesh(load_mesh(built["mesh"])))
    assert np.all(np.min(t.offsets - t.radii[:, None], axis=0) >= body.bounds[0] - pitch)
    assert np.all(np.max(t.offsets + t.radii[:, None], axis=0) <= body.bounds[1] + pitch)
    q = built["quality"]
    for clump_dim, mesh_dim in zip(q.clump_dimensions, q.mesh_dimensions):
        assert clump_dim <= mesh_dim + pitch


def test_union_volume_is_within_5_percent_of_the_mesh_volume(built):
    q = built["quality"]
    assert abs(q.volume_ratio - 1.0) < 0.05
    assert q.union_volume_error < 0.002 * q.mesh_volume       # the integration error is stated and small


def test_mean_surface_deviation_is_reported_and_below_one_voxel(built):
    q = built["quality"]
    pitch = built["template"].metadata["parameters"]["pitch_used"]
    saved = built["template"].metadata["quality"]
    assert saved["mesh_to_clump_mean"] == q.mesh_to_clump_mean
    assert 0 < q.mesh_to_clump_mean < pitch
    assert 0 < q.clump_to_mesh_mean < pitch


def test_template_mass_is_the_mesh_volume_times_density(built):
    t = built["template"]
    assert t.mass == pytest.approx(built["quality"].mesh_volume * BEET.density, rel=1e-12)


def _blas_fuses_like_the_machines_that_made_the_geometry() -> bool:
    """True where numpy's 1-D dot (OpenBLAS ddot) rounds as a chain of fused multiply–adds,
    as it did on the AVX-512 machines that generated reference/geometry (NOTES.md, "Results
    that depended on the CPU"); on AVX2 machines it does not."""
    from beetdem.engine import fdot

    rng = np.random.default_rng(0)
    return all(float(q @ q) == fdot.dot(q, q) for q in rng.standard_normal((64, 4)))


@pytest.mark.skipif(not _blas_fuses_like_the_machines_that_made_the_geometry(), reason=(
    "here OpenBLAS's kernels do not fuse multiply-adds as on the AVX-512 machines that generated "
    "reference/geometry: the principal frame differs in its last bits and the generator's discrete "
    "choices (voxels inside, greedy spheres) follow them (on an AMD AVX2 machine, sphere 2 came out "
    "43.65 instead of 43.34 mm). Every run reads the committed files; the claims above are checked "
    "on this machine's own build (NOTES.md, 'Results that depended on the CPU')"))
def test_committed_files_are_what_the_generator_writes(built):
    for name in (MESH_FILE, CLUMP_FILE, PAIR_FILE):
        assert (REFERENCE_DIR / name).read_bytes() == built[{MESH_FILE: "mesh", CLUMP_FILE: "clump",
                                                            PAIR_FILE: "pair"}[name]].read_bytes(), name
    for name in (CLUMP_FILE, PAIR_FILE):
        stem = name.replace(".csv", ".json")
        committed = json.loads((REFERENCE_DIR / stem).read_text())
        fresh = json.loads(built[{CLUMP_FILE: "clump", PAIR_FILE: "pair"}[name]].with_suffix(".json").read_text())
        assert committed == fresh


def test_accessors_load_the_committed_templates_once():
    single = representative_beet_template()
    assert single is representative_beet_template()
    assert single.n_elements == 14 and bonded_pair_template().n_elements == 28


def test_bonded_pair_mass_properties_follow_the_parallel_axis_theorem():
    """Two roots at ±d/2 along e: I = 2·I₁ + 2m(d/2)²(𝟙 − e eᵀ), mass 2m."""
    single, pair = representative_beet_template(), bonded_pair_template()
    assert pair.mass == pytest.approx(2 * single.mass, rel=1e-12)
    shift = np.array(pair.metadata["pair"]["shift_m"])
    d = np.linalg.norm(shift)
    e = shift / d
    expected = 2 * np.diag(single.inertia) + 2 * single.mass * (d / 2) ** 2 * (np.eye(3) - np.outer(e, e))
    assert np.sort(pair.inertia) == pytest.approx(np.sort(np.linalg.eigvalsh(expected)), rel=1e-9)
    # its elements are the single root's twice, the copies ±d/2 about the pair's centre of mass
    a, b = pair.offsets[:14], pair.offsets[14:]
    assert pair.radii == pytest.approx(np.concatenate([single.radii] * 2))
    assert np.linalg.norm(b - a, axis=1) == pytest.approx(np.full(14, d), rel=1e-9)
    assert np.linalg.norm((a + b) / 2, axis=1) == pytest.approx(np.linalg.norm(single.offsets, axis=1), abs=1e-9)
