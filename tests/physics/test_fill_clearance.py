"""The fill's compiled clearance test decides exactly as the numpy test it replaced
(``np.linalg.norm`` of the differences against r_p + r_o + gap over the placed spheres
within ``reach`` in height), so a seeded fill places the same beets."""

import numpy as np
import pytest

from beetdem.geometry.clearance import clear_of_spheres

pytestmark = pytest.mark.physics


def _numpy_decision(points, radii, placed, gap, z_centre, reach):
    near = np.abs(placed[:, 2] - z_centre) < reach
    if not np.any(near):
        return True
    o = placed[near]
    d = np.linalg.norm(points[:, None, :] - o[None, :, :3], axis=2)
    return bool(np.all(d >= radii[:, None] + o[None, :, 3] + gap))


def test_clearance_kernel_decides_as_the_numpy_test_on_random_and_grazing_spheres():
    rng = np.random.default_rng(11)
    gap, reach = 2e-3, 0.2
    decisions = []
    for trial in range(400):
        points = rng.uniform(-0.1, 0.1, (14, 3))
        radii = rng.uniform(0.02, 0.056, 14)
        placed = np.column_stack([rng.uniform(-0.4, 0.4, (60, 3)), rng.uniform(0.02, 0.056, 60)])
        if trial % 2:   # make one placed sphere graze a candidate sphere within rounding
            i, m = rng.integers(14), rng.integers(60)
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)
            placed[m, :3] = points[i] + u * (radii[i] + placed[m, 3] + gap) * (1 + rng.choice([-1, 0, 1]) * 1e-16)
        z_centre = float(points[:, 2].mean())
        expected = _numpy_decision(points, radii, placed, gap, z_centre, reach)
        assert clear_of_spheres(points, radii, placed, len(placed), gap, z_centre, reach) == expected
        decisions.append(expected)
    assert 0 < sum(decisions) < len(decisions)   # both outcomes were exercised


def test_clearance_kernel_reads_only_the_placed_rows():
    points = np.zeros((1, 3))
    radii = np.array([0.05])
    placed = np.array([[1.0, 0.0, 0.0, 0.05], [0.0, 0.0, 0.0, 0.05]])   # the second row overlaps
    assert clear_of_spheres(points, radii, placed, 1, 2e-3, 0.0, 1.0)
    assert not clear_of_spheres(points, radii, placed, 2, 2e-3, 0.0, 1.0)
