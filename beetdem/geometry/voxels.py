"""Regular grids and exact inside/outside classification of a closed mesh.

A point is inside a closed, consistently oriented triangle mesh when a ray from
it crosses the surface an odd number of times (Jordan curve theorem in 3-D).
:func:`inside_mask` casts one ray per grid column along +x, finds where it
crosses the triangles (2-D point-in-triangle test in the y-z plane) and fills
the grid points between successive crossings.  It is exact up to rounding and
costs O(columns + crossings), so a 10⁶-voxel grid takes a fraction of a second.

Rays that meet an edge exactly are counted once by a tie rule that is
antisymmetric between the two faces sharing the edge; columns still left with an
odd number of crossings (a ray through a vertex) are re-classified with
trimesh's own containment query.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """Cell-centred regular grid: ``x_i = origin + (i + 1/2) · pitch`` [m]."""

    origin: np.ndarray
    pitch: float
    shape: tuple[int, int, int]

    def axis(self, k: int) -> np.ndarray:
        """Coordinates of the cell centres along axis ``k`` [m]."""
        return self.origin[k] + (np.arange(self.shape[k]) + 0.5) * self.pitch

    def points(self) -> np.ndarray:
        """All cell centres, (nx·ny·nz, 3) in C order [m]."""
        xs, ys, zs = (self.axis(k) for k in range(3))
        mesh = np.meshgrid(xs, ys, zs, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    @property
    def cell_volume(self) -> float:
        return float(self.pitch) ** 3


def grid_around(lower, upper, pitch: float, pad: int = 1, shift=(0.0, 0.0, 0.0)) -> Grid:
    """Grid of ``pitch`` [m] covering the box [lower, upper] plus ``pad`` cells.

    Cell centres lie on the lattice (ℤ + 1/2 + shift)·pitch, which is symmetric
    about the origin when ``shift`` is zero: a mesh and its mirror image are then
    sampled at mirror-image points (used by the canonical-frame invariance).
    ``shift`` (fractions of a cell, in [0, 1)) moves the lattice, e.g. for the
    randomly shifted grids of :mod:`beetdem.geometry.quality`.
    """
    if not (np.isfinite(pitch) and pitch > 0):
        raise ValueError(f"grid pitch must be > 0 m, got {pitch}")
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    shift = np.asarray(shift, dtype=float)
    # first centre (lo + 1/2 + shift)·pitch; the 1e-6 keeps rounding noise in the
    # bounds (e.g. of a rotated copy of a mesh) from adding or dropping a layer
    lo = np.floor(lower / pitch - 0.5 - shift + 1e-6) - pad
    hi = np.ceil(upper / pitch - 0.5 - shift - 1e-6) + pad
    shape = tuple(int(n) for n in (hi - lo + 1))
    if int(np.prod(shape)) > 60_000_000:
        raise ValueError(f"grid of pitch {pitch:g} m would have {int(np.prod(shape))} cells; use a coarser pitch")
    origin = (lo + shift) * pitch
    return Grid(origin=origin, pitch=float(pitch), shape=shape)


def _column_crossings(vertices: np.ndarray, faces: np.ndarray, grid: Grid):
    """(column index, crossing x) for every ray/face crossing; columns in C order of (j, k)."""
    _, ny, nz = grid.shape
    h = grid.pitch
    oy = grid.origin[1] + 0.5 * h
    oz = grid.origin[2] + 0.5 * h
    tri = vertices[faces]                                  # (F, 3, 3)
    y, z = tri[:, :, 1], tri[:, :, 2]
    j0 = np.ceil((y.min(axis=1) - oy) / h).astype(np.int64).clip(0, ny)
    j1 = np.floor((y.max(axis=1) - oy) / h).astype(np.int64).clip(-1, ny - 1)
    k0 = np.ceil((z.min(axis=1) - oz) / h).astype(np.int64).clip(0, nz)
    k1 = np.floor((z.max(axis=1) - oz) / h).astype(np.int64).clip(-1, nz - 1)
    nj = np.maximum(j1 - j0 + 1, 0)
    nk = np.maximum(k1 - k0 + 1, 0)
    count = nj * nk
    face = np.repeat(np.arange(len(faces)), count)
    if face.size == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    local = np.arange(face.size) - np.repeat(np.cumsum(count) - count, count)
    jj = j0[face] + local // nk[face]
    kk = k0[face] + local % nk[face]
    py = oy + jj * h
    pz = oz + kk * h
    # Edge functions computed on undirected edges (lower vertex index first) so
    # that two faces sharing an edge get bitwise opposite values.
    fv = faces[face]
    inside = np.ones(face.size, bool)
    weights = []
    sign = np.sign((y[face, 1] - y[face, 0]) * (z[face, 2] - z[face, 0])
                   - (z[face, 1] - z[face, 0]) * (y[face, 2] - y[face, 0]))
    for a, b in ((0, 1), (1, 2), (2, 0)):
        ia, ib = fv[:, a], fv[:, b]
        forward = ia < ib
        lo = np.where(forward, ia, ib)
        hi = np.where(forward, ib, ia)
        ya, za = vertices[lo, 1], vertices[lo, 2]
        yb, zb = vertices[hi, 1], vertices[hi, 2]
        e = (yb - ya) * (pz - za) - (zb - za) * (py - ya)
        e_dir = np.where(forward, e, -e)                  # edge function of the directed edge a→b
        e_pos = e_dir * sign
        tie = (e_pos == 0) & (np.where(forward, 1, -1) * sign > 0)
        inside &= (e_pos > 0) | tie
        weights.append(e_dir)
    inside &= sign != 0
    face, jj, kk, py, pz = face[inside], jj[inside], kk[inside], py[inside], pz[inside]
    # Barycentric weights (edge function of the edge opposite each vertex).
    w = [weights[1][inside], weights[2][inside], weights[0][inside]]
    total = w[0] + w[1] + w[2]
    x = tri[face, :, 0]
    xc = (w[0] * x[:, 0] + w[1] * x[:, 1] + w[2] * x[:, 2]) / total
    return jj * nz + kk, xc


def inside_mask(mesh, grid: Grid) -> np.ndarray:
    """Boolean (nx, ny, nz) array: cell centre inside the closed ``mesh``.

    ``mesh`` is a watertight :class:`trimesh.Trimesh` (see
    :func:`beetdem.geometry.mesh.check_mesh`).
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    nx, ny, nz = grid.shape
    col, xc = _column_crossings(vertices, faces, grid)
    xs = grid.axis(0)
    idx = np.searchsorted(xs, xc)                       # crossings below xs[idx:] ...
    diff = np.zeros((ny * nz, nx + 1), np.int64)
    np.add.at(diff, (col, idx), 1)
    below = np.cumsum(diff[:, :nx], axis=1)             # crossings with x < xs[i]
    mask = (below % 2 == 1)
    odd = np.flatnonzero(np.bincount(col, minlength=ny * nz) % 2 == 1)
    if odd.size:                                        # a ray through a vertex: ask trimesh
        jj, kk = np.divmod(odd, nz)
        pts = np.stack(np.broadcast_arrays(xs[None, :], grid.axis(1)[jj][:, None],
                                           grid.axis(2)[kk][:, None]), axis=-1).reshape(-1, 3)
        mask[odd] = np.asarray(mesh.contains(pts)).reshape(odd.size, nx)
    return mask.reshape(ny, nz, nx).transpose(2, 0, 1).copy()
