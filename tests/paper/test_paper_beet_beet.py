"""Beet–beet calibration (Sections 3.4.2-3.4.5): Tables 5-8, Eqs. 9 and 10.

Expected values come from reference/paper/; computed values from
beetdem.stats via the building blocks of beetdem.paper_stats.

Rounding allowance for Table 8 (derived, also in reference/paper/NOTES.md):
Table 7 prints Y to two decimals (each true Y within ±w, w = 0.005) and the
axial level as 1.682 (±0.0005).  A sum of squares is a quadratic form
s = yᵀPy, so Δs = 2 yᵀPΔ + ΔᵀPΔ and |Δs| <= w·Σ|∂s/∂y_i| + n·w²; F and p get
the first-order bound w·Σ|∂s/∂y_i| (+ the α term).  With Table 7 as printed
this allows, e.g., ±0.34 on SS(A), ±0.48 on SS(B), ±0.31-0.33 on the quadratic
SS, ±0.27 on the residual and ±1.0 on the model and total SS (computed by
``table8_allowance``).  But with the rotatable α = 8^(1/4) = 1.68179 that
Design-Expert uses, Table 7's Y as printed reproduce every entry of Table 8 to
its last printed digit, so Table 7's Y are the values Design-Expert was given;
the sharp test below uses only half a unit of the last printed digit.
"""

import numpy as np
import pytest

from beetdem import stats
from beetdem.paper_stats import (FACTORS, TABLE8_FIELDS, eq9_surface, eq10_bounds, printed_equation,
                                 table6_levels, table7_design, table8_allowance, table8_anova)
from beetdem.reference import load_paper_table, printed_half_unit

pytestmark = pytest.mark.paper


def assert_printed(value, text, what, extra=0.0):
    tol = printed_half_unit(text) + extra
    assert abs(value - float(text)) <= tol, f"{what}: beetdem {value!r} vs paper {text} (±{tol:.3g})"


def table8_printed():
    return load_paper_table("table8_anova", ("source", "sum_of_squares", "df", "f_value", "p_value", "p_below"),
                            raw=True)


# ---- Table 5 -> Table 6

def test_table5_best_group_is_d_and_its_neighbours_c_e_are_levels_minus1_plus1():
    t5 = load_paper_table("table5_steepest_ascent", ("group",) + FACTORS)
    levels = table6_levels()
    assert t5["group"][levels.best_index] == "d"
    np.testing.assert_array_equal(levels.lower, t5.loc[t5["group"] == "c", list(FACTORS)].to_numpy()[0])
    np.testing.assert_array_equal(levels.upper, t5.loc[t5["group"] == "e", list(FACTORS)].to_numpy()[0])


def test_table6_coding_from_table5_groups_c_d_e_and_alpha_1_682():
    t6 = load_paper_table("table6_coding", ("coded_level",) + FACTORS, raw=True)
    levels = table6_levels()
    alpha = stats.rotatable_alpha(3)
    assert_printed(alpha, "1.682", "rotatable alpha for k = 3")
    assert sorted(float(z) for z in t6["coded_level"]) == [-1.682, -1.0, 0.0, 1.0, 1.682]
    for _, r in t6.iterrows():
        z = float(r["coded_level"])
        natural = levels.natural(np.full(3, np.sign(z) * alpha if abs(z) > 1 else z))
        for i, f in enumerate(FACTORS):
            assert_printed(natural[i], r[f], f"Table 6 {f} at {r['coded_level']}")


# ---- Table 7

def test_table7_is_a_rotatable_ccd_with_9_centre_points_in_standard_order():
    coded, _ = table7_design("printed")
    ccd = stats.central_composite(3, n_center=9)
    assert coded.shape == ccd.shape == (23, 3)
    np.testing.assert_allclose(coded, np.round(ccd, 3), atol=1e-12)


# ---- Eq. 9

def test_eq9_ten_coefficients_from_table7_to_two_decimals():
    printed = printed_equation("eq9")
    surface = eq9_surface("exact")
    assert len(surface.coefficients) == 10
    for term, value in surface.coefficients.items():
        key = "intercept" if term == "Intercept" else term
        assert_printed(value, printed[key], f"Eq. 9 {key}")


def test_eq9_coefficients_same_with_printed_alpha_1_682():
    printed = printed_equation("eq9")
    for term, value in eq9_surface("printed").coefficients.items():
        assert_printed(value, printed["intercept" if term == "Intercept" else term], f"Eq. 9 {term} (alpha 1.682)")


def test_eq9_r2_0_94():
    assert_printed(eq9_surface("exact").r_squared, printed_equation("eq9")["r_squared"], "R^2")


# ---- Table 8

def test_table8_type3_anova_with_exact_alpha_matches_every_printed_digit():
    """Type III (partial) SS, exact α = 8^(1/4): every SS, df, F and p to half its last printed digit."""
    rows = table8_anova("exact", ss_type=3)
    t8 = table8_printed()
    assert list(t8["source"]) == list(rows)
    for _, r in t8.iterrows():
        row = rows[r["source"]]
        assert row.df == int(r["df"]), r["source"]
        for col, attr in TABLE8_FIELDS:
            if r[col]:
                assert_printed(getattr(row, attr), r[col], f"{r['source']} {col}")
            else:
                assert col == "p_value" and r["p_below"] or getattr(row, attr) is None, (r["source"], col)
        if r["p_below"]:
            assert row.p_value < float(r["p_below"]), r["source"]


