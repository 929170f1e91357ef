"""Snapshots of a simulation as VTK XML PolyData files, for ParaView or VisIt.

:class:`VtkWriter` is an observer (``every`` steps, called as ``writer(sim)``; pass it in
``observers=`` of :meth:`beetdem.engine.simulation.Simulation.run` or of an experiment).
Each call writes one frame:

* ``particles_<frame>.vtp`` — one vertex per element sphere at its centre [m], with the
  point arrays ``radius`` [m], ``body`` (body index), ``velocity`` [m/s] (the element
  centre's rigid-body velocity v + ω × (x_e − x_b)) and ``angular_velocity`` [rad/s] (its
  body's, world frame).  In ParaView: Glyph filter, sphere glyph, scale array ``radius``,
  scale factor 2 (a unit glyph has diameter 1).
* ``walls_<frame>.vtp`` — every wall in its current pose as triangles, with the cell array
  ``wall`` (wall index): a mesh as it is, a cylinder's lateral surface as
  ``cylinder_segments`` quads (two triangles each), an infinite plane as a square of half
  side ``plane_half_size`` [m] centred on the point of the plane nearest the elements' mean
  centre.

and rewrites ``particles.pvd`` and ``walls.pvd``, the collections that give each frame its
time [s], so that an interrupted run leaves a readable series.  The files are ASCII with
every float written by ``repr`` (17 significant digits: a frame reads back bit for bit,
:func:`read_vtp`); a 3,500-element frame is about 0.6 MB.  VTK's own ``vtkXMLPolyDataReader``
(VTK 9.7.2, session 17) reads every array bit for bit; the test that checks it skips where the
``vtk`` package (not a dependency) is not installed.

Writing reads the simulation's arrays and changes nothing in it: a run with a writer gives
the same state, bit for bit, as one without (tests/physics/test_vtk_output.py).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beetdem.engine.walls import WALL_CYLINDER, WALL_MESH, WALL_PLANE

__all__ = ["VtkWriter", "Frame", "read_vtp", "write_vtp", "particle_arrays", "wall_triangles"]

_VTK_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.int64): "Int64"}


def _format(values: np.ndarray) -> str:
    return " ".join(map(repr, values.ravel().tolist()))


def _data_array(parent, name: str | None, values: np.ndarray) -> None:
    values = np.asarray(values)
    vtk_type = _VTK_TYPES.get(values.dtype)
    if vtk_type is None:
        raise TypeError(f"array {name!r}: dtype {values.dtype} (need float64 or int64)")
    attrs = {"type": vtk_type, "format": "ascii"}
    if name is not None:
        attrs["Name"] = name
    if values.ndim == 2:
        attrs["NumberOfComponents"] = str(values.shape[1])
    ET.SubElement(parent, "DataArray", attrs).text = _format(values)


def write_vtp(path, points: np.ndarray, *, triangles: np.ndarray | None = None,
              point_data: dict | None = None, cell_data: dict | None = None) -> Path:
    """Write one VTK XML PolyData file: ``points`` (n, 3) [m]; with ``triangles`` (k, 3) point
    indices the cells are those triangles, else one vertex cell per point.  ``point_data`` /
    ``cell_data``: name → array of n / of the cells' count rows (float64 or int64, 1-D or
    (rows, components)).  Returns the path."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(points)
    if not np.all(np.isfinite(points)):
        raise ValueError(f"{path}: non-finite point coordinates")
    if triangles is None:
        cells, kind = np.arange(n, dtype=np.int64).reshape(-1, 1), "Verts"
    else:
        cells, kind = np.asarray(triangles, dtype=np.int64).reshape(-1, 3), "Polys"
        if len(cells) and (cells.min() < 0 or cells.max() >= n):
            raise ValueError(f"{path}: triangle vertex index out of range 0..{n - 1}")
    root = ET.Element("VTKFile", {"type": "PolyData", "version": "1.0", "byte_order": "LittleEndian",
                                  "header_type": "UInt64"})
    piece = ET.SubElement(ET.SubElement(root, "PolyData"), "Piece", {
        "NumberOfPoints": str(n), "NumberOfVerts": str(len(cells) if kind == "Verts" else 0),
        "NumberOfLines": "0", "NumberOfStrips": "0",
        "NumberOfPolys": str(len(cells) if kind == "Polys" else 0)})
    for tag, data, rows in (("PointData", point_data, n), ("CellData", cell_data, len(cells))):
        section = ET.SubElement(piece, tag)
        for name, values in (data or {}).items():
            values = np.asarray(values)
            if len(values) != rows:
                raise ValueError(f"{path}: {tag} array {name!r} has {len(values)} rows, need {rows}")
            _data_array(section, name, values)
    _data_array(ET.SubElement(piece, "Points"), None, points)
    topology = ET.SubElement(piece, kind)
    _data_array(topology, "connectivity", cells.ravel())
    _data_array(topology, "offsets", np.arange(1, len(cells) + 1, dtype=np.int64) * cells.shape[1])
    path = Path(path)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path


