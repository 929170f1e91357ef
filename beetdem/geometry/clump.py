"""Multi-sphere filling of a watertight mesh: N spheres with radii in [rmin, rmax].

Two stages, both in the canonical body frame of the mesh (:mod:`.mesh`):

1. *Greedy inscribed spheres.*  The mesh is voxelised (exact ray parity,
   :mod:`.voxels`); the Euclidean distance transform of the solid (scipy.ndimage),
   D(p) − h/2 (h the voxel pitch; the half cell because the surface lies between
   an inside and an outside cell centre), is the radius of the largest sphere
   centred at p that stays inside.  Each step adds the sphere, centred on a solid
   cell with radius clip(D − h/2, rmin, rmax), that covers the most solid not yet
   covered (see :func:`_greedy`).
2. *Optimisation.*  Centres and radii are moved to minimise the volume mismatch
   between the union of spheres and the solid: the symmetric difference

       J = Σ_p h³ (u(p) − m(p))²,   u(p) = σ(max_i (r_i − |p − c_i|)/w),

   over the cells p of a padded grid, m(p) ∈ {0, 1} the solid's indicator and σ
   a C¹ smoothstep from 0 to 1 over [−1, 1] (u is a smoothed indicator of the
   union, 1/2 on its sharp surface, over a shell of half-width w = h), plus
   λ·((V_u − V)/V)² with V_u = h³ Σ_p u(p), which keeps the union's volume at the
   solid's (λ = ``volume_weight``, default 1).  L-BFGS-B (scipy.optimize)
   minimises J/V + λ(…)² with the analytic gradient, keeping every radius in
   [rmin, rmax].

The ``seed`` only adds a tiny (10⁻³ h) deterministic perturbation to the greedy
centres before the optimisation (it breaks exact ties on symmetric shapes); the
result is a deterministic function of (mesh, parameters, seed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft as sp_fft
from scipy import ndimage, optimize

from beetdem._jit import kernel

from .mesh import check_mesh, to_principal_frame
from .voxels import grid_around, inside_mask


@dataclass(frozen=True)
class ClumpParameters:
    """Inputs of :func:`fill_spheres` (SI units).

    n_spheres N ≥ 1; rmin ≤ rmax [m]; pitch voxel size [m] (default: the
    solid's longest extent / 48); max_iter L-BFGS-B iterations (0: greedy only);
    volume_weight λ of the net-volume term (module docstring); seed for the
    tie-breaking perturbation.
    """

    n_spheres: int
    rmin: float
    rmax: float
    pitch: float | None = None
    max_iter: int = 300
    volume_weight: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        if int(self.n_spheres) != self.n_spheres or self.n_spheres < 1:
            raise ValueError(f"number of spheres must be an integer >= 1, got {self.n_spheres}")
        if not (np.isfinite(self.rmin) and self.rmin > 0):
            raise ValueError(f"rmin must be > 0 m, got {self.rmin}")
        if not (np.isfinite(self.rmax) and self.rmax >= self.rmin):
            raise ValueError(f"rmin must not exceed rmax: rmin = {self.rmin} m > rmax = {self.rmax} m")
        if self.pitch is not None and not (np.isfinite(self.pitch) and self.pitch > 0):
            raise ValueError(f"voxel pitch must be > 0 m, got {self.pitch}")
        if not (np.isfinite(self.volume_weight) and self.volume_weight >= 0):
            raise ValueError(f"volume_weight must be >= 0, got {self.volume_weight}")
        if self.max_iter < 0:
            raise ValueError(f"max_iter must be >= 0, got {self.max_iter}")

    def as_dict(self) -> dict:
        return dict(n_spheres=int(self.n_spheres), rmin=float(self.rmin), rmax=float(self.rmax),
                    pitch=None if self.pitch is None else float(self.pitch),
                    max_iter=int(self.max_iter), volume_weight=float(self.volume_weight),
                    seed=int(self.seed))


@dataclass(frozen=True)
class Clump:
    """Spheres filling a solid, in the solid's canonical body frame.

    centres (N, 3) [m]; radii (N,) [m]; pitch the voxel size used [m];
    objective the final objective J/V + λ((V_u − V)/V)² (module docstring) [-];
    iterations the L-BFGS-B iterations used;
    frame the :class:`~.mesh.PrincipalFrame` of the input mesh;
    mesh the checked input mesh in its body frame.
    """

    centres: np.ndarray
    radii: np.ndarray
    pitch: float
    objective: float
    iterations: int
    frame: object
    mesh: object
    parameters: ClumpParameters


def _ball(radius: float, h: float) -> np.ndarray:
    """Cells of pitch h whose centres lie within ``radius`` of a cell centre (odd cube)."""
    k = int(np.floor(radius / h))
    ax = np.arange(-k, k + 1) * h
    return (ax[:, None, None] ** 2 + ax[None, :, None] ** 2 + ax[None, None, :] ** 2 <= radius * radius)


def _greedy(body, params: ClumpParameters, h: float):
    """Stage 1: greedy inscribed spheres that each cover the most uncovered solid.

    On a grid of pitch h_g = max(h, rmin/4), every solid cell p is a candidate
    centre with radius r(p) = clip(D(p) − h_g/2, rmin, rmax).  Each step takes the
    candidate whose ball holds the most uncovered solid cells minus the cells
    outside the solid (ball sums by FFT convolution, rounded to the exact integer
    counts; radii binned to at most 8 levels, each candidate scored with the level
    just below its radius); ties go to the lexicographically largest position.
    """
    lo, hi = body.bounds
    hg = max(h, params.rmin / 4.0)
    grid = grid_around(lo, hi, hg, pad=int(np.ceil(params.rmin / hg)) + 1)
    mask = inside_mask(body, grid)
    if not mask.any():
        raise ValueError(f"voxel pitch {hg:g} m is too coarse for a solid of extent {np.max(hi - lo):g} m")
    pts = grid.points().reshape(grid.shape + (3,))
    depth = ndimage.distance_transform_edt(mask, sampling=hg) - 0.5 * hg
    radius = np.clip(depth, params.rmin, params.rmax)
    n_levels = int(min(8, max(1, np.ceil((params.rmax - params.rmin) / hg) + 1)))
    levels = np.linspace(params.rmin, params.rmax, n_levels)
    level_of = np.clip(np.searchsorted(levels, radius + 1e-12 * hg, side="right") - 1, 0, n_levels - 1)
    # all balls embedded, centred, in the largest one's box: one padded FFT size
    big = _ball(levels[-1], hg).shape[0]
    half = big // 2
    full = tuple(int(n + big - 1) for n in mask.shape)
    fshape = tuple(sp_fft.next_fast_len(n, real=True) for n in full)
    used = np.unique(level_of[mask])
    kernels = {}
    for k in used:
        ball = _ball(levels[k], hg)
        off = half - ball.shape[0] // 2
        box = np.zeros((big, big, big))
        box[off:off + ball.shape[0], off:off + ball.shape[0], off:off + ball.shape[0]] = ball
        kernels[k] = sp_fft.rfftn(box, fshape)
    crop = tuple(slice(half, half + n) for n in mask.shape)
    uncovered = mask.copy()
    centres, radii = [], []
    for _ in range(int(params.n_spheres)):
        value = sp_fft.rfftn(uncovered.astype(float) - (~mask).astype(float), fshape)
        score = np.full(mask.shape, -np.inf)
        for k in used:
            cand = mask & (level_of == k)
            gain = np.rint(sp_fft.irfftn(value * kernels[k], fshape)[crop])  # exact integer counts
            score[cand] = gain[cand]
        # ties go to the lexicographically largest (x, y, z): a rule on positions, not on
        # array indices, so it does not depend on how the grid happens to be laid out
        tied = np.flatnonzero(score.ravel() == score.max())
        pos = np.rint(pts.reshape(-1, 3)[tied] / hg)                 # integer lattice coordinates
        idx = np.unravel_index(int(tied[np.lexsort((pos[:, 2], pos[:, 1], pos[:, 0]))[-1]]), mask.shape)
        c, r = pts[idx], float(radius[idx])
        centres.append(c)
        radii.append(r)
        uncovered &= np.sum((pts - c) ** 2, axis=-1) > r * r
    return np.array(centres), np.array(radii)


@kernel
def _soft_union_mismatch(pts, target, centres, radii, width):
    """Σ_p (u(p) − m(p))², Σ_p u(p) and their gradients w.r.t. centres and radii.

    u(p) = σ(t(p)), t = max_i (r_i − |p − c_i|)/w: the smoothed indicator of the
    union, whose exact signed depth is max_i (r_i − |p − c_i|) outside it; σ the
    C¹ smoothstep 1/2 + 3t/4 − t³/4 on [−1, 1] (0 below, 1 above), so u = 1/2 on
    the sharp surface of the union and only points within w of it have a
    gradient, carried by the sphere attaining the maximum.
    Returns (Σ(u − m)², ∂/∂c (n, 3), ∂/∂r (n,), Σu, ∂Σu/∂c, ∂Σu/∂r).
    """
    n = radii.shape[0]
    total = 0.0
    occupied = 0.0
    grad_c = np.zeros((n, 3))
    grad_r = np.zeros(n)
    occ_c = np.zeros((n, 3))
    occ_r = np.zeros(n)
    for p in range(pts.shape[0]):
        best = -np.inf
        arg = -1
        for i in range(n):
            dx = pts[p, 0] - centres[i, 0]
            dy = pts[p, 1] - centres[i, 1]
            dz = pts[p, 2] - centres[i, 2]
            d2 = dx * dx + dy * dy + dz * dz
            outer = radii[i] + width
            if d2 >= outer * outer:
                continue
            depth = radii[i] - np.sqrt(d2)
            if depth > best:
                best = depth
                arg = i
        if arg < 0:
            resid = -target[p]
            total += resid * resid
            continue
        t = best / width
        if t >= 1.0:
            resid = 1.0 - target[p]
            total += resid * resid
            occupied += 1.0
            continue
        u = 0.5 + 0.75 * t - 0.25 * t * t * t
        resid = u - target[p]
        total += resid * resid
        occupied += u
        du = 0.75 * (1.0 - t * t) / width                 # ∂u/∂r_arg
        d = max(radii[arg] - best, 1e-12)
        for k in range(3):
            unit = (pts[p, k] - centres[arg, k]) / d      # ∂u/∂c_arg = du · unit
            grad_c[arg, k] += 2.0 * resid * du * unit
            occ_c[arg, k] += du * unit
        grad_r[arg] += 2.0 * resid * du
        occ_r[arg] += du
    return total, grad_c, grad_r, occupied, occ_c, occ_r


def _objective(x, pts, target, n, eps, h3, volume, volume_weight, scale):
    """J/V + w·((V_u − V)/V)² and its gradient; x = (centres/scale, radii/scale)."""
    c = np.ascontiguousarray(x[: 3 * n].reshape(n, 3) * scale)
    r = np.ascontiguousarray(x[3 * n:] * scale)
    total, grad_c, grad_r, occ, occ_c, occ_r = _soft_union_mismatch(pts, target, c, r, eps)
    rel = (h3 * occ - volume) / volume
    f = h3 * total / volume + volume_weight * rel * rel
    gc = h3 * grad_c / volume + 2.0 * volume_weight * rel * h3 * occ_c / volume
    gr = h3 * grad_r / volume + 2.0 * volume_weight * rel * h3 * occ_r / volume
    return f, scale * np.concatenate([gc.ravel(), gr])


def fill_spheres(mesh, params: ClumpParameters) -> Clump:
    """Fill a watertight mesh with ``params.n_spheres`` spheres (see module docstring).

    The mesh is checked (:func:`~.mesh.check_mesh`) and moved to its canonical
    body frame first, so the clump is expressed there.
    """
    solid = check_mesh(mesh)
    body, frame = to_principal_frame(solid)
    lo, hi = body.bounds
    h = params.pitch if params.pitch is not None else float(np.max(hi - lo)) / 48.0
    pad = int(np.ceil(0.5 * params.rmin / h)) + 1
    grid = grid_around(lo, hi, h, pad=pad)
    mask = inside_mask(body, grid)
    if mask.sum() < 8:
        raise ValueError(f"voxel pitch {h:g} m is too coarse for a solid of extent {np.max(hi - lo):g} m")
    pts = grid.points().reshape(grid.shape + (3,))
    centres, radii = _greedy(body, params, h)
    rng = np.random.default_rng(params.seed)
    centres = centres + 1e-3 * h * rng.standard_normal(centres.shape)
    n = len(radii)
    scale = float(params.rmax)
    flat = pts.reshape(-1, 3)
    target = mask.ravel().astype(float)
    eps = h                                   # half-width of the smooth surface
    x0 = np.concatenate([centres.ravel(), radii]) / scale
    args = (flat, target, n, eps, h**3, float(body.volume), float(params.volume_weight), scale)
    objective = _objective(x0, *args)[0]
    iterations = 0
    if params.max_iter > 0:
        box_lo, box_hi = grid.origin, grid.origin + np.array(grid.shape) * h
        bounds = ([(box_lo[k] / scale, box_hi[k] / scale) for _ in range(n) for k in range(3)]
                  + [(params.rmin / scale, params.rmax / scale)] * n)
        res = optimize.minimize(_objective, x0, args=args, jac=True,
                                method="L-BFGS-B", bounds=bounds,
                                options=dict(maxiter=int(params.max_iter), ftol=1e-7, gtol=1e-7))
        x0, objective, iterations = res.x, float(res.fun), int(res.nit)
    centres = x0[: 3 * n].reshape(n, 3) * scale
    radii = np.clip(x0[3 * n:] * scale, params.rmin, params.rmax)
    return Clump(centres=centres, radii=radii, pitch=float(h), objective=float(objective),
                 iterations=iterations, frame=frame, mesh=body, parameters=params)
