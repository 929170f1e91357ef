"""Checks of the benchmark helpers (not of any timing).

Not collected by the default ``pytest`` (testpaths = tests); run explicitly:
``python3 -m pytest -n 0 bench/test_bench_tools.py``.  Needs neither
LIGGGHTS nor Yade.
"""

from __future__ import annotations

import os
import shutil
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _clump_fill as cf  # noqa: E402
import _beetdem_pile as bp  # noqa: E402
import _clump_template as ct  # noqa: E402
import _liggghts as lg  # noqa: E402
import pile_benchmark as pb  # noqa: E402

pytestmark = pytest.mark.property

# Excerpt of a real LIGGGHTS 3.8.0 log of in.s1_time (N = 2000), two of three runs.
TIME_LOG = """\
    Step    Atoms         KinEng            rke           cavg            CPU 
    6000     2000    0.028631574    0.038058306          4.272              0 
    8000     2000   0.0015982863   0.0094906927          4.288       1.141269 
Loop time of 1.14127 on 1 procs for 2000 steps with 2000 atoms, finish time Sun Dec 13 01:15:17 2026
Neighbor list builds = 12
Dangerous builds = 0
    Step    Atoms         KinEng            rke           cavg            CPU 
    8000     2000   0.0015982863   0.0094906927          4.288              0 
   10000     2000   0.0018379311    0.022839915          4.285      1.1402484 
Loop time of 1.14025 on 1 procs for 2000 steps with 2000 atoms, finish time Sun Dec 13 01:15:18 2026
Dangerous builds = 2
"""


def test_loop_time_lines_give_particle_steps_per_second():
    loops = lg.parse_loop_times(TIME_LOG)
    assert [(t.seconds, t.procs, t.steps, t.atoms) for t in loops] == [
        (1.14127, 1, 2000, 2000), (1.14025, 1, 2000, 2000)]
    assert loops[0].particle_steps_per_s == pytest.approx(2000 * 2000 / 1.14127)


def test_thermo_blocks_are_split_per_run_with_named_columns():
    runs = lg.parse_thermo_runs(TIME_LOG)
    assert len(runs) == 2
    assert [row["cavg"] for row in runs[0]] == [4.272, 4.288]
    assert runs[1][-1]["Step"] == 10000 and runs[1][-1]["KinEng"] == pytest.approx(0.0018379311)
    assert lg.dangerous_builds(TIME_LOG) == 2


def test_copied_shared_inputs_match_their_provenance_hashes():
    assert lg.verify_inputs() == []


def test_an_edited_copy_is_detected(tmp_path, monkeypatch):
    for name in lg.SHARED_FILES:
        shutil.copyfile(os.path.join(lg.INPUT_DIR, name), tmp_path / name)
    with open(tmp_path / "common_liggghts.in", "a", encoding="utf-8") as fh:
        fh.write("# an innocent-looking edit\n")
    monkeypatch.setattr(lg, "INPUT_DIR", str(tmp_path))
    assert lg.verify_inputs() == ["common_liggghts.in: body differs from the shared original (sha256 mismatch)"]


def test_geometric_contact_count_counts_pairs_for_both_partners_and_walls():
    xyzr = np.array([[0.5, 0.5, 0.03, 0.04],      # overlaps the floor and sphere 2
                     [0.5, 0.5, 0.109, 0.04],     # centre distance 0.079 < 0.08
                     [0.5, 0.7, 0.5, 0.04],       # free
                     [1.47, 0.7, 0.5, 0.04]])     # overlaps the wall x = 1.5
    c = lg.count_contacts(xyzr)
    assert (c["pairs"], c["wall_contacts"]) == (1, 2)
    assert c["pair_contacts_per_particle"] == pytest.approx(0.5)
    assert c["wall_contacts_per_particle"] == pytest.approx(0.5)


