"""Root geometry: from a scanned (or synthesised) mesh to a multi-sphere DEM body.

mesh          load / check / canonical principal frame / shape metrics
beet          the parametric representative beet mesh
voxels        grids and exact mesh containment
clump         multi-sphere filling (greedy EDT + optimisation)
quality       how well a clump represents its mesh
massprops     mass properties (mesh or union of spheres) and BodyTemplate assembly
template_io   CSV + JSON sidecar files
templates     the committed representative beet and bonded pair
"""

from .beet import BeetShape, beet_mesh, representative_beet_mesh, representative_shape
from .clump import Clump, ClumpParameters, fill_spheres
from .massprops import MassProperties, clump_template, mesh_mass_properties, union_mass_properties
from .mesh import MeshError, ShapeMetrics, check_mesh, load_mesh, shape_metrics, to_principal_frame
from .quality import ClumpQuality, clump_quality
from .template_io import load_template, save_template
from .templates import (bonded_pair, bonded_pair_template, build_clump_template, regenerate,
                        representative_beet_template)

__all__ = [
    "BeetShape", "Clump", "ClumpParameters", "ClumpQuality", "MassProperties", "MeshError",
    "ShapeMetrics", "beet_mesh", "bonded_pair", "bonded_pair_template", "build_clump_template",
    "check_mesh", "clump_quality", "clump_template", "fill_spheres", "load_mesh", "load_template",
    "mesh_mass_properties", "regenerate", "representative_beet_mesh", "representative_beet_template",
    "representative_shape", "save_template", "shape_metrics", "to_principal_frame",
    "union_mass_properties",
]
