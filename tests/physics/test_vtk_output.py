"""VTK snapshots (beetdem.output.vtk): what a frame holds, that it reads back exactly, and that
writing frames changes nothing in the run it watches."""

import math
import xml.etree.ElementTree as ET
from argparse import Namespace

import numpy as np
import pytest

from beetdem.cli import UserError
from beetdem.cli import run_repose as cli_pile
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import CylinderWall, Motion, PlaneWall, rectangle
from beetdem.experiments.repose import repose_params, run_repose
from beetdem.output import VtkWriter, read_vtp, write_vtp
from tests.physics import engine_scenes as es

pytestmark = pytest.mark.physics

CYLINDER_RADIUS, CYLINDER_HEIGHT = 0.3, 0.5


def _scene():
    """A spinning asymmetric clump and six spheres falling into a lifted cylinder on a floor,
    with a tilted plate that moves: every wall kind, rotation and translation."""
    sc = es.scene(restitution=0.5, mu_s=0.5, mu_r=0.05, model="cdt")
    sc.add_wall(PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0)))
    sc.add_wall(CylinderWall(base=(0.0, 0.0, 0.01), radius=CYLINDER_RADIUS, height=CYLINDER_HEIGHT,
                             motion=Motion(velocity=(0.0, 0.0, 0.2))))
    sc.add_wall(rectangle((0.5, 0.0, 0.1), (0.0, 0.2, 1.0), (1.0, 0.0, 0.0), 0.3, 0.2,
                          motion=Motion(velocity=(0.1, 0.0, 0.0))))
    sc.add_body(es.asymmetric_clump(), (0.0, 0.0, 0.3), angular_velocity=(3.0, -2.0, 5.0),
                velocity=(0.1, 0.0, 0.0))
    for k in range(6):
        a = 2 * math.pi * k / 6
        sc.add_body(es.sphere(), (0.15 * math.cos(a), 0.15 * math.sin(a), 0.06 + 0.05 * k))
    return sc


def _state(sim):
    return [a.copy() for a in (sim.pos, sim.quat, sim.vel, sim.angmom, sim.elem_pos, sim.slot_hist)]


def test_a_frame_reads_back_bit_for_bit(tmp_path):
    rng = np.random.default_rng(3)
    points = rng.normal(size=(50, 3)) * 1e-3
    data = {"radius": rng.uniform(0.01, 0.05, 50), "body": rng.integers(0, 9, 50),
            "velocity": rng.normal(size=(50, 3))}
    frame = read_vtp(write_vtp(tmp_path / "p.vtp", points, point_data=data))
    assert np.array_equal(frame.points, points)
    assert np.array_equal(frame.cells, np.arange(50).reshape(-1, 1))
    for name, values in data.items():
        assert frame.point_data[name].dtype == values.dtype
        assert np.array_equal(frame.point_data[name], values), name
    tris = np.array([[0, 1, 2], [2, 3, 0]])
    mesh = read_vtp(write_vtp(tmp_path / "m.vtp", points[:4], triangles=tris,
                              cell_data={"wall": np.array([4, 7])}))
    assert np.array_equal(mesh.cells, tris) and np.array_equal(mesh.cell_data["wall"], [4, 7])


def test_a_frame_is_vtk_polydata_with_its_counts_declared(tmp_path):
    write_vtp(tmp_path / "m.vtp", np.eye(3), triangles=[[0, 1, 2]])
    root = ET.parse(tmp_path / "m.vtp").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "PolyData"
    piece = root.find("PolyData/Piece")
    assert (piece.get("NumberOfPoints"), piece.get("NumberOfPolys"), piece.get("NumberOfVerts")) == ("3", "1", "0")
    offsets = piece.find("Polys/DataArray[@Name='offsets']").text.split()
    assert offsets == ["3"]


