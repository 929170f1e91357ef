"""The project's beet templates: building them, the bonded pair, and cheap accessors.

``reference/geometry/`` holds the committed outputs, rewritten only by
``scripts/regenerate_geometry.py`` (which calls :func:`regenerate`):

* ``beet_representative.stl`` — :func:`~.beet.representative_beet_mesh` (metres);
* ``beet_clump14.csv`` + ``.json`` — its 14-sphere clump (paper Section 2.1.2:
  14 spheres, radii 20–56 mm), built *from the STL file as stored*, so
  ``beetdem clump reference/geometry/beet_representative.stl`` reproduces it;
* ``beet_pair28.csv`` + ``.json`` — two such beets bonded side by side, one rigid
  body of 28 elements (the paper's sliding test, Section 2.2.1).

:func:`representative_beet_template` and :func:`bonded_pair_template` only read
those files (cached), they never regenerate.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import numpy as np
import trimesh

from beetdem.bodies import BodyTemplate
from beetdem.materials import BEET

from .beet import representative_beet_mesh
from .clump import ClumpParameters, fill_spheres
from .massprops import clump_template, union_mass_properties
from .mesh import check_mesh, load_mesh, mesh_sha256, principal_dimensions, principal_frame
from .quality import clump_quality
from .template_io import load_template, save_template

REFERENCE_DIR = Path(__file__).resolve().parents[2] / "reference" / "geometry"
MESH_FILE = "beet_representative.stl"
CLUMP_FILE = "beet_clump14.csv"
PAIR_FILE = "beet_pair28.csv"

REPRESENTATIVE_CLUMP = ClumpParameters(n_spheres=14, rmin=0.020, rmax=0.056, max_iter=300, seed=0)
"""Paper Section 2.1.2: 14 spheres with radii between 20 and 56 mm."""

METHOD = ("greedy inscribed spheres (EDT) + L-BFGS-B on the symmetric-difference volume "
          "(beetdem.geometry.clump)")


def build_clump_template(mesh, params: ClumpParameters, density: float = BEET.density,
                         mass_from: str = "mesh", material: str = "beet", name: str = "",
                         source: dict | None = None, quality_options: dict | None = None):
    """Clump a mesh and wrap it as a template: returns (template, clump, quality)."""
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be > 0 kg/m^3, got {density}")
    if mass_from not in ("mesh", "union"):
        raise ValueError(f"mass_from must be 'mesh' or 'union', got {mass_from!r}")
    clump = fill_spheres(mesh, params)
    quality = clump_quality(clump.mesh, clump.centres, clump.radii, density,
                            seed=params.seed, **(quality_options or {}))
    sidecar = dict(source_mesh=source or {"sha256": mesh_sha256(mesh)}, method=METHOD,
                   parameters={**params.as_dict(), "pitch_used": clump.pitch, "mass_from": mass_from,
                               "density_kg_m3": float(density)},
                   optimisation=dict(iterations=clump.iterations, objective=clump.objective),
                   frame=dict(input_centre_m=clump.frame.centre.tolist(),
                              input_rotation=clump.frame.rotation.tolist()),
                   quality=quality.as_dict())
    template = clump_template(clump.centres, clump.radii, clump.mesh, density, mass_from=mass_from,
                              material=material, name=name, metadata=sidecar, seed=params.seed)
    return template, clump, quality


def bonded_pair(mesh_body, centres, radii, density: float = BEET.density, mass_from: str = "mesh",
                name: str = "two bonded beets", metadata: dict | None = None) -> BodyTemplate:
    """Two copies of a clump glued side by side as one rigid body.

    ``mesh_body`` and the spheres are in the single root's canonical frame.  The
    second copy is translated along the root's thinnest principal direction by
    the root's extent in that direction, so the two roots touch (the long axes
    stay parallel).  Mass properties are those of the two meshes (default) or of
    the union of all spheres; the template is in the pair's canonical frame.
    """
    centres = np.asarray(centres, float)
    radii = np.asarray(radii, float)
    dims = principal_dimensions(mesh_body.vertices)
    axis = int(np.argmin(dims))
    shift = np.zeros(3)
    shift[axis] = dims[axis]
    pair_mesh = trimesh.util.concatenate([mesh_body, mesh_body.copy().apply_translation(shift)])
    all_centres = np.vstack([centres, centres + shift])
    all_radii = np.concatenate([radii, radii])
    meta = dict(metadata or {})
    meta["pair"] = dict(shift_m=shift.tolist(), axis=axis, description=(
        "second root translated by its extent along its thinnest principal axis"))
    if mass_from == "mesh":
        frame = principal_frame(pair_mesh)  # volume integrals add over the two closed shells
        mass = density * 2.0 * float(mesh_body.volume)
        inertia = density * frame.moments
        offsets = frame.to_body(all_centres)
        meta["mass_properties"] = dict(source="mesh", density_kg_m3=float(density), mass_kg=mass,
                                       principal_inertia_kg_m2=inertia.tolist())
    elif mass_from == "union":
        props = union_mass_properties(all_centres, all_radii, density)
        mass, inertia = props.mass, props.principal
        offsets = (all_centres - props.centre) @ props.rotation.T
        meta["mass_properties"] = props.as_dict()
    else:
        raise ValueError(f"mass_from must be 'mesh' or 'union', got {mass_from!r}")
    return BodyTemplate(offsets=offsets, radii=all_radii, mass=mass, inertia=inertia,
                        material="beet", name=name, metadata=meta)


MESH_UNITS = {"m": 1.0, "mm": 1e-3}
"""Length units a mesh file may be given in (factor to metres)."""


def regenerate(outdir=REFERENCE_DIR, params: ClumpParameters = REPRESENTATIVE_CLUMP,
               mesh_file=None, mesh_unit: str = "m") -> dict:
    """Rewrite the mesh, the 14-sphere clump and the bonded pair under ``outdir``.

    By default the mesh is the parametric representative root
    (:func:`~.beet.representative_beet_mesh`).  ``mesh_file`` (STL/OBJ/PLY, lengths in
    ``mesh_unit``: "m" or "mm") replaces it by a scanned root: the file is checked and
    repaired like any mesh (:func:`~.mesh.check_mesh`), stored in metres as the
    geometry's STL, and the clump and the pair are built from it the same way.  Every
    experiment and pipeline reads the geometry from ``reference/geometry/``, so
    regenerating that folder from a scan calibrates the scanned root (the sidecars record
    the file's name and SHA-256)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    stl = outdir / MESH_FILE
    if mesh_file is None:
        representative_beet_mesh().export(stl)
        generator = "beetdem.geometry.beet.representative_beet_mesh()"
    else:
        if mesh_unit not in MESH_UNITS:
            raise ValueError(f"mesh_unit must be one of {sorted(MESH_UNITS)}, got {mesh_unit!r}")
        mesh_file = Path(mesh_file)
        scan = check_mesh(load_mesh(mesh_file))
        scan.apply_scale(MESH_UNITS[mesh_unit])
        scan.export(stl)
        generator = (f"scanned mesh {mesh_file.name} (sha256 "
                     f"{hashlib.sha256(mesh_file.read_bytes()).hexdigest()}, unit {mesh_unit})")
    raw = stl.read_bytes()
    mesh = load_mesh(stl)
    source = dict(file=MESH_FILE, sha256=hashlib.sha256(raw).hexdigest(), generator=generator)
    name = ("representative sugar beet" if mesh_file is None else f"scanned root {mesh_file.name}")
    template, clump, quality = build_clump_template(
        mesh, params, name=f"{name}, {params.n_spheres} spheres", source=source)
    meta = dict(template.metadata, generator="scripts/regenerate_geometry.py")
    save_template(outdir / CLUMP_FILE, template, meta)
    pair = bonded_pair(clump.mesh, clump.centres, clump.radii, metadata=dict(
        source_mesh=source, method=METHOD, parameters=meta["parameters"],
        single=dict(file=CLUMP_FILE), generator="scripts/regenerate_geometry.py"))
    save_template(outdir / PAIR_FILE, pair, pair.metadata)
    return dict(mesh=stl, clump=outdir / CLUMP_FILE, pair=outdir / PAIR_FILE, quality=quality,
                template=template, pair_template=pair)


@functools.lru_cache(maxsize=None)
def _load(path: str) -> BodyTemplate:
    return load_template(path)


def representative_beet_template() -> BodyTemplate:
    """The committed 14-sphere representative beet (reference/geometry/beet_clump14.csv)."""
    return _load(str(REFERENCE_DIR / CLUMP_FILE))


def bonded_pair_template() -> BodyTemplate:
    """The committed 28-sphere pair of bonded beets (reference/geometry/beet_pair28.csv)."""
    return _load(str(REFERENCE_DIR / PAIR_FILE))


def representative_mesh_path() -> Path:
    return REFERENCE_DIR / MESH_FILE


__all__ = ["MESH_UNITS", "REPRESENTATIVE_CLUMP", "bonded_pair", "bonded_pair_template", "build_clump_template",
           "regenerate", "representative_beet_template", "representative_mesh_path"]
