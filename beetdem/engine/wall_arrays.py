"""Pack wall objects into the flat arrays the kernels read (done once at set-up).

Mesh topology is precomputed here: global vertex and edge ids per triangle, the
triangles on each side of every edge, the triangles around every vertex, and a
*feature key* per face, edge and vertex used to carry tangential history.
Coplanar neighbouring faces share one key (a contact sliding across the
diagonal of a plate keeps its spring); creased edges and corner vertices get
keys of their own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beetdem.engine import fdot

from beetdem.engine.walls import (N_GEOM, WALL_CYLINDER, WALL_MESH, WALL_PLANE, CylinderWall,
                                  MeshWall, PlaneWall)


@dataclass
class WallArrays:
    kind: np.ndarray          # (nw,) int64
    material: np.ndarray      # (nw,) int64 material index
    geometry: np.ndarray      # (nw, 8) reference-pose parameters
    motion: np.ndarray        # (nw, 11)
    tri_start: np.ndarray     # (nw+1,) triangle range of each wall
    tri_ref: np.ndarray       # (nt, 3, 3) reference vertices
    tri_vert: np.ndarray      # (nt, 3) global vertex ids
    tri_edge: np.ndarray      # (nt, 3) global edge ids of edges 01, 12, 20
    tri_key: np.ndarray       # (nt,) face feature key
    edge_tris: np.ndarray     # (nedge, 2) triangles sharing the edge (-1: none)
    edge_verts: np.ndarray    # (nedge, 2)
    edge_key: np.ndarray      # (nedge,)
    vert_key: np.ndarray      # (nvert,)
    vert_tri_start: np.ndarray  # (nvert+1,) CSR of triangles around each vertex
    vert_tris: np.ndarray


def _plane_groups(v: np.ndarray, f: np.ndarray, tol: float) -> np.ndarray:
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    offsets = np.einsum("ij,ij->i", normals, v[f[:, 0]])
    group = -np.ones(len(f), dtype=np.int64)
    reps: list[tuple[np.ndarray, float]] = []
    for t, (n, d) in enumerate(zip(normals, offsets)):
        for g, (rn, rd) in enumerate(reps):
            dot = fdot.dot(n, rn)
            if abs(abs(dot) - 1.0) < tol and abs(d - np.sign(dot) * rd) < 1e-7:
                group[t] = g
                break
        else:
            group[t] = len(reps)
            reps.append((n, d))
    return group


def pack_walls(walls: list, material_index: dict[str, int]) -> WallArrays:
    nw = len(walls)
    kind = np.zeros(nw, np.int64)
    mat = np.zeros(nw, np.int64)
    geom = np.zeros((nw, N_GEOM))
    motion = np.zeros((nw, 11))
    tri_start = np.zeros(nw + 1, np.int64)
    tris, tverts, tedges, tkeys = [], [], [], []
    edge_tris, edge_verts, edge_group = [], [], []
    vert_group_sets: list[set] = []
    group_base = 0
    for w, wall in enumerate(walls):
        if wall.material not in material_index:
            raise ValueError(f"wall {wall.name!r}: unknown material {wall.material!r}")
        mat[w] = material_index[wall.material]
        motion[w] = wall.motion.as_row()
        if isinstance(wall, PlaneWall):
            kind[w] = WALL_PLANE
            geom[w] = wall.geometry_row()
        elif isinstance(wall, CylinderWall):
            kind[w] = WALL_CYLINDER
            geom[w] = wall.geometry_row()
        elif isinstance(wall, MeshWall):
            kind[w] = WALL_MESH
            v, f = wall.vertices, wall.faces
            vbase = len(vert_group_sets)
            group = _plane_groups(v, f, wall.coplanar_tolerance) + group_base
            vert_group_sets.extend(set() for _ in range(len(v)))
            local_edges: dict[tuple[int, int], int] = {}
            for t, face in enumerate(f):
                tri_id = len(tris)
                tris.append(v[face])
                tverts.append(face + vbase)
                tkeys.append(group[t])
                ids = []
                for a, b in ((face[0], face[1]), (face[1], face[2]), (face[2], face[0])):
                    key = (min(a, b), max(a, b))
                    if key not in local_edges:
                        local_edges[key] = len(edge_tris)
                        edge_tris.append([tri_id, -1])
                        edge_verts.append([key[0] + vbase, key[1] + vbase])
                        edge_group.append({group[t]})
                    else:
                        e = local_edges[key]
                        if edge_tris[e][1] != -1:
                            raise ValueError(f"mesh wall {wall.name!r}: non-manifold edge {key}")
                        edge_tris[e][1] = tri_id
                        edge_group[e].add(group[t])
                    ids.append(local_edges[key])
                tedges.append(ids)
                for vid in face:
                    vert_group_sets[vid + vbase].add(group[t])
            group_base = int(group.max()) + 1
        else:
            raise TypeError(f"unknown wall type {type(wall).__name__}")
        tri_start[w + 1] = len(tris)
    nt, ne, nv = len(tris), len(edge_tris), len(vert_group_sets)
    n_groups = group_base
    edge_key = np.array([next(iter(g)) if len(g) == 1 else n_groups + e
                         for e, g in enumerate(edge_group)], np.int64)
    vert_key = np.array([next(iter(g)) if len(g) == 1 else n_groups + ne + i
                         for i, g in enumerate(vert_group_sets)], np.int64)
    tri_vert = np.array(tverts, np.int64).reshape(nt, 3)
    counts = np.bincount(tri_vert.ravel(), minlength=nv) if nt else np.zeros(nv, np.int64)
    vstart = np.zeros(nv + 1, np.int64)
    vstart[1:] = np.cumsum(counts)
    vtris = np.zeros(vstart[-1], np.int64)
    fill = vstart[:-1].copy()
    for t in range(nt):
        for vid in tri_vert[t]:
            vtris[fill[vid]] = t
            fill[vid] += 1
    return WallArrays(
        kind=kind, material=mat, geometry=geom, motion=motion, tri_start=tri_start,
        tri_ref=np.array(tris, np.float64).reshape(nt, 3, 3), tri_vert=tri_vert,
        tri_edge=np.array(tedges, np.int64).reshape(nt, 3), tri_key=np.array(tkeys, np.int64),
        edge_tris=np.array(edge_tris, np.int64).reshape(ne, 2),
        edge_verts=np.array(edge_verts, np.int64).reshape(ne, 2), edge_key=edge_key,
        vert_key=vert_key, vert_tri_start=vstart, vert_tris=vtris)