def test_table8_with_table7_as_printed_within_rounding_allowance():
    """Table 7 as printed (α = 1.682, Y to 2 decimals): within half a printed unit plus the
    derived rounding allowance (module docstring)."""
    rows = table8_anova("printed", ss_type=3)
    allowance = table8_allowance(ss_type=3)
    for _, r in table8_printed().iterrows():
        for col, attr in TABLE8_FIELDS:
            if r[col]:
                assert_printed(getattr(rows[r["source"]], attr), r[col], f"{r['source']} {col}",
                               extra=allowance[(r["source"], attr)])


def test_table8_is_not_type1_sequential_sums_of_squares():
    """Type I SS of A² and B² (55.15, 61.56) are outside the rounding allowance of Table 8's 56.78, 62.43."""
    rows = table8_anova("exact", ss_type=1)
    allowance = table8_allowance(ss_type=3)
    t8 = table8_printed().set_index("source")
    for term in ("A2", "B2"):
        text = t8.loc[term, "sum_of_squares"]
        tol = printed_half_unit(text) + allowance[(term, "sum_of_squares")]
        assert abs(rows[term].sum_of_squares - float(text)) > tol, term


def test_table8_type2_equals_type3_for_this_rotatable_ccd():
    t2, t3 = table8_anova("exact", 2), table8_anova("exact", 3)
    for source in t3:
        assert t2[source].sum_of_squares == pytest.approx(t3[source].sum_of_squares, rel=1e-10, abs=1e-10)


def test_table8_printed_entries_are_consistent_with_each_other():
    """Model + Residual = Total, Lack of fit + Pure error = Residual, df add up, and each
    printed F = (SS/df)/MS_den from the printed SS, to the propagated print rounding."""
    t8 = table8_printed().set_index("source")
    ss = {s: float(v) for s, v in t8["sum_of_squares"].items()}
    hu = {s: printed_half_unit(v) for s, v in t8["sum_of_squares"].items()}
    df = {s: int(v) for s, v in t8["df"].items()}
    assert abs(ss["Model"] + ss["Residual"] - ss["Total"]) <= hu["Model"] + hu["Residual"] + hu["Total"]
    assert abs(ss["Lack of fit"] + ss["Pure error"] - ss["Residual"]) <= (
        hu["Lack of fit"] + hu["Pure error"] + hu["Residual"])
    assert df["Model"] + df["Residual"] == df["Total"]
    assert df["Lack of fit"] + df["Pure error"] == df["Residual"]
    assert df["Model"] == sum(df[t] for t in ("A", "B", "C", "AB", "AC", "BC", "A2", "B2", "C2"))
    for source, text in t8["f_value"].items():
        if not text:
            continue
        num, den = ("Lack of fit", "Pure error") if source == "Lack of fit" else (source, "Residual")
        f = (ss[num] / df[num]) / (ss[den] / df[den])
        # relative error of a ratio of two printed numbers
        rel = hu[num] / ss[num] + hu[den] / ss[den]
        assert_printed(f, text, f"F of {source} from printed SS", extra=f * rel)


# ---- Eq. 10

def test_eq10_bounds_are_table6_axial_levels():
    bounds, _ = eq10_bounds()
    t6 = load_paper_table("table6_coding", ("coded_level",) + FACTORS).set_index("coded_level")
    np.testing.assert_array_equal(bounds[:, 0], t6.loc[-1.682, list(FACTORS)].to_numpy(float))
    np.testing.assert_array_equal(bounds[:, 1], t6.loc[1.682, list(FACTORS)].to_numpy(float))


def test_eq10_fitted_model_has_one_interior_minimum_with_negative_predicted_error():
    """The fitted quadratic is convex: one constrained minimum, interior, predicting Y < 0
    (a relative error cannot be negative: the model's minimum is below its physical floor)."""
    bounds, _ = eq10_bounds()
    minima = stats.constrained_minima(eq9_surface("exact"), table6_levels(), bounds)
    assert len(minima) == 1
    best = minima[0]
    assert best.active == (0, 0, 0)
    assert np.all(best.natural > bounds[:, 0]) and np.all(best.natural < bounds[:, 1])
    assert best.predicted < 0
    multi = stats.constrained_minima(eq9_surface("exact"), table6_levels(), bounds, method="multistart")
    assert len(multi) == 1 and np.allclose(multi[0].coded, best.coded, atol=1e-7)


def test_eq10_paper_choice_is_feasible_but_not_the_model_minimum():
    """(0.534, 0.728, 0.080) lies in the bounds, predicts Y <= 0 — inside the region where the
    minimisation goal is met, hence 'multiple feasible combinations' — yet is not the minimum."""
    bounds, chosen = eq10_bounds()
    surface, levels = eq9_surface("exact"), table6_levels()
    best = stats.constrained_minima(surface, levels, bounds)[0]
    at_choice = surface.predict(levels.coded(chosen))
    assert np.all(chosen >= bounds[:, 0]) and np.all(chosen <= bounds[:, 1])
    assert best.predicted < at_choice <= 0.0
    distinct = [abs(best.natural[i] - chosen[i]) > printed_half_unit(f"{chosen[i]:.3f}") for i in range(3)]
    assert distinct == [True, True, False]


def test_eq10_choice_is_the_abstracts_calibrated_beet_beet_set():
    _, chosen = eq10_bounds()
    cal = load_paper_table("calibrated_parameters", ("pair",) + FACTORS).set_index("pair")
    np.testing.assert_array_equal(chosen, cal.loc["beet_beet", list(FACTORS)].to_numpy(float))
