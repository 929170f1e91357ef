"""``beetdem beet``: write the representative sugar-beet mesh (STL/OBJ/PLY, metres).

Default: the paper's representative sample (maximum diameter 133.21 mm,
sphericity index 0.88, Section 2.1.1); ``--length-mm``, ``--diameter-mm`` and
``--mass-g`` (any two at most) resize it, see
:func:`beetdem.geometry.beet.representative_shape`.
"""

from __future__ import annotations

import json
from pathlib import Path

from beetdem.cli import UserError
from beetdem.materials import BEET


def register(subparsers) -> None:
    p = subparsers.add_parser("beet", help="write the representative beet mesh",
                              description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output mesh file (.stl, .obj or .ply)")
    p.add_argument("--length-mm", type=float, default=None, help="root length [mm]")
    p.add_argument("--diameter-mm", type=float, default=None, help="maximum diameter [mm]")
    p.add_argument("--mass-g", type=float, default=None, help="target mass [g] at --density")
    p.add_argument("--bend", type=float, default=0.0, help="sideways tail offset / length (default 0)")
    p.add_argument("--density", type=float, default=BEET.density, help="density [kg/m^3] (default 1100)")
    p.add_argument("--json", action="store_true", help="print the shape metrics as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from beetdem.geometry import beet_mesh, representative_shape, shape_metrics
    from beetdem.geometry.mesh import SUPPORTED_SUFFIXES

    out = Path(args.out)
    if out.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise UserError(f"--out must end in one of {SUPPORTED_SUFFIXES}, got {out.name!r}")
    mm = lambda v: None if v is None else v * 1e-3  # noqa: E731
    shape = representative_shape(length=mm(args.length_mm), diameter=mm(args.diameter_mm),
                                 mass=None if args.mass_g is None else args.mass_g * 1e-3,
                                 density=args.density, bend=args.bend)
    mesh = beet_mesh(shape)
    out.parent.mkdir(parents=True, exist_ok=True)
    mesh.export(out)
    m = shape_metrics(mesh, args.density)
    if args.json:
        print(json.dumps(dict(file=str(out), **m.as_dict()), indent=1))
    else:
        print(f"wrote {out}: L x W x T = {m.length * 1e3:.1f} x {m.width * 1e3:.1f} x "
              f"{m.thickness * 1e3:.1f} mm, volume {m.volume * 1e6:.1f} cm^3, mass {m.mass * 1e3:.0f} g, "
              f"sphericity index {m.sphericity_index:.3f}, Wadell {m.wadell_sphericity:.3f}")
    return 0
