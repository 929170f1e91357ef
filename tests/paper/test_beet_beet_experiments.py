"""The beet–beet experiments' building blocks: fill, cylinder, phases, path, iso-response, CLI input."""

import numpy as np
import pandas as pd
import pytest

from beetdem.calibrate import beet_beet as bb
from beetdem.cli import main
from beetdem.experiments.packing import fill_cylinder, min_clearance
from beetdem.experiments.phases import Phase
from beetdem.experiments.repose import (ReposeParams, build_scene, cylinder_mesh, repose_params,
                                        repose_phases, with_beet_beet)
from beetdem.experiments.unloading import unloading_params, unloading_phases
from beetdem.geometry import representative_beet_template
from beetdem.reference import reference_dir
from beetdem.stats import fit_quadratic_surface, central_composite

REGEN = reference_dir("regenerated")

pytestmark = pytest.mark.paper


def test_fill_is_seeded_inside_the_cylinder_and_without_overlap():
    t = representative_beet_template()
    a = fill_cylinder(t, 30, 0.25, seed=7)
    b = fill_cylinder(t, 30, 0.25, seed=7)
    c = fill_cylinder(t, 30, 0.25, seed=8)
    assert np.array_equal(a.elements, b.elements)
    assert not np.array_equal(a.elements, c.elements)
    assert min_clearance(a, t.n_elements) >= 2e-3 - 1e-12
    e = a.elements
    assert np.all(np.hypot(e[:, 0], e[:, 1]) + e[:, 3] <= 0.25 - 2e-3 + 1e-12)
    assert np.all(e[:, 2] - e[:, 3] >= 2e-3 - 1e-12)
    assert np.allclose(np.linalg.norm(a.orientations, axis=1), 1.0)


def test_fill_orientations_are_spread_over_all_directions():
    a = fill_cylinder(representative_beet_template(), 60, 0.3, seed=1)
    w = a.orientations
    # the body x axis in the world frame: uniform orientations give a mean near 0
    x_axis = np.column_stack([1 - 2 * (w[:, 2] ** 2 + w[:, 3] ** 2), 2 * (w[:, 1] * w[:, 2] + w[:, 0] * w[:, 3]),
                              2 * (w[:, 1] * w[:, 3] - w[:, 0] * w[:, 2])])
    assert np.linalg.norm(x_axis.mean(axis=0)) < 0.35


def one_at_a_time_fill(template, n_bodies, radius, seed, floor_z=0.0, centre=(0.0, 0.0), gap=2e-3,
                       patience=300, max_attempts=1_000_000):
    """Random sequential addition written out plainly, one candidate at a time in numpy (the
    algorithm of beetdem.experiments.packing's docstring): the reference for the block fill."""
    rng = np.random.default_rng(seed)
    offsets, radii, r_bound = template.offsets, template.radii, template.bounding_radius
    cx, cy = centre
    placed, pos, quats = [], [], []
    attempts = misses = 0
    z_low = floor_z
    while len(pos) < n_bodies:
        attempts += 1
        if attempts > max_attempts:
            raise RuntimeError("attempts spent")
        u1, u2, u3 = rng.random(3)
        a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
        w, x, y, z = (b * np.cos(2 * np.pi * u3), a * np.sin(2 * np.pi * u2),
                      a * np.cos(2 * np.pi * u2), b * np.sin(2 * np.pi * u3))
        rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        rho = (radius - gap) * np.sqrt(rng.random())
        phi = 2.0 * np.pi * rng.random()
        c = np.array([cx + rho * np.cos(phi), cy + rho * np.sin(phi), z_low + 2.0 * r_bound * rng.random()])
        p = offsets @ rot.T + c
        ok = (np.all(np.hypot(p[:, 0] - cx, p[:, 1] - cy) + radii <= radius - gap)
              and np.all(p[:, 2] - radii >= floor_z + gap))
        if ok and placed:
            o = np.concatenate(placed)
            d = np.linalg.norm(p[:, None, :] - o[None, :, :3], axis=2)
            ok = bool(np.all(d >= radii[:, None] + o[None, :, 3] + gap))
        if not ok:
            misses += 1
            if misses >= patience:
                z_low += 0.25 * r_bound
                misses = 0
            continue
        placed.append(np.column_stack([p, radii]))
        pos.append(c)
        quats.append(np.array([w, x, y, z]))
        misses = 0
    return np.array(pos), np.array(quats), np.concatenate(placed), attempts


