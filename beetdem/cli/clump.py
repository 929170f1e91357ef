"""``beetdem clump``: fill a root mesh (STL/OBJ/PLY) with spheres and report the clump's quality.

Writes the template as CSV (x_m, y_m, z_m, r_m in the body frame) with its JSON
sidecar (:mod:`beetdem.geometry.template_io`) and prints the quality table
(:func:`beetdem.geometry.quality.clump_quality`); ``--json`` prints it as JSON,
``--plot`` saves mesh and clump side by side (needs matplotlib).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from beetdem.cli import UserError
from beetdem.materials import BEET

UNITS = {"m": 1.0, "mm": 1e-3}


def register(subparsers) -> None:
    p = subparsers.add_parser("clump", help="fill a mesh with spheres and report the clump quality",
                              description=__doc__.splitlines()[0])
    p.add_argument("mesh", help="closed surface mesh (STL, OBJ or PLY)")
    p.add_argument("--spheres", type=int, default=14, help="number of spheres (default 14)")
    p.add_argument("--rmin-mm", type=float, default=20.0, help="smallest sphere radius [mm] (default 20)")
    p.add_argument("--rmax-mm", type=float, default=56.0, help="largest sphere radius [mm] (default 56)")
    p.add_argument("--out", required=True, help="output CSV (a .json sidecar is written beside it)")
    p.add_argument("--seed", type=int, default=0, help="seed (tie-breaking, quality sampling)")
    p.add_argument("--pitch-mm", type=float, default=None, help="voxel size [mm] (default: longest extent/48)")
    p.add_argument("--quality-pitch-mm", type=float, default=None,
                   help="grid size of the quality integrals [mm] (default: longest extent/100)")
    p.add_argument("--mesh-unit", choices=sorted(UNITS), default="m", help="length unit of the mesh file")
    p.add_argument("--density", type=float, default=BEET.density, help="density [kg/m^3] (default 1100)")
    p.add_argument("--mass-from", choices=("mesh", "union"), default="mesh",
                   help="mass properties from the mesh (default) or the union of spheres")
    p.add_argument("--plot", default=None, help="save a picture of mesh and clump (PNG)")
    p.add_argument("--json", action="store_true", help="print the quality as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from beetdem.geometry import ClumpParameters, build_clump_template, load_mesh, save_template

    if args.spheres < 1:
        raise UserError(f"--spheres must be >= 1, got {args.spheres}")
    if not args.density > 0:
        raise UserError(f"--density must be > 0 kg/m^3, got {args.density}")
    if args.rmin_mm > args.rmax_mm:
        raise UserError(f"--rmin-mm {args.rmin_mm} exceeds --rmax-mm {args.rmax_mm}")
    if args.plot:
        _matplotlib()                          # fail before the work, not after
    path = Path(args.mesh)
    mesh = load_mesh(path)
    if args.mesh_unit != "m":
        mesh.apply_scale(UNITS[args.mesh_unit])
    params = ClumpParameters(n_spheres=args.spheres, rmin=args.rmin_mm * 1e-3, rmax=args.rmax_mm * 1e-3,
                             pitch=None if args.pitch_mm is None else args.pitch_mm * 1e-3, seed=args.seed)
    source = dict(file=path.name, sha256=hashlib.sha256(path.read_bytes()).hexdigest(), unit=args.mesh_unit)
    template, clump, quality = build_clump_template(
        mesh, params, density=args.density, mass_from=args.mass_from, name=path.stem, source=source,
        quality_options=None if args.quality_pitch_mm is None else dict(pitch=args.quality_pitch_mm * 1e-3))
    meta = dict(template.metadata, generator="beetdem clump")
    csv_path, json_path = save_template(args.out, template, meta)
    if args.plot:
        plot_clump(clump.mesh, clump.centres, clump.radii, args.plot)
    if args.json:
        print(json.dumps(dict(csv=str(csv_path), sidecar=str(json_path), mass_kg=template.mass,
                              principal_inertia_kg_m2=template.inertia.tolist(), quality=quality.as_dict()),
                         indent=1))
    else:
        print(quality.table())
        print(f"mass {template.mass:.4f} kg (from the {args.mass_from}); wrote {csv_path} and {json_path}")
        if args.plot:
            print(f"saved {args.plot}")
    return 0


def _matplotlib():
    """(pyplot, Poly3DCollection), or a UserError if matplotlib is missing."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    except ImportError:
        raise UserError("--plot needs matplotlib: pip install 'beetdem[plot]'") from None
    return plt, Poly3DCollection


def plot_clump(mesh, centres, radii, path) -> None:
    """Mesh (left) and clump (right), same axes, saved to ``path``."""
    import numpy as np

    plt, Poly3DCollection = _matplotlib()

    fig = plt.figure(figsize=(10, 5))
    lo = np.minimum(mesh.bounds[0], (centres - radii[:, None]).min(axis=0)) * 1e3
    hi = np.maximum(mesh.bounds[1], (centres + radii[:, None]).max(axis=0)) * 1e3
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    for k, title in enumerate(("mesh", f"clump of {len(radii)} spheres")):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        if k == 0:
            light = np.clip(mesh.face_normals @ np.array([0.3, -0.5, 0.8]), 0.0, 1.0)[:, None]
            colour = np.array([0.82, 0.71, 0.55]) * (0.35 + 0.65 * light)
            ax.add_collection3d(Poly3DCollection(mesh.vertices[mesh.faces] * 1e3, facecolors=colour,
                                                 edgecolor="none"))
        else:
            for c, r in zip(centres * 1e3, radii * 1e3):
                ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                                c[2] + r * np.cos(v), color="tan", linewidth=0, alpha=0.8)
        ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[1], hi[1]); ax.set_zlim(lo[2], hi[2])  # noqa: E702
        ax.set_box_aspect(hi - lo)
        ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")  # noqa: E702
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