def test_particle_frame_holds_each_elements_centre_radius_body_and_rigid_body_velocity(tmp_path):
    sim = Simulation(_scene())
    sim.run(0.01)
    writer = VtkWriter(tmp_path)
    writer.write(sim)
    frame = read_vtp(tmp_path / "particles_000000.vtp")
    assert np.array_equal(frame.points, sim.elem_pos)
    assert np.array_equal(frame.point_data["radius"], sim.elem_radius)
    assert np.array_equal(frame.point_data["body"], sim.elem_body)
    for e, b in enumerate(sim.elem_body):
        w, r = sim.omega[b], sim.elem_pos[e] - sim.pos[b]
        expected = sim.vel[b] + np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                                          w[0] * r[1] - w[1] * r[0]])
        assert frame.point_data["velocity"][e] == pytest.approx(expected, rel=1e-12, abs=1e-15)
        assert np.array_equal(frame.point_data["angular_velocity"][e], sim.omega[b])
    assert np.ptp(frame.point_data["velocity"][sim.elem_body == 0], axis=0).max() > 0.01  # it spins


def test_wall_frame_draws_every_wall_in_its_current_pose(tmp_path):
    sim = Simulation(_scene())
    sim.run(0.05)
    VtkWriter(tmp_path, cylinder_segments=24, plane_half_size=0.7).write(sim)
    frame = read_vtp(tmp_path / "walls_000000.vtp")
    wall = frame.cell_data["wall"]
    assert sorted(set(wall.tolist())) == [0, 1, 2]
    floor = frame.points[np.unique(frame.cells[wall == 0])]
    assert np.all(floor[:, 2] == 0.0) and np.ptp(floor[:, 0]) == pytest.approx(1.4)
    lifted = 0.2 * sim.time
    ring = frame.points[np.unique(frame.cells[wall == 1])]
    assert len(ring) == 48 and len(frame.cells[wall == 1]) == 48
    assert np.hypot(ring[:, 0], ring[:, 1]) == pytest.approx(np.full(48, CYLINDER_RADIUS), rel=1e-12)
    assert sorted(set(np.round(ring[:, 2], 12))) == pytest.approx(
        [0.01 + lifted, 0.01 + lifted + CYLINDER_HEIGHT], rel=1e-9)
    plate = frame.points[frame.cells[wall == 2]]
    assert np.array_equal(plate, sim.tri_cur)


def test_the_collection_lists_every_frame_with_its_time(tmp_path):
    sim = Simulation(_scene())
    writer = VtkWriter(tmp_path, every=40)
    writer.write(sim)
    sim.run(200 * sim.dt, observers=[writer])
    writer.write(sim)                          # the same step as the last observer call: skipped
    assert [s for _, s in writer.frames] == [0, 40, 80, 120, 160, 200]
    for series in ("particles", "walls"):
        entries = ET.parse(tmp_path / f"{series}.pvd").getroot().findall("Collection/DataSet")
        assert [float(e.get("timestep")) for e in entries] == [t for t, _ in writer.frames]
        assert all((tmp_path / e.get("file")).is_file() for e in entries)


def test_writing_frames_leaves_the_run_bit_for_bit_unchanged(tmp_path):
    plain = Simulation(_scene())
    plain.run(0.08)
    watched = Simulation(_scene())
    watched.run(0.08, observers=[VtkWriter(tmp_path, every=7)])
    for a, b in zip(_state(plain), _state(watched)):
        assert np.array_equal(a, b)


def test_a_watched_pile_run_gives_the_same_pile_and_angle(tmp_path):
    params = repose_params("quick", n_beets=12, cylinder_radius=0.15, toe_diameters=0.0,
                           apex_diameters=0.0)
    plain = run_repose(params)
    writer = VtkWriter(tmp_path, every=2000)
    watched = run_repose(params, observers=(writer,))
    assert watched.angle_deg == plain.angle_deg
    assert np.array_equal(watched.element_positions, plain.element_positions)
    assert [r.steps for r in watched.phases] == [r.steps for r in plain.phases]
    steps = sum(r.steps for r in plain.phases)
    assert writer.frames[0] == (0.0, 0) and writer.frames[-1][1] == steps   # initial and final state