def _tiny_pile(tmp_path, n=12):
    """n spheres of 20–56 mm on a loose lattice, each resting on the floor of the box."""
    rng = np.random.default_rng(7)
    i = np.arange(n)
    r = rng.uniform(0.020, 0.056, n)
    xyzr = np.column_stack([0.2 + 0.12 * (i % 4), 0.2 + 0.12 * (i // 4), r, r])
    path = tmp_path / "settled_tiny.txt"
    np.savetxt(path, xyzr, fmt="%.9f")
    return str(path), xyzr


def test_beetdem_pile_scene_is_the_decks_box_of_five_beet_planes(tmp_path):
    _, xyzr = _tiny_pile(tmp_path)
    scene = bp.pile_scene(xyzr)
    assert len(scene.bodies) == len(xyzr) and all(b.template.n_elements == 1 for b in scene.bodies)
    walls = {(tuple(map(float, w.point)), tuple(map(float, w.normal))) for w in scene.walls}
    assert walls == {((0, 0, 0), (0, 0, 1)), ((0, 0, 0), (1, 0, 0)), ((1.5, 0, 0), (-1, 0, 0)),
                     ((0, 0, 0), (0, 1, 0)), ((0, 1.5, 0), (0, -1, 0))}
    assert {w.material for w in scene.walls} == {"beet"}          # "primitive type 1"
    inter = scene.interactions[("beet", "beet")]
    assert (inter.restitution, inter.static_friction, inter.rolling_friction,
            inter.rolling_model) == (0.534, 0.728, 0.08, "cdt")
    assert bp.DT == pytest.approx(2.55487e-4, rel=1e-5)


def test_pile_file_with_a_negative_radius_is_refused(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("0.5 0.5 0.1 0.03\n0.7 0.5 0.1 -0.03\n")
    with pytest.raises(ValueError, match="radius must be > 0"):
        bp.read_xyzr(str(path))


def test_beetdem_hook_times_the_steps_and_counts_contacts_like_contact_atom(tmp_path):
    path, xyzr = _tiny_pile(tmp_path)
    rec = pb.run_beetdem(path, 50, 1)
    assert rec["elements"] == len(xyzr) and rec["runs"][0]["steps"] == 50
    assert rec["element_steps_per_s"] == pytest.approx(len(xyzr) * 50 / rec["runs"][0]["wall_s"])
    assert rec["steps_total"] == 1 + bp.DEFAULT_SETTLE_STEPS + 50
    # the lattice spacing (120 mm) exceeds two radii (<= 112 mm): nobody touches anybody
    assert rec["contacts_per_element"] == 0.0
    assert rec["wall_contacts_per_element"] == pytest.approx(1.0)   # every sphere on the floor


def test_contacts_per_element_counts_each_pair_for_both_partners(tmp_path):
    from beetdem.engine.simulation import Simulation

    xyzr = np.array([[0.5, 0.5, 0.5, 0.04], [0.5, 0.5, 0.579, 0.04], [0.9, 0.9, 0.5, 0.04]])
    sim = Simulation(bp.pile_scene(xyzr), dt=bp.DT, skin=bp.SKIN, threads=1)
    pairs, walls = bp.contacts_per_element(sim)
    assert (pairs, walls) == (pytest.approx(2 / 3), 0.0)


def test_a_missing_pile_file_is_reported_not_raised(tmp_path):
    out = pb.time_beetdem(str(tmp_path / "missing.txt"), [1, 2])
    assert {k: v["status"] for k, v in out.items()} == {"1": "failed", "2": "failed"}


def test_bitwise_identity_compares_the_final_digests_of_the_thread_counts():
    ok = lambda d: {"status": "ok", "positions_sha256": d}  # noqa: E731
    assert pb.bitwise_identical({"1": ok("a"), "2": ok("a")}) is True
    assert pb.bitwise_identical({"1": ok("a"), "2": ok("b")}) is False
    assert pb.bitwise_identical({"1": ok("a"), "2": {"status": "over budget"}}) is None


def test_missing_liggghts_prints_the_install_hint(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(lg, "find_liggghts", lambda: None)
    assert pb.main(["--quick", "--no-json", "--workdir", str(tmp_path)]) == 0
    assert "skipped: liggghts not installed (apt-get install liggghts)" in capsys.readouterr().out


def test_stand_in_clump_has_the_papers_radius_statistics_and_envelope():
    t = ct.stand_in()
    s = ct.summary(t)
    assert s["elements"] == 14
    assert (s["r_min_m"], s["r_max_m"]) == (0.020, 0.056)           # section 2.1.2
    assert s["r_mean_m"] == pytest.approx(0.04164, abs=5e-5)        # section 2.1.2
    assert s["extent_xyz_m"][0] == pytest.approx(0.200, abs=0.002)  # length ~200 mm (brief)
    assert max(s["extent_xyz_m"][1:]) == pytest.approx(0.133, abs=0.002)  # 133.21 mm (2.1.1)


def test_clump_csv_in_millimetres_is_read_in_metres(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("x_mm,y_mm,z_mm,r_mm\n0,0,0,56\n10,0,0,20\n")
    np.testing.assert_allclose(ct.read_clump_csv(str(path)), [[0, 0, 0, 0.056], [0.01, 0, 0, 0.02]])


def test_clump_csv_with_a_nonpositive_radius_is_refused(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("0,0,0,0.05\n0.01,0,0,-0.02\n")
    with pytest.raises(ValueError, match="radius must be > 0"):
        ct.read_clump_csv(str(path))


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_random_quaternions_give_proper_rotations(seed):
    r = cf.rotation_matrix(cf.random_quaternion(np.random.default_rng(seed)))
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 12))
def test_clump_fill_has_no_overlap_and_stays_inside_the_cylinder(seed, n):
    template, radius, gap = ct.stand_in(), 0.3, 1e-3
    fill = cf.fill_cylinder(template, n, radius, seed=seed, gap=gap)
    s, k = fill.spheres, len(template)
    assert np.all(np.hypot(s[:, 0], s[:, 1]) + s[:, 3] <= radius - gap + 1e-12)
    assert np.all(s[:, 2] - s[:, 3] >= gap - 1e-12)
    d = np.linalg.norm(s[:, None, :3] - s[None, :, :3], axis=2) - s[:, None, 3] - s[None, :, 3]
    other = (np.arange(len(s)) // k)[:, None] != (np.arange(len(s)) // k)[None, :]
    assert np.all(d[other] >= gap - 1e-12)
    # each placed clump is the template moved rigidly
    for i in range(n):
        body = (s[i * k:(i + 1) * k, :3] - fill.centres[i]) @ cf.rotation_matrix(fill.quats[i])
        np.testing.assert_allclose(body, template[:, :3], atol=1e-12)


def test_clump_fill_refuses_a_cylinder_narrower_than_the_clump():
    with pytest.raises(ValueError, match="bounding radius"):
        cf.fill_cylinder(ct.stand_in(), 3, 0.1, seed=0)


def test_yade_and_beetdem_sides_use_the_same_time_step():
    import _yade_law as yl

    assert yl.time_step() == pytest.approx(bp.DT, rel=1e-12)


def test_clump_scene_places_each_template_element_rigidly(tmp_path):
    import clump_benchmark as cb
    from beetdem.engine.simulation import Simulation
    from beetdem.geometry import representative_beet_template

    t = representative_beet_template()
    fill = cf.fill_cylinder(cb.template_array(t), 3, 0.4, seed=3)
    sim = Simulation(cb.clump_scene(t, fill.centres, fill.quats), dt=bp.DT, threads=1)
    np.testing.assert_allclose(sim.elem_pos, fill.spheres[:, :3], atol=1e-12)
    np.testing.assert_array_equal(sim.elem_radius, fill.spheres[:, 3])
    assert [w.material for w in sim.scene.walls] == ["steel"]


def test_yade_sphere_file_must_hold_whole_clumps(tmp_path):
    import yade_clump_pile as ycp

    path = tmp_path / "s.txt"
    path.write_text("# x y z r\n" + "0 0 0.1 0.02\n" * 15)
    with pytest.raises(ValueError, match="not a multiple of --clump-size 14"):
        ycp.read_spheres(str(path), 14)
    assert len(ycp.read_spheres(str(path), 5)) == 15


# ----------------------------------------------------------------------------- perf_kernels
def test_perf_kernels_names_a_numba_symbol_by_its_own_function():
    import perf_kernels as pk
    mangled = ("_ZN7beetdem6engine9integrate21_rolling_impulse_bodyB3v81B56c8tJTIeFIjxB2IKSgI4"
               "CrvQCk0Z4yRYcWsBAK4JJIqUWsIgmAA_3d_3dEbdddddddddddd")
    assert pk.short_name(mangled) == "_rolling_impulse_body"
    assert pk.short_name("__sincos_fma") == "__sincos_fma"


def test_perf_kernels_maps_every_function_of_the_step_loop_to_an_address(tmp_path):
    """The perf map covers the code advance() runs, each loop body labelled by its kernel."""
    import subprocess
    code = (
        "import os, sys; sys.path.insert(0, %r)\n"
        "import perf_kernels as pk\n"
        "from beetdem.experiments import drop\n"
        "from beetdem.engine.simulation import Simulation\n"
        "from beetdem.engine import contacts\n"
        "from beetdem._jit import serial\n"
        "sim = Simulation(drop.build_scene(drop.DropParams(height=0.05)))\n"
        "sim.advance(2)\n"
        "path, labels = pk.write_perf_map(sim._k.advance, [('pair_forces', serial(contacts.pair_forces))])\n"
        "rows = [l.split() for l in open(path)]\n"
        "os.remove(path)\n"
        "print(len(rows), sum(r[2].startswith('pair_forces:') for r in rows))\n"
    ) % os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))   # fresh: Numba keeps the modules
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    n_rows, n_pair = map(int, out.stdout.split())
    assert n_rows > 5 and n_pair >= 1


def test_ccd_piles_study_with_the_committed_piles_only_gives_table8():
    """bench/ccd_piles_study.py rebuilt from the committed 3 piles per run fits the model that
    Table 8 reports (pile angles are stored to 4 decimals, hence the tolerance)."""
    import pandas as pd

    import ccd_piles_study as cps
    from beetdem.reference import reference_dir

    t7 = pd.read_csv(reference_dir("regenerated") / "table7.csv")
    t8 = pd.read_csv(reference_dir("regenerated") / "table8.csv").set_index("source")
    t = cps.study_table(t7, cps.committed_piles(t7), 31.41)
    assert np.allclose(t.simulated_angle_deg, t7.simulated_angle_deg, atol=1e-4)
    an = cps.anova_both(t)
    y = an[an.model == "Y_pct"].set_index("source")
    for src in ("Model", "Residual", "Lack of fit", "Pure error"):
        assert y.loc[src, "sum_of_squares"] == pytest.approx(t8.loc[src, "sum_of_squares"], rel=1e-3)
    assert y.loc["Model", "p_value"] == pytest.approx(t8.loc["Model", "p_value"], abs=1e-3)


def test_pile_profile_ring_profile_is_the_highest_point_per_ring():
    """bench/pile_profile_study.py: two spheres 0.02 and 0.12 m from the axis land in rings
    0 and 2 of 50 mm; an empty ring is NaN."""
    import pile_profile_study as pps

    c = np.array([[0.02, 0.0, 0.10], [0.0, 0.12, 0.30], [0.0, -0.01, 0.05]])
    r = np.array([0.05, 0.04, 0.05])
    prof = pps.ring_profile(c, r, width=0.05, r_max=0.2)
    assert prof[0] == pytest.approx(0.15) and prof[2] == pytest.approx(0.34)
    assert np.isnan(prof[1]) and np.isnan(prof[3])


def test_pile_profile_windows_in_length_and_in_fractions_agree_on_a_cone():
    """On a cone of spheres, the window in beet diameters and the 15-85 % window read the same
    flank (within the cone's roughness); a window longer than the pile is not read (NaN)."""
    import pile_profile_study as pps
    from beetdem.measure.synthetic import cone_of_spheres

    c, r = cone_of_spheres(np.radians(32.0), 0.6, 0.02, 0.04, candidates=30000, seed=1)
    frac = pps._window_angles(c, r, 0.15, 0.85, azimuths=2)
    absolute = pps._window_angles(c, r, 0.0, 1.0, 0.10, 0.08, azimuths=2)
    assert abs(np.mean(frac) - np.mean(absolute)) < 1.5
    none = pps._window_angles(c, r, 0.0, 1.0, 0.4, 0.4, azimuths=1)
    assert np.isnan(none).all()


def test_repose_benchmark_runs_end_to_end_without_yade():
    """The script's warm-up and timed piles are measured (a 12-beet heap has no stable window
    in root diameters unless its margins are zero: broken from session 10 to 20 unnoticed)."""
    import subprocess
    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run([sys.executable, os.path.join(here, "repose_benchmark.py"), "--no-yade", "--no-json",
                          "--n-beets", "40", "--radius-mm", "250"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "beetdem: 40 beets, r = 0.25 m" in out.stdout


def test_threading_layers_benchmark_runs_and_compares_the_final_states():
    """bench/threading_layers.py runs the serial twins and one layer on two threads and finds
    the same final state (a few steps only: this checks the script, it times nothing)."""
    import subprocess
    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run([sys.executable, os.path.join(here, "threading_layers.py"), "--layers", "workqueue",
                          "--warm", "2", "--chunks", "2", "--steps", "3"], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "workqueue 2 thread(s)" in out.stdout
    assert "final state the same in every case: yes" in out.stdout