@pytest.mark.parametrize("seed, floor_z, centre, patience", [(0, 0.0, (0.0, 0.0), 300), (5, 0.8, (0.1, -0.2), 300),
                                                             (11, 0.0, (0.0, 0.0), 20)])
def test_block_fill_is_the_one_at_a_time_fill_bit_for_bit(seed, floor_z, centre, patience, monkeypatch):
    """The compiled block fill keeps the same candidates as the plain algorithm and computes the
    kept bodies the same way: positions, quaternions, element spheres and the number of
    candidates equal to the last bit, for any block size (7 candidates a block: many block ends)."""
    import beetdem.experiments.packing as packing
    t = representative_beet_template()
    pos, quats, elements, attempts = one_at_a_time_fill(t, 25, 0.22, seed, floor_z, centre, patience=patience)
    for block in (packing.CANDIDATE_BLOCK, 7):
        monkeypatch.setattr(packing, "CANDIDATE_BLOCK", block)
        fill = fill_cylinder(t, 25, 0.22, seed, floor_z=floor_z, centre=centre, patience=patience)
        assert fill.attempts == attempts
        assert np.array_equal(fill.positions, pos)
        assert np.array_equal(fill.orientations, quats)
        assert np.array_equal(fill.elements, elements)


def test_fill_gives_up_after_max_attempts_as_the_plain_algorithm_does():
    t = representative_beet_template()
    with pytest.raises(RuntimeError, match="attempts spent"):
        one_at_a_time_fill(t, 400, 0.2, seed=3, max_attempts=5000)
    with pytest.raises(RuntimeError, match="in 5000 attempts"):
        fill_cylinder(t, 400, 0.2, seed=3, max_attempts=5000)
    done = fill_cylinder(t, 3, 0.2, seed=3)
    assert fill_cylinder(t, 3, 0.2, seed=3, max_attempts=done.attempts).attempts == done.attempts


@pytest.mark.parametrize("bad", [dict(patience=0), dict(patience=2.5), dict(max_attempts=-1)])
def test_fill_refuses_a_patience_or_attempt_limit_that_is_not_a_positive_integer(bad):
    with pytest.raises(ValueError, match="must be a positive integer"):
        fill_cylinder(representative_beet_template(), 5, 0.25, seed=0, **bad)


def test_fill_refuses_a_cylinder_narrower_than_a_beet():
    with pytest.raises(ValueError, match="bounding radius"):
        fill_cylinder(representative_beet_template(), 5, 0.05, seed=0)


def test_cylinder_mesh_has_the_inscribed_radius_and_height():
    m = cylinder_mesh(0.3, 1.2, 12)
    v, f = m.vertices, m.faces
    mid = v[f].mean(axis=1)
    # face centres of the prism's side lie at the apothem r cos(pi/n)/cos(pi/n) ... = 0.3 in the middle of each face
    centres = 0.5 * (v[f[:, 0]] + v[f[:, 1]])
    assert np.allclose(np.hypot(centres[:12, 0], centres[:12, 1]), 0.3)
    assert v[:, 2].min() == 0.0 and v[:, 2].max() == 1.2
    assert len(f) == 24 and np.all(np.isfinite(mid))


def test_scene_has_floor_cylinder_and_the_given_beet_beet_parameters():
    p = with_beet_beet(repose_params("quick", n_beets=12, cylinder_radius=0.25), 0.5, 0.7, 0.07, seed=3)
    scene, cyl, fill = build_scene(p)
    assert len(scene.bodies) == 12 and len(scene.walls) == 2 and cyl == 1
    inter = scene.interactions[("beet", "beet")]
    assert (inter.restitution, inter.static_friction, inter.rolling_friction) == (0.5, 0.7, 0.07)
    assert scene.walls[cyl].height >= fill.top


def test_phases_are_declared_with_their_stop_rules():
    p = repose_params()
    names = [ph.name for ph in repose_phases(p, 4.0)]
    assert names == ["fill-settle", "lift", "pile-settle"]
    fill, lift, pile = repose_phases(p, 4.0)
    assert fill.ke_per_body == pile.ke_per_body == p.ke_per_beet
    assert lift.ke_per_body is None and lift.max_duration == 4.0 and "lower edge" in lift.rule
    assert [ph.name for ph in unloading_phases(unloading_params())] == ["fill-settle", "release", "pile-settle"]


