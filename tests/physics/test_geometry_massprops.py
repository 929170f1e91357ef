"""Mass properties of clumps and meshes against closed forms."""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from beetdem.geometry import (check_mesh, clump_template, mesh_mass_properties, shape_metrics,
                              to_principal_frame, union_mass_properties)

pytestmark = pytest.mark.physics

RHO = 1100.0


def test_two_disjoint_spheres_match_the_closed_form():
    """m = ρ Σ 4/3 π r³; I = Σ (2/5 m_i r_i² 𝟙 + m_i (|d_i|² 𝟙 − d_i d_iᵀ)) about the centre of mass."""
    c = np.array([[0.0, 0.0, 0.0], [0.11, 0.02, -0.01]])
    r = np.array([0.05, 0.03])
    m_i = RHO * 4 / 3 * np.pi * r**3
    com = m_i @ c / m_i.sum()
    inertia = sum(0.4 * mi * ri**2 * np.eye(3) + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
                  for mi, ri, d in zip(m_i, r, c - com))
    props = union_mass_properties(c, r, RHO)
    assert props.mass == pytest.approx(m_i.sum(), rel=1e-13)
    assert props.centre == pytest.approx(com, abs=1e-15)
    assert props.inertia == pytest.approx(inertia, rel=1e-12, abs=1e-18)
    assert props.principal == pytest.approx(np.linalg.eigvalsh(inertia), rel=1e-12)
    assert props.volume_error == 0.0


def test_two_overlapping_spheres_match_the_lens_formula():
    """V = V₁ + V₂ − V_lens, V_lens = π (r₁+r₂−d)² (d² + 2d(r₁+r₂) − 3(r₁−r₂)²) / (12 d)."""
    r1, r2, d = 0.04, 0.03, 0.05
    lens = np.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)
    exact = 4 / 3 * np.pi * (r1**3 + r2**3) - lens
    props = union_mass_properties(np.array([[0, 0, 0], [d, 0, 0]]), np.array([r1, r2]), RHO,
                                  pitch=0.001, n_shifts=8)
    assert props.volume == pytest.approx(exact, abs=4 * props.volume_error + 1e-4 * exact)
    assert props.volume_error < 1e-3 * exact


def test_box_mesh_matches_the_cuboid_closed_form_in_any_pose():
    """m = ρabc; I = m/12 (b²+c², a²+c², a²+b²); principal frame sorted by increasing moment."""
    a, b, c = 0.12, 0.08, 0.05
    box = trimesh.creation.box((a, b, c))
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", [0.3, -1.1, 2.0]).as_matrix()
    pose[:3, 3] = [1.0, -2.0, 0.5]
    box.apply_transform(pose)
    mass = RHO * a * b * c
    closed = np.sort(mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b]))
    props = mesh_mass_properties(box, RHO)
    assert props.mass == pytest.approx(mass, rel=1e-12)
    assert props.principal == pytest.approx(closed, rel=1e-10)
    body, frame = to_principal_frame(box)
    assert frame.centre == pytest.approx(pose[:3, 3], abs=1e-12)
    assert body.extents == pytest.approx([a, b, c], rel=1e-10)   # x = least inertia = longest side
    m = shape_metrics(box, RHO)
    assert (m.length, m.width, m.thickness) == pytest.approx((a, b, c), rel=1e-10)
    assert m.sphericity_index == pytest.approx((a * b * c) ** (1 / 3) / a, rel=1e-10)
    area = 2 * (a * b + a * c + b * c)
    assert m.wadell_sphericity == pytest.approx(np.pi ** (1 / 3) * (6 * a * b * c) ** (2 / 3) / area, rel=1e-10)


def test_template_from_the_mesh_carries_the_mesh_mass_and_inertia():
    body, _ = to_principal_frame(check_mesh(trimesh.creation.box((0.12, 0.08, 0.05))))
    centres = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    radii = np.array([0.025, 0.025])
    t = clump_template(centres, radii, body, RHO)
    props = mesh_mass_properties(body, RHO)
    assert t.mass == pytest.approx(props.mass, rel=1e-12)
    assert t.inertia == pytest.approx(props.principal, rel=1e-10)
    assert t.offsets == pytest.approx(centres)
    u = clump_template(centres, radii, body, RHO, mass_from="union")
    assert u.mass == pytest.approx(RHO * 2 * 4 / 3 * np.pi * 0.025**3, rel=1e-12)
    assert u.offsets.mean(axis=0) == pytest.approx(np.zeros(3), abs=1e-15)


def test_mass_from_must_be_mesh_or_union():
    body, _ = to_principal_frame(trimesh.creation.box((0.1, 0.08, 0.05)))
    with pytest.raises(ValueError, match="mass_from"):
        clump_template(np.zeros((1, 3)), np.array([0.02]), body, RHO, mass_from="edem")