@dataclass
class Frame:
    """What :func:`read_vtp` returns: points (n, 3), cells (k, m) point indices (m = 1 for
    vertices, 3 for triangles), and the point and cell arrays by name."""

    points: np.ndarray
    cells: np.ndarray
    point_data: dict = field(default_factory=dict)
    cell_data: dict = field(default_factory=dict)


def _parse_array(elem) -> np.ndarray:
    dtype = {"Float64": np.float64, "Int64": np.int64}[elem.get("type")]
    text = (elem.text or "").split()
    values = np.array([float(v) for v in text] if dtype is np.float64 else [int(v) for v in text],
                      dtype=dtype)
    comps = int(elem.get("NumberOfComponents", "1"))
    return values.reshape(-1, comps) if comps > 1 else values


def read_vtp(path) -> Frame:
    """Read a file written by :func:`write_vtp` (ASCII PolyData of one piece)."""
    piece = ET.parse(path).getroot().find("PolyData/Piece")
    points = _parse_array(piece.find("Points/DataArray"))
    topo = piece.find("Verts") if int(piece.get("NumberOfVerts")) else piece.find("Polys")
    arrays = {a.get("Name"): _parse_array(a) for a in topo.findall("DataArray")}
    offsets = arrays["offsets"]
    width = int(offsets[0]) if len(offsets) else 1
    cells = arrays["connectivity"].reshape(-1, width)
    return Frame(points=points.reshape(-1, 3), cells=cells,
                 point_data={a.get("Name"): _parse_array(a) for a in piece.find("PointData")},
                 cell_data={a.get("Name"): _parse_array(a) for a in piece.find("CellData")})


def particle_arrays(sim) -> tuple[np.ndarray, dict]:
    """(element centres (ne, 3) [m], point arrays) of ``sim``'s current state (module
    docstring); ``velocity`` is v_b + ω_b × (x_e − x_b)."""
    centres = sim.elem_pos.copy()
    b = sim.elem_body
    arm = centres - sim.pos[b]
    velocity = sim.vel[b] + np.cross(sim.omega[b], arm)
    return centres, {"radius": sim.elem_radius.copy(), "body": b.astype(np.int64),
                     "velocity": velocity, "angular_velocity": sim.omega[b].copy()}


def _tangent_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.sqrt(u @ u)
    return u, np.cross(axis, u)