def test_bad_parameters_are_refused_with_their_value():
    with pytest.raises(ValueError, match="n_beets"):
        ReposeParams(n_beets=3)
    with pytest.raises(ValueError, match="lift_speed"):
        ReposeParams(lift_speed=0.0)
    with pytest.raises(ValueError, match="fidelity"):
        repose_params("medium")
    with pytest.raises(ValueError, match="min_duration"):
        Phase("x", 2.0, 1.0)


def test_quick_fidelity_is_fewer_beets_in_a_narrower_cylinder():
    q, f = repose_params("quick"), repose_params("full")
    assert q.n_beets < f.n_beets and q.cylinder_radius < f.cylinder_radius
    assert (q.lift_speed, q.ke_per_beet, q.azimuths, q.dt_fraction) == (f.lift_speed, f.ke_per_beet,
                                                                        f.azimuths, f.dt_fraction)


def test_large_fidelity_is_the_spread_studys_1000_beet_pile_at_the_same_lift():
    """The large pile is the full one scaled up geometrically (beets ∝ radius³), exactly
    the 1000-beet piles of the session-11 spread study, one pile per run."""
    f, g = repose_params("full"), repose_params("large")
    assert g.n_beets == 4 * f.n_beets
    assert g.cylinder_radius == pytest.approx(f.cylinder_radius * 4 ** (1 / 3), abs=5e-4)
    study = pd.read_csv(REGEN / "repose_study_spread_s11.csv")
    big = study[study.study == "similar-1000"]
    assert set(big.n_beets) == {g.n_beets} and set(big.cylinder_radius_mm) == {g.cylinder_radius * 1e3}
    assert set(big.lift_speed_mm_s) == {g.lift_speed * 1e3}
    assert (g.ke_per_beet, g.azimuths, g.dt_fraction, g.toe_diameters) == (
        f.ke_per_beet, f.azimuths, f.dt_fraction, f.toe_diameters)
    assert bb.PILES_PER_POINT["large"] == 1 and bb.VERIFY_RUNS["large"] == 3


def test_path_is_the_papers_table5_and_extends_by_the_same_step():
    path = bb.paper_path()
    assert list(path.group) == list("abcdefg")
    up = bb.extend_path(bb.extend_path(path, "high"), "high")
    assert list(up.group[-2:]) == ["g+1", "g+2"]
    assert np.allclose(up.iloc[-1][list(bb.FACTORS)].astype(float), [0.80, 1.00, 0.13])
    down = bb.extend_path(path, "low")
    assert down.group.iloc[0] == "a-1"
    assert np.allclose(down.iloc[0][list(bb.FACTORS)].astype(float), [0.35, 0.55, 0.04])


def test_path_extension_refuses_a_restitution_above_one():
    path = bb.paper_path()
    for _ in range(6):  # g+6 has e = 1.00
        path = bb.extend_path(path, "high")
    assert path.restitution.iloc[-1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="restitution"):
        bb.extend_path(path, "high")


def test_iso_response_point_is_on_the_level_set_and_nearest_the_centre():
    coded = central_composite(3, 6)
    theta = 30.0 + 2.0 * coded[:, 0] + 3.0 * coded[:, 1] + 1.0 * coded[:, 2]  # plane: nearest point known
    surf = fit_quadratic_surface(coded, theta, ("A", "B", "C"))
    pts, z = bb.iso_response(surf, 31.41)
    g = np.array([2.0, 3.0, 1.0])
    assert abs(surf.predict(z) - 31.41) < 1e-6
    assert np.allclose(z, g * 1.41 / (g @ g), atol=1e-4)
    assert len(pts) > 0 and np.all(np.abs(surf.predict(pts) - 31.41) < 0.1)


def test_measured_angles_come_from_reference_paper():
    assert bb.measured_angles() == (31.41, 31.76)


def test_pile_cli_refuses_bad_replicates(capsys):
    assert main(["pile", "lift", "--replicates", "0"]) == 2
    assert "--replicates" in capsys.readouterr().err
    assert main(["pile", "unload", "--lift-speed-mm-s", "100"]) == 2


