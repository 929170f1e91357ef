"""Mass properties of a DEM body: from the mesh (default) or from the union of its spheres.

``mass_from="mesh"`` (default): the real root's mass is its volume times its
density, so mass, centre of mass and inertia are the mesh's (exact polyhedral
integrals, trimesh) and the clump is expressed in the mesh's canonical frame.
``mass_from="union"``: mass properties of the union of the spheres, as EDEM
computes them for a multi-sphere particle; the template is then re-expressed in
the union's own canonical frame.

Union integrals use a control variate: for any f,

    ∫_U f = Σ_i ∫_{S_i} f  −  Σ_q h³ (k(q) − 1) f(q),

the first sum exact (ball moments), the second over the cells q of a randomly
shifted lattice of pitch h, k(q) the number of spheres containing q — non-zero
only where spheres overlap, so disjoint spheres are integrated exactly.  The
estimate is averaged over ``n_shifts`` independent shifts and its standard
error (std/√n) is reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beetdem.bodies import BodyTemplate

from .mesh import canonical_axes
from .voxels import grid_around

MASS_SOURCES = ("mesh", "union")


def _require_density(density: float) -> float:
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    return float(density)


@dataclass(frozen=True)
class MassProperties:
    """mass [kg]; centre (3,) [m]; inertia (3, 3) about the centre [kg m²];
    principal (3,) ascending moments [kg m²]; rotation (3, 3) rows = canonical
    axes; volume [m³]; source "mesh" or "union"; volume_error, inertia_error
    standard errors of the estimate (0 for exact mesh integrals)."""

    mass: float
    centre: np.ndarray
    inertia: np.ndarray
    principal: np.ndarray
    rotation: np.ndarray
    volume: float
    density: float
    source: str
    volume_error: float = 0.0
    inertia_error: float = 0.0

    def as_dict(self) -> dict:
        return dict(source=self.source, density_kg_m3=self.density, volume_m3=self.volume,
                    mass_kg=self.mass, principal_inertia_kg_m2=[float(v) for v in self.principal],
                    volume_error_m3=self.volume_error, inertia_error_kg_m2=self.inertia_error)


def mesh_mass_properties(mesh, density: float) -> MassProperties:
    """Exact mass properties of a checked, closed mesh of uniform density."""
    from .mesh import principal_frame

    density = _require_density(density)
    frame = principal_frame(mesh)
    props = mesh.mass_properties
    inertia = np.asarray(props["inertia"], float) / float(props["density"]) * density
    return MassProperties(mass=density * float(mesh.volume), centre=frame.centre, inertia=inertia,
                          principal=density * frame.moments, rotation=frame.rotation,
                          volume=float(mesh.volume), density=density, source="mesh")


def _check_spheres(centres, radii):
    centres = np.asarray(centres, float).reshape(-1, 3)
    radii = np.asarray(radii, float).reshape(-1)
    if centres.shape[0] != radii.shape[0] or radii.size == 0:
        raise ValueError(f"need matching centres and radii, got {centres.shape[0]} and {radii.shape[0]}")
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii)) and np.all(radii > 0)):
        raise ValueError("sphere centres must be finite and radii > 0 m")
    return centres, radii


def overlap_samples(centres, radii, pitch: float, shift) -> tuple[np.ndarray, np.ndarray]:
    """Lattice cells inside ≥ 2 spheres and their control-variate weights h³(k − 1)."""
    lo = np.min(centres - radii[:, None], axis=0)
    hi = np.max(centres + radii[:, None], axis=0)
    grid = grid_around(lo, hi, pitch, pad=0, shift=shift)
    pts = grid.points()
    count = np.zeros(len(pts), np.int32)
    for c, r in zip(centres, radii):
        count += np.sum((pts - c) ** 2, axis=1) <= r * r
    keep = count >= 2
    return pts[keep], pitch**3 * (count[keep] - 1.0)


def _union_moments(centres, radii, pts, w):
    """(V, ∫p, ∫pp^T) of the union for one set of overlap samples."""
    vol_i = 4.0 / 3.0 * np.pi * radii**3
    volume = vol_i.sum() - w.sum()
    first = vol_i @ centres - w @ pts
    second = (np.einsum("i,ij,ik->jk", vol_i, centres, centres)
              + np.eye(3) * np.sum(vol_i * radii**2) / 5.0
              - np.einsum("q,qj,qk->jk", w, pts, pts))
    return volume, first, second


def union_mass_properties(centres, radii, density: float, pitch: float | None = None,
                          n_shifts: int = 4, seed: int = 0) -> MassProperties:
    """Mass properties of the union of spheres (control variate, module docstring).

    pitch [m] defaults to min(radii)/8; ``n_shifts`` ≥ 2 random lattice shifts
    give the standard errors.
    """
    density = _require_density(density)
    centres, radii = _check_spheres(centres, radii)
    h = float(pitch) if pitch is not None else float(radii.min()) / 8.0
    if n_shifts < 2:
        raise ValueError(f"n_shifts must be >= 2 to estimate an error, got {n_shifts}")
    rng = np.random.default_rng(seed)
    samples, estimates = [], []
    for _ in range(int(n_shifts)):
        pts, w = overlap_samples(centres, radii, h, rng.random(3))
        samples.append((pts, w))
        estimates.append(_union_moments(centres, radii, pts, w))
    vols = np.array([e[0] for e in estimates])
    volume = float(vols.mean())
    first = np.mean([e[1] for e in estimates], axis=0)
    second = np.mean([e[2] for e in estimates], axis=0)
    centre = first / volume

    def inertia_of(v, f, s):
        c = f / v
        cov = s - v * np.outer(c, c)
        return density * (np.trace(cov) * np.eye(3) - cov)

    inertia = inertia_of(volume, first, second)
    spread = [inertia_of(*e) for e in estimates]
    inertia_error = float(np.max(np.std(spread, axis=0, ddof=1)) / np.sqrt(n_shifts))

    def skew(axes):
        vol_i = 4.0 / 3.0 * np.pi * radii**3
        out = []
        for e in axes:
            a = (centres - centre) @ e
            exact = np.sum(vol_i * (a**3 + 0.6 * a * radii**2))
            corr = np.mean([np.sum(w * ((p - centre) @ e) ** 3) for p, w in samples])
            out.append(exact - corr)
        return np.array(out)

    rotation, moments = canonical_axes(inertia, skew)
    return MassProperties(mass=density * volume, centre=centre, inertia=inertia, principal=moments,
                          rotation=rotation, volume=volume, density=density, source="union",
                          volume_error=float(np.std(vols, ddof=1) / np.sqrt(n_shifts)),
                          inertia_error=inertia_error)


def clump_template(centres, radii, mesh, density: float, mass_from: str = "mesh",
                   material: str = "beet", name: str = "", metadata: dict | None = None,
                   union_pitch: float | None = None, seed: int = 0) -> BodyTemplate:
    """A :class:`~beetdem.bodies.BodyTemplate` from spheres given in ``mesh``'s canonical frame.

    ``mass_from`` "mesh" (default: mass ρV_mesh, the mesh's principal inertia,
    offsets unchanged) or "union" (union-of-spheres mass properties, offsets
    moved to the union's centre of mass and canonical axes).
    """
    density = _require_density(density)
    centres, radii = _check_spheres(centres, radii)
    if mass_from not in MASS_SOURCES:
        raise ValueError(f"mass_from must be one of {MASS_SOURCES}, got {mass_from!r}")
    if mass_from == "mesh":
        props = mesh_mass_properties(mesh, density)
        size = float(np.max(mesh.extents))
        if np.linalg.norm(props.centre) > 1e-9 * size or abs(props.inertia[0, 1]) + abs(
                props.inertia[0, 2]) + abs(props.inertia[1, 2]) > 1e-9 * np.max(props.principal):
            raise ValueError("mass_from='mesh' needs the mesh in its canonical body frame "
                             "(use the mesh of the Clump, or mesh.to_principal_frame)")
        offsets = centres                     # already in the mesh's principal frame
        props = MassProperties(**{**props.__dict__, "principal": np.diag(props.inertia).copy()})
    else:
        props = union_mass_properties(centres, radii, density, pitch=union_pitch, seed=seed)
        offsets = (centres - props.centre) @ props.rotation.T
    meta = dict(metadata or {})
    meta["mass_properties"] = props.as_dict()
    return BodyTemplate(offsets=offsets, radii=radii, mass=props.mass, inertia=props.principal,
                        material=material, name=name, metadata=meta)