def test_bad_writer_settings_are_refused(tmp_path):
    with pytest.raises(ValueError, match="interval"):
        VtkWriter(tmp_path, every=0)
    with pytest.raises(ValueError, match="plane_half_size"):
        VtkWriter(tmp_path, plane_half_size=0.0)
    with pytest.raises(ValueError, match="non-finite"):
        write_vtp(tmp_path / "x.vtp", np.array([[0.0, np.nan, 0.0]]))
    with pytest.raises(ValueError, match="rows"):
        write_vtp(tmp_path / "x.vtp", np.zeros((2, 3)), point_data={"radius": np.ones(3)})


def test_pile_command_refuses_vtk_output_from_several_workers(tmp_path):
    args = Namespace(test="lift", quick=True, restitution=None, static_friction=None,
                     rolling_friction=None, beets=None, radius_mm=None, toe_d=None, apex_d=None,
                     lift_speed_mm_s=None, seed=0, replicates=2, jobs=2, threads=1, json=False,
                     vtk=str(tmp_path), vtk_every=1000)
    with pytest.raises(UserError, match="--jobs 1"):
        cli_pile.run(args)


def test_pile_command_writes_one_series_per_replicate(tmp_path, capsys):
    args = Namespace(test="lift", quick=True, restitution=None, static_friction=None,
                     rolling_friction=None, beets=12, radius_mm=150.0, toe_d=0.0, apex_d=0.0,
                     lift_speed_mm_s=None, seed=4, replicates=1, jobs=1, threads=1, json=False,
                     vtk=str(tmp_path), vtk_every=10000)
    assert cli_pile.run(args) == 0
    out = capsys.readouterr().out
    assert f"VTK snapshots in {tmp_path / 'seed_4'}" in out and "seed 4:" in out
    entries = ET.parse(tmp_path / "seed_4" / "particles.pvd").getroot().findall("Collection/DataSet")
    assert len(entries) >= 3 and float(entries[0].get("timestep")) == 0.0
    last = read_vtp(tmp_path / "seed_4" / entries[-1].get("file"))
    assert len(last.points) == 12 * 14


def test_vtks_own_reader_reads_a_frame_as_written(tmp_path):
    """Where the VTK Python package is installed (not a dependency: the test skips without it),
    its XML PolyData reader gives the arrays bit for bit."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    sim = Simulation(_scene())
    sim.run(0.01)
    VtkWriter(tmp_path).write(sim)
    for name in ("particles_000000.vtp", "walls_000000.vtp"):
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(tmp_path / name))
        reader.Update()
        assert reader.GetErrorCode() == 0
        data, ours = reader.GetOutput(), read_vtp(tmp_path / name)
        assert np.array_equal(vtk_to_numpy(data.GetPoints().GetData()), ours.points)
        assert data.GetNumberOfVerts() + data.GetNumberOfPolys() == len(ours.cells)
        for arrays, theirs in ((ours.point_data, data.GetPointData()), (ours.cell_data, data.GetCellData())):
            for key, values in arrays.items():
                assert np.array_equal(vtk_to_numpy(theirs.GetArray(key)), values), key


def test_a_watched_roll_rolls_the_same_distance(tmp_path):
    from beetdem.experiments.roll import RollParams, run_roll

    plain = run_roll(RollParams())
    writer = VtkWriter(tmp_path, every=500)
    watched = run_roll(RollParams(), observers=(writer,))
    assert (watched.rolling_distance, watched.path_length, watched.rest_time) == (
        plain.rolling_distance, plain.path_length, plain.rest_time)
    assert writer.frames[0][1] == 0 and writer.frames[-1][0] == plain.rest_time


def test_run_command_writes_vtk_for_the_roll_only(tmp_path):
    from beetdem.cli import run as cli_run

    args = Namespace(experiment="drop", height_mm=None, restitution=None, static_friction=None,
                     rolling_friction=None, seed=0, replicates=1, shape="beet", radius_mm=None,
                     tilt_rate_deg_s=None, jobs=1, json=False, vtk=str(tmp_path), vtk_every=200)
    with pytest.raises(UserError, match="'roll' only"):
        cli_run.run(args)
