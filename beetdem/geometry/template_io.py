"""Body templates as files: CSV of the spheres plus a JSON sidecar.

``NAME.csv``  columns ``x_m, y_m, z_m, r_m``: element centres and radii in metres,
in the body (principal) frame, one sphere per row, written with 17 significant
digits so that a load reproduces the template bit for bit.

``NAME.json`` (same stem) — everything else: ``format``, ``name``, ``material``,
``mass_kg``, ``principal_inertia_kg_m2`` (the template's, required), and free
provenance: ``source_mesh`` (file, sha256), ``method``, ``parameters``,
``mass_properties``, ``quality``, ``generator``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from beetdem.bodies import BodyTemplate

FORMAT = "beetdem-clump-1"
COLUMNS = ("x_m", "y_m", "z_m", "r_m")


def sidecar_path(csv_path) -> Path:
    return Path(csv_path).with_suffix(".json")


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def save_template(csv_path, template: BodyTemplate, sidecar: dict | None = None) -> tuple[Path, Path]:
    """Write ``template`` to ``csv_path`` and its JSON sidecar; returns both paths."""
    csv_path = Path(csv_path)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    with open(csv_path, "w", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(COLUMNS)
        for (x, y, z), r in zip(template.offsets, template.radii):
            writer.writerow([f"{v:.17g}" for v in (x, y, z, r)])
    meta = dict(_jsonable(sidecar or {}))
    meta.update(format=FORMAT, name=template.name, material=template.material,
                mass_kg=float(template.mass),
                principal_inertia_kg_m2=[float(v) for v in template.inertia],
                n_elements=template.n_elements)
    json_path = sidecar_path(csv_path)
    json_path.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return csv_path, json_path


def load_template(csv_path) -> BodyTemplate:
    """Read a template written by :func:`save_template` (CSV + JSON sidecar)."""
    csv_path = Path(csv_path)
    json_path = sidecar_path(csv_path)
    for path in (csv_path, json_path):
        if not path.is_file():
            raise FileNotFoundError(f"template file not found: {path}")
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    header = tuple(h.strip() for h in rows[0])
    if header not in (COLUMNS, ("x", "y", "z", "r")):
        raise ValueError(f"{csv_path}: expected columns {COLUMNS}, got {header}")
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:] if row], dtype=float).reshape(-1, 4)
    except ValueError as exc:
        raise ValueError(f"{csv_path}: non-numeric entry ({exc})") from None
    meta = json.loads(json_path.read_text())
    if meta.get("format") != FORMAT:
        raise ValueError(f"{json_path}: format {meta.get('format')!r} is not {FORMAT!r}")
    for key in ("mass_kg", "principal_inertia_kg_m2"):
        if key not in meta:
            raise ValueError(f"{json_path}: missing {key!r}")
    if int(meta.get("n_elements", len(data))) != len(data):
        raise ValueError(f"{csv_path}: {len(data)} spheres but the sidecar says {meta['n_elements']}")
    return BodyTemplate(offsets=data[:, :3], radii=data[:, 3], mass=float(meta["mass_kg"]),
                        inertia=np.array(meta["principal_inertia_kg_m2"], float),
                        material=meta.get("material", "beet"), name=meta.get("name", ""),
                        metadata=meta)