def test_pile_cli_sets_the_measured_flank_in_beet_diameters():
    import argparse

    from beetdem.cli import run_repose as cli_pile

    args = argparse.Namespace(test="lift", quick=True, restitution=None, static_friction=None,
                              rolling_friction=None, beets=None, radius_mm=None,
                              lift_speed_mm_s=None, seed=0, replicates=1, toe_d=2.0, apex_d=0.5)
    (p,) = cli_pile.make_params(args)
    assert (p.toe_diameters, p.apex_diameters) == (2.0, 0.5)
    assert main(["pile", "lift", "--toe-d", "-1"]) == 2


def test_pile_cli_refuses_a_thread_count_this_process_does_not_have(capsys):
    import numba

    for bad in ("0", str(numba.config.NUMBA_NUM_THREADS + 1)):
        assert main(["pile", "lift", "--quick", "--threads", bad]) == 2
        assert "--threads" in capsys.readouterr().err


class _Built(Exception):
    pass


@pytest.mark.parametrize("which", ["lift", "unload"])
def test_a_pile_run_gives_its_thread_count_to_the_simulation(monkeypatch, which):
    """repose_run / unloading_run(params, threads=N) build their Simulation with N threads
    (stopped right after it is built); the default is one, as every sweep runs."""
    from beetdem.experiments import repose, unloading

    module, run, params = ((repose, bb.repose_run, repose_params("quick", n_beets=20)) if which == "lift"
                           else (unloading, bb.unloading_run, unloading_params("quick", n_beets=20)))
    seen = []

    def built(scene, **kw):
        seen.append(kw.get("threads"))
        raise _Built

    monkeypatch.setattr(module, "Simulation", built)
    for call in (lambda: run(params), lambda: run(params, threads=2)):
        with pytest.raises(_Built):
            call()
    assert seen == [1, 2]


@pytest.mark.slow
def test_a_small_pile_reads_the_same_on_one_and_on_two_threads():
    """The whole cylinder-lifting run — fill, lift, settle, measurement — is the same to the last
    bit on two threads as on one (the serial twins), timing aside (beetdem pile --threads)."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 Numba threads")
    p = repose_params("quick", n_beets=40, cylinder_radius=0.25, toe_diameters=0.0, apex_diameters=0.0)
    one, two = bb.repose_run(p), bb.repose_run(p, threads=2)
    untimed = lambda r: (r.angle_deg, r.std_deg, r.flank_angles_deg, r.retained_beets, r.dt_fraction,  # noqa: E731
                         [(n, why, t, steps, ke) for n, why, t, steps, _, ke in r.phases])
    assert untimed(two) == untimed(one)


def test_path_grows_until_it_brackets_the_measured_angle():
    below = [26.4, 23.3, 26.3, 27.0, 28.0, 28.8, 27.5]  # quick fidelity a-g: all below 31.41, best f
    assert bb.extension_side(below, 31.41, 5) == "high"
    assert bb.extension_side([35.0, 34.0, 33.0], 31.41, 2) == "high"   # falling path, all above
    assert bb.extension_side([30.0, 31.0, 32.0, 33.0], 31.41, 1) is None
    assert bb.extension_side([31.3, 32.0, 33.0], 31.41, 0) == "low"     # bracketed, best at an end


def test_reproduce_refuses_bad_jobs_and_falls_back_to_the_papers_beet_steel(tmp_path, capsys):
    from beetdem.cli.reproduce import beet_steel_values
    from beetdem.materials import BEET_STEEL

    assert main(["reproduce", "--jobs", "0", "--skip-beet-steel"]) == 2
    assert "--jobs" in capsys.readouterr().err
    steel, source = beet_steel_values(tmp_path)
    assert steel == BEET_STEEL and "paper" in source
    (tmp_path / "calibrated_beet_steel.csv").write_text("restitution,static_friction,rolling_friction\n0.5,0.7,0.05\n")
    steel, source = beet_steel_values(tmp_path)
    assert (steel.restitution, steel.static_friction, steel.rolling_friction) == (0.5, 0.7, 0.05)


def test_a_pile_run_reports_how_close_it_came_to_the_stability_guard():
    from beetdem.engine.simulation import MIN_STABILITY_RATIO
    from beetdem.experiments.repose import run_repose

    res = run_repose(repose_params("quick", n_beets=12, cylinder_radius=0.2, toe_diameters=0.0,
                                   apex_diameters=0.0))   # too low for the window in diameters
    assert MIN_STABILITY_RATIO <= res.min_stability_ratio < np.inf
    assert res.summary()["min_stability_ratio"] == res.min_stability_ratio
