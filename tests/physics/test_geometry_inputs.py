"""Mesh input, the parametric beet's options, template files, and bad input as clear errors."""

import numpy as np
import pytest
import trimesh

from beetdem.bodies import BodyTemplate
from beetdem.geometry import (ClumpParameters, MeshError, check_mesh, fill_spheres, load_mesh,
                              load_template, mesh_mass_properties, representative_beet_mesh,
                              representative_shape, save_template, shape_metrics,
                              union_mass_properties)

pytestmark = pytest.mark.physics


def holed_sphere(n_faces_removed):
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.05)
    # remove the faces around vertex 0 (a connected patch) or a single face
    ring = np.flatnonzero(np.any(mesh.faces == 0, axis=1))
    drop = ring[:1] if n_faces_removed == 1 else np.flatnonzero(
        np.isin(mesh.faces, np.unique(mesh.faces[ring])).any(axis=1))
    keep = np.setdiff1d(np.arange(len(mesh.faces)), drop)
    return trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)


def test_a_mesh_with_a_hole_is_a_clear_error():
    with pytest.raises(MeshError, match="not watertight"):
        check_mesh(holed_sphere(n_faces_removed=20))
    with pytest.raises(MeshError, match="not watertight"):
        fill_spheres(holed_sphere(n_faces_removed=20), ClumpParameters(2, 0.01, 0.02))


def test_a_one_triangle_hole_is_repaired_or_refused_without_repair():
    repaired = check_mesh(holed_sphere(n_faces_removed=1))
    assert repaired.is_watertight
    with pytest.raises(MeshError, match="not watertight"):
        check_mesh(holed_sphere(n_faces_removed=1), repair=False)


def test_an_inside_out_mesh_is_turned_outwards():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.05)
    mesh.invert()
    assert check_mesh(mesh).volume > 0
    with pytest.raises(MeshError, match="inside out"):
        check_mesh(mesh, repair=False)


def test_two_bodies_are_refused():
    a = trimesh.creation.icosphere(radius=0.02)
    b = trimesh.creation.icosphere(radius=0.02).apply_translation([0.1, 0, 0])
    with pytest.raises(MeshError, match="2 disconnected bodies"):
        check_mesh(trimesh.util.concatenate([a, b]))


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_spheres=4, rmin=0.03, rmax=0.02), "rmin"),
    (dict(n_spheres=0, rmin=0.01, rmax=0.02), "number of spheres"),
    (dict(n_spheres=-3, rmin=0.01, rmax=0.02), "number of spheres"),
    (dict(n_spheres=4, rmin=0.0, rmax=0.02), "rmin"),
    (dict(n_spheres=4, rmin=0.01, rmax=0.02, pitch=-1.0), "pitch"),
])
def test_bad_clump_parameters_are_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ClumpParameters(**kwargs)


@pytest.mark.parametrize("density", [0.0, -1100.0, float("nan")])
def test_a_density_that_is_not_positive_is_a_clear_error(density):
    mesh = trimesh.creation.icosphere(radius=0.05)
    for call in (lambda: shape_metrics(mesh, density), lambda: mesh_mass_properties(mesh, density),
                 lambda: union_mass_properties(np.zeros((1, 3)), np.array([0.01]), density),
                 lambda: representative_shape(mass=0.6, density=density)):
        with pytest.raises(ValueError, match="density"):
            call()


def test_load_mesh_names_unsupported_formats_and_missing_files(tmp_path):
    with pytest.raises(MeshError, match="unsupported"):
        load_mesh(tmp_path / "root.step")
    with pytest.raises(FileNotFoundError):
        load_mesh(tmp_path / "missing.stl")


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_meshes_round_trip_through_every_supported_format(tmp_path, suffix):
    mesh = representative_beet_mesh(mass=0.6)
    path = tmp_path / f"beet{suffix}"
    mesh.export(path)
    loaded = check_mesh(load_mesh(path))
    assert loaded.volume == pytest.approx(mesh.volume, rel=1e-5)


def test_the_beet_hits_a_target_mass_length_or_diameter():
    rho = 1100.0
    m = shape_metrics(representative_beet_mesh(mass=0.55), rho)
    assert m.mass == pytest.approx(0.55, rel=1e-9)
    assert m.sphericity_index == pytest.approx(0.88, abs=5e-4)        # scaled copy keeps the index
    m = shape_metrics(representative_beet_mesh(mass=0.61, length=0.2), rho)
    assert (m.mass, m.length) == pytest.approx((0.61, 0.2), rel=1e-9)
    m = shape_metrics(representative_beet_mesh(length=0.25, diameter=0.1), rho)
    assert (m.length, m.width) == pytest.approx((0.25, 0.1), rel=1e-9)
    with pytest.raises(ValueError, match="at most two"):
        representative_shape(length=0.2, diameter=0.1, mass=0.5)
    with pytest.raises(ValueError, match="length"):
        representative_shape(length=-0.2)


def test_a_bent_beet_is_still_a_closed_solid():
    mesh = representative_beet_mesh(bend=0.2)
    assert check_mesh(mesh, repair=False).is_watertight


def test_templates_round_trip_through_csv_and_json_bit_for_bit(tmp_path):
    rng = np.random.default_rng(3)
    t = BodyTemplate(offsets=rng.normal(size=(5, 3)) * 0.03, radii=rng.uniform(0.01, 0.03, 5),
                     mass=0.987654321, inertia=np.array([1.1e-3, 1.2e-3, 1.3e-3]), name="test")
    path, sidecar = save_template(tmp_path / "t.csv", t, dict(method="test", quality={"x": np.float64(1)}))
    assert path.read_text().splitlines()[0] == "x_m,y_m,z_m,r_m"
    back = load_template(path)
    assert np.array_equal(back.offsets, t.offsets) and np.array_equal(back.radii, t.radii)
    assert back.mass == t.mass and np.array_equal(back.inertia, t.inertia)
    assert back.metadata["method"] == "test" and sidecar.suffix == ".json"


def test_a_template_file_with_wrong_columns_is_a_clear_error(tmp_path):
    t = BodyTemplate(offsets=np.zeros((1, 3)), radii=np.array([0.02]), mass=1.0, inertia=np.ones(3))
    path, _ = save_template(tmp_path / "t.csv", t)
    path.write_text("a,b,c,d\n0,0,0,0.02\n")
    with pytest.raises(ValueError, match="expected columns"):
        load_template(path)