def wall_triangles(sim, plane_half_size: float = 1.0, cylinder_segments: int = 48):
    """(vertices (nv, 3) [m], triangles (nt, 3), wall index per triangle) of every wall of
    ``sim`` in its current pose (module docstring)."""
    kind, geom, tri_start = sim.walls.kind, sim.wall_geom_cur, sim.walls.tri_start
    verts, tris, owner = [], [], []
    base = 0
    centre = sim.elem_pos.mean(axis=0) if len(sim.elem_pos) else np.zeros(3)
    for w in range(len(kind)):
        if kind[w] == WALL_MESH:
            t = sim.tri_cur[tri_start[w]:tri_start[w + 1]]
            v, f = t.reshape(-1, 3), np.arange(3 * len(t)).reshape(-1, 3)
        elif kind[w] == WALL_PLANE:
            point, normal = geom[w, 0:3], geom[w, 3:6]
            c = centre - ((centre - point) @ normal) * normal
            u, s = _tangent_basis(normal)
            h = plane_half_size
            v = np.array([c - h * u - h * s, c + h * u - h * s, c + h * u + h * s, c - h * u + h * s])
            f = np.array([[0, 1, 2], [0, 2, 3]])
        elif kind[w] == WALL_CYLINDER:
            base_pt, axis, radius, height = geom[w, 0:3], geom[w, 3:6], geom[w, 6], geom[w, 7]
            u, s = _tangent_basis(axis)
            phi = np.linspace(0.0, 2.0 * np.pi, cylinder_segments, endpoint=False)
            ring = radius * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * s)
            v = np.concatenate([base_pt + ring, base_pt + height * axis + ring])
            k = np.arange(cylinder_segments)
            k1 = (k + 1) % cylinder_segments
            m = cylinder_segments
            f = np.concatenate([np.column_stack([k, k1, m + k1]), np.column_stack([k, m + k1, m + k])])
        else:
            raise ValueError(f"wall {w}: unknown kind {kind[w]}")
        verts.append(v)
        tris.append(f + base)
        owner.append(np.full(len(f), w, np.int64))
        base += len(v)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    return np.concatenate(verts), np.concatenate(tris).astype(np.int64), np.concatenate(owner)


def _write_collection(path: Path, entries: list[tuple[float, str]]) -> None:
    root = ET.Element("VTKFile", {"type": "Collection", "version": "1.0", "byte_order": "LittleEndian"})
    coll = ET.SubElement(root, "Collection")
    for t, name in entries:
        ET.SubElement(coll, "DataSet", {"timestep": repr(float(t)), "group": "", "part": "0",
                                        "file": name})
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


class VtkWriter:
    """Observer writing a frame every ``every`` steps into ``directory`` (created; module
    docstring).  ``walls=False`` writes the particles only.  :meth:`write` writes a frame
    at once (e.g. the initial or the final state); ``frames`` lists (time [s], step) of the
    frames written."""

    def __init__(self, directory, every: int = 1000, *, walls: bool = True,
                 plane_half_size: float = 1.0, cylinder_segments: int = 48):
        if int(every) < 1:
            raise ValueError(f"VTK output interval must be >= 1 step, got {every}")
        if not plane_half_size > 0:
            raise ValueError(f"plane_half_size must be > 0 m, got {plane_half_size}")
        if int(cylinder_segments) < 3:
            raise ValueError(f"cylinder_segments must be >= 3, got {cylinder_segments}")
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.every = int(every)
        self.walls = walls
        self.plane_half_size = float(plane_half_size)
        self.cylinder_segments = int(cylinder_segments)
        self.frames: list[tuple[float, int]] = []
        self._series: dict[str, list[tuple[float, str]]] = {"particles": [], "walls": []}

    def __call__(self, sim) -> None:
        self.write(sim)

    def write(self, sim) -> None:
        """Write ``sim``'s current state as the next frame (skipped if a frame of this step
        was already written, so a final :meth:`write` after an observer call is harmless)."""
        if self.frames and self.frames[-1][1] == sim.step_count:
            return
        index = len(self.frames)
        centres, data = particle_arrays(sim)
        name = f"particles_{index:06d}.vtp"
        write_vtp(self.directory / name, centres, point_data=data)
        self._series["particles"].append((sim.time, name))
        if self.walls:
            verts, tris, owner = wall_triangles(sim, self.plane_half_size, self.cylinder_segments)
            name = f"walls_{index:06d}.vtp"
            write_vtp(self.directory / name, verts, triangles=tris, cell_data={"wall": owner})
            self._series["walls"].append((sim.time, name))
        for series, entries in self._series.items():
            if entries:
                _write_collection(self.directory / f"{series}.pvd", entries)
        self.frames.append((sim.time, sim.step_count))
