"""Incline rolling experiment (Section 2.2.1, Eqs. 3-4): converged step, sanity of the scene."""

import pytest

from beetdem.experiments.roll import RollParams, incline_mesh, run_roll

pytestmark = pytest.mark.paper


def test_halving_the_default_time_step_changes_the_rolling_distance_by_less_than_half_a_percent():
    base = RollParams()
    coarse = run_roll(base)
    fine = run_roll(RollParams(dt_fraction=base.dt_fraction / 2))
    assert abs(fine.rolling_distance - coarse.rolling_distance) / coarse.rolling_distance < 0.005


def test_more_rolling_friction_rolls_a_shorter_distance():
    """Eq. 3: the rolling-resistance work balances the potential energy released."""
    lo = [run_roll(RollParams(rolling_friction=0.09, seed=s)).rolling_distance for s in range(3)]
    hi = [run_roll(RollParams(rolling_friction=0.13, seed=s)).rolling_distance for s in range(3)]
    assert sum(hi) < sum(lo)


def test_the_incline_and_the_flat_plate_share_the_joint_edge_in_one_mesh():
    mesh = incline_mesh(RollParams())
    joint = {2, 3}
    incline = [set(f) for f in mesh.faces[:2]]
    flat = [set(f) for f in mesh.faces[2:]]
    assert any(joint <= f for f in incline) and any(joint <= f for f in flat)
    normals = []
    v = mesh.vertices
    for f in mesh.faces:
        n = __import__("numpy").cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])
        normals.append(n[2] > 0)
    assert all(normals)


def test_bad_rolling_parameters_are_refused():
    with pytest.raises(ValueError, match="start distance"):
        RollParams(start_distance=0.9)
    with pytest.raises(ValueError, match="rolling friction"):
        RollParams(rolling_friction=-0.1)
