"""A scanned root in place of the parametric one (``scripts/regenerate_geometry.py --mesh``):
the geometry folder is rebuilt from a mesh file given in mm, with the paper's 14-sphere
clump rules (Section 2.1.2) and the bonded pair, and its sidecars name the file."""

import hashlib

import numpy as np
import pytest
import trimesh

from beetdem.geometry import load_mesh
from beetdem.geometry.templates import (MESH_FILE, REFERENCE_DIR, regenerate,
                                        representative_beet_template)

pytestmark = pytest.mark.physics

MM = 1e-3


@pytest.fixture(scope="module")
def root_in_mm(tmp_path_factory):
    """The committed representative root written as a 'scan' in millimetres."""
    d = tmp_path_factory.mktemp("scan")
    m = load_mesh(REFERENCE_DIR / MESH_FILE).copy()
    m.apply_scale(1000.0)
    path = d / "root_mm.stl"
    m.export(path)
    return path, regenerate(d / "geometry", mesh_file=path, mesh_unit="mm")


@pytest.fixture(scope="module")
def ellipsoid(tmp_path_factory):
    """A 200 × 120 × 110 mm ellipsoid 'scan' (not a beet shape: the rules, not the shape)."""
    d = tmp_path_factory.mktemp("ellipsoid")
    e = trimesh.creation.icosphere(subdivisions=4)
    e.apply_scale([100.0, 60.0, 55.0])
    path = d / "ellipsoid_mm.stl"
    e.export(path)
    return path, regenerate(d / "geometry", mesh_file=path, mesh_unit="mm")


def test_scan_in_mm_gives_the_mass_and_inertia_of_the_same_root_in_metres(root_in_mm):
    _, out = root_in_mm
    ref = representative_beet_template()
    assert out["template"].mass == pytest.approx(ref.mass, rel=1e-6)
    assert np.allclose(out["template"].inertia, ref.inertia, rtol=1e-5)


@pytest.mark.parametrize("case", ["root_in_mm", "ellipsoid"])
def test_scan_clump_follows_the_papers_rules_14_spheres_of_20_to_56_mm(case, request):
    _, out = request.getfixturevalue(case)
    r = out["template"].radii
    assert r.size == 14
    assert np.all(r >= 20 * MM - 1e-12) and np.all(r <= 56 * MM + 1e-12)


@pytest.mark.parametrize("case", ["root_in_mm", "ellipsoid"])
def test_scan_pair_is_two_copies_of_the_clump_with_twice_the_mass(case, request):
    _, out = request.getfixturevalue(case)
    pair, single = out["pair_template"], out["template"]
    assert pair.n_elements == 2 * single.n_elements
    assert pair.mass == pytest.approx(2.0 * single.mass, rel=1e-9)
    assert np.allclose(np.sort(pair.radii), np.sort(np.concatenate([single.radii] * 2)))


def test_scan_sidecar_names_the_scanned_file_and_its_sha256(ellipsoid):
    path, out = ellipsoid
    generator = out["template"].metadata["source_mesh"]["generator"]
    assert path.name in generator
    assert hashlib.sha256(path.read_bytes()).hexdigest() in generator
    assert "unit mm" in generator


def test_scan_with_an_unknown_length_unit_is_refused(tmp_path, ellipsoid):
    path, _ = ellipsoid
    with pytest.raises(ValueError, match="mesh_unit"):
        regenerate(tmp_path, mesh_file=path, mesh_unit="inch")
