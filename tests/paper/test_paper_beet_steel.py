"""Beet–steel calibration (Sections 2.2.1, 3.1-3.3): Eqs. 1, 2, 4, 6, 7 and 8.

Every expected value is read from reference/paper/ (transcribed from the paper);
every computed value comes from beetdem.stats.  A printed number is matched to
half a unit of its last printed digit (``printed_half_unit``).
"""

import pytest

from beetdem import stats
from beetdem.paper_stats import printed_equation, table_curve
from beetdem.reference import load_paper_table, printed_half_unit, quantities

pytestmark = pytest.mark.paper


def assert_printed(value, text, what):
    tol = printed_half_unit(text)
    assert abs(value - float(text)) <= tol, f"{what}: beetdem {value!r} vs paper {text} (±{tol})"


def check_curve_coefficients(curve, printed, eq):
    for term, attr in (("a_x2", "a"), ("b_x", "b"), ("c", "c")):
        assert_printed(getattr(curve, attr), printed[term], f"{eq} {term}")


# ---- Eq. 1: restitution from drop and rebound heights (Section 2.2.1)

def test_restitution_per_drop_height_is_0_491_0_492_0_487():
    """e = √(H1/H0) with the mean rebound heights at H0 = 400, 450, 500 mm."""
    t = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm", "restitution_e"), raw=True)
    assert len(t) == 3
    for _, r in t.iterrows():
        e = stats.restitution_from_heights(float(r["drop_height_H0_mm"]), float(r["rebound_mean_H1_mm"]))
        assert_printed(e, r["restitution_e"], f"e at H0 = {r['drop_height_H0_mm']} mm")


def test_restitution_range_0_41_to_0_56_from_rebound_range_at_450_mm():
    q = quantities("measured_bench")
    for end in ("min", "max"):
        e = stats.restitution_from_heights(float(q["rebound_range_drop_height_H0_mm"]),
                                           float(q[f"rebound_range_{end}_H1_mm"]))
        assert_printed(e, q[f"restitution_range_{end}_e"], f"e range {end}")


def test_rebound_range_at_450_mm_is_mean_plus_minus_one_std():
    """The 'range' 75.76-141.92 mm is exactly 108.84 ∓ 33.08 mm, not a min-max (NOTES.md)."""
    q = quantities("measured_bench")
    t = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm", "rebound_std_H1_mm"))
    r = t[t["drop_height_H0_mm"] == float(q["rebound_range_drop_height_H0_mm"])].iloc[0]
    assert_printed(r["rebound_mean_H1_mm"] - r["rebound_std_H1_mm"], q["rebound_range_min_H1_mm"], "min")
    assert_printed(r["rebound_mean_H1_mm"] + r["rebound_std_H1_mm"], q["rebound_range_max_H1_mm"], "max")


# ---- Eq. 2 and Eq. 4: measured friction coefficients

def test_static_friction_0_757_is_tan_of_sliding_angle_37_14():
    q = quantities("measured_bench")
    assert_printed(stats.static_friction_from_angle(float(q["sliding_angle_alpha_deg"])),
                   q["static_friction_mu_s"], "mu_s")


def test_static_friction_spread_0_157_is_lower_side_of_tan():
    """±0.157 equals tan(37.14°) − tan(37.14° − 6.14°); the upper side would be larger (NOTES.md)."""
    t = load_paper_table("measured_bench", ("quantity", "value", "spread"), raw=True).set_index("quantity")
    alpha, s_alpha = float(t.loc["sliding_angle_alpha_deg", "value"]), float(t.loc["sliding_angle_alpha_deg", "spread"])
    lower = stats.static_friction_from_angle(alpha) - stats.static_friction_from_angle(alpha - s_alpha)
    upper = stats.static_friction_from_angle(alpha + s_alpha) - stats.static_friction_from_angle(alpha)
    printed = t.loc["static_friction_mu_s", "spread"]
    assert_printed(lower, printed, "mu_s lower spread")
    assert abs(upper - float(printed)) > printed_half_unit(printed)


def test_rolling_friction_0_11_from_S_300_beta_20_L_656_3():
    q = quantities("measured_bench")
    mur = stats.rolling_friction_from_distances(float(q["rolling_incline_distance_S_mm"]),
                                                float(q["rolling_incline_angle_beta_deg"]),
                                                float(q["rolling_horizontal_distance_L_mm"]))
    assert_printed(mur, q["rolling_friction_mu_r"], "mu_r")


# ---- Eq. 6 (Table 2)

def test_eq6_coefficients_and_r2_from_table2():
    curve, printed = table_curve("eq6"), printed_equation("eq6")
    check_curve_coefficients(curve, printed, "eq6")
    assert_printed(curve.r_squared, printed["r_squared"], "eq6 R^2")


def test_eq6_restitution_0_508_from_rebound_108_84():
    curve, printed = table_curve("eq6"), printed_equation("eq6")
    assert_printed(curve.inverse(float(printed["target_y"])), printed["solved_x"], "x1")


# ---- Eq. 7 (Table 3)

def test_eq7_printed_coefficients_are_not_those_of_table3_as_printed():
    """Table 3 as printed (row 4 = 37.28°) gives a = −17.78, b = 63.41, c = −0.657, not Eq. 7."""
    curve, printed = table_curve("eq7"), printed_equation("eq7")
    off = [t for t, a in (("a_x2", "a"), ("b_x", "b"), ("c", "c"))
           if abs(getattr(curve, a) - float(printed[t])) > printed_half_unit(printed[t])]
    assert off == ["a_x2", "b_x", "c"]


def test_eq7_coefficients_reproduced_when_table3_row4_is_37_26():
    """The typo: with 37.26° instead of 37.28° all three printed coefficients come out."""
    row4 = load_paper_table("table3_static_friction", ("inclination_angle_y2_deg",))["inclination_angle_y2_deg"][3]
    assert row4 == 37.28
    check_curve_coefficients(table_curve("eq7", replace={3: 37.26}), printed_equation("eq7"), "eq7 (37.26)")


def test_eq7_r2_prints_as_1_from_table3():
    """R² = 1 as printed: it rounds to 1.0000 at the four decimals the paper gives the other R²."""
    curve, printed = table_curve("eq7"), printed_equation("eq7")
    assert printed["r_squared"] == "1"
    assert abs(curve.r_squared - 1.0) <= 0.5e-4


def test_eq7_static_friction_0_757_from_angle_37_14():
    curve, printed = table_curve("eq7"), printed_equation("eq7")
    assert_printed(curve.inverse(float(printed["target_y"])), printed["solved_x"], "x2")


# ---- Eq. 8 (Table 4)

def test_eq8_coefficients_and_r2_from_table4():
    curve, printed = table_curve("eq8"), printed_equation("eq8")
    check_curve_coefficients(curve, printed, "eq8")
    assert_printed(curve.r_squared, printed["r_squared"], "eq8 R^2")


def test_eq8_rolling_friction_0_099_from_distance_656_3():
    curve, printed = table_curve("eq8"), printed_equation("eq8")
    assert printed["target_y"] == quantities("measured_bench")["rolling_horizontal_distance_L_mm"]
    assert_printed(curve.inverse(float(printed["target_y"])), printed["solved_x"], "x3")
