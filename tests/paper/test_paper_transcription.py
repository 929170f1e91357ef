"""The transcribed tables themselves: shape, ASCII names with units, and agreement
with the package defaults that cite them (Table 1, Section 3 calibrated sets)."""

import numpy as np
import pytest

from beetdem import materials
from beetdem.reference import load_paper_table, quantities, reference_dir

pytestmark = pytest.mark.paper


def test_every_paper_csv_has_plain_ascii_column_names_and_is_documented():
    readme = (reference_dir("paper") / "README.md").read_text()
    for path in sorted(reference_dir("paper").glob("*.csv")):
        frame = load_paper_table(path.stem, raw=True)
        assert path.name in readme, f"{path.name} not described in reference/paper/README.md"
        for col in frame.columns:
            assert col.isascii() and col == col.strip() and " " not in col, (path.name, col)
            assert col in readme, f"{path.name}: column {col} not described in README.md"


def test_table1_materials_are_the_package_defaults():
    t = load_paper_table("table1_materials", ("material", "poisson_ratio", "shear_modulus_pa",
                                              "density_kg_m3")).set_index("material")
    for name, mat in (("sugar_beet", materials.BEET), ("q235_steel", materials.STEEL)):
        assert mat.poisson_ratio == t.loc[name, "poisson_ratio"]
        assert mat.shear_modulus == t.loc[name, "shear_modulus_pa"]
        assert mat.density == t.loc[name, "density_kg_m3"]


def test_calibrated_parameters_are_the_package_interactions():
    t = load_paper_table("calibrated_parameters", ("pair", "restitution", "static_friction",
                                                   "rolling_friction")).set_index("pair")
    for pair, inter in (("beet_steel", materials.BEET_STEEL), ("beet_beet", materials.BEET_BEET)):
        assert (inter.restitution, inter.static_friction, inter.rolling_friction) == tuple(
            t.loc[pair, ["restitution", "static_friction", "rolling_friction"]])


def test_beet_steel_calibration_is_the_solved_x_of_eqs_6_7_8():
    t = load_paper_table("printed_equations", ("equation", "term", "value")).set_index(["equation", "term"])
    cal = load_paper_table("calibrated_parameters", ("pair", "restitution", "static_friction",
                                                     "rolling_friction")).set_index("pair").loc["beet_steel"]
    assert [t.loc[(eq, "solved_x"), "value"] for eq in ("eq6", "eq7", "eq8")] == list(
        cal[["restitution", "static_friction", "rolling_friction"]])


def test_clump_facts_are_self_consistent():
    """14 spheres of radius 20-56 mm (mean 41.64) inside a root at most 133.21 mm across."""
    q = {k: float(v) for k, v in quantities("clump_facts").items()}
    assert q["n_spheres"] == 14
    assert q["sphere_radius_min_mm"] < q["sphere_radius_mean_mm"] < q["sphere_radius_max_mm"]
    assert 2 * q["sphere_radius_max_mm"] <= q["max_diameter_mm"]
    assert q["mass_min_g"] < q["mass_max_g"] and q["length_min_mm"] < q["length_max_mm"]
    assert 0 < q["sphericity_index"] <= 1


def test_validation_runs_counts_match_the_summary():
    summary = load_paper_table("validation_summary", ("experiment", "n_runs")).set_index("experiment")
    runs = load_paper_table("validation_runs", ("experiment", "run"))
    for experiment, n in runs.groupby("experiment").size().items():
        assert summary.loc[experiment, "n_runs"] == n, experiment
    assert np.all(runs.groupby("experiment")["run"].apply(lambda r: list(r) == list(range(1, len(r) + 1))))
