"""The paper's statistics recomputed from its own tables (``reference/paper/``).

Pure functions, no printing: the building blocks (``table_curve``,
``table6_levels``, ``table7_design``, ``eq9_surface``, ``table8_anova``,
``table8_allowance``) and :func:`paper_comparisons`, which returns one
:class:`Comparison` per printed number — the paper's value, beetdem's value, the
difference and the tolerance (half a unit of the paper's last printed digit
unless the record says otherwise).  ``beetdem paper-stats`` only formats them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from beetdem import stats
from beetdem.reference import load_paper_table, printed_half_unit, quantities

__all__ = ["Comparison", "table_curve", "printed_equation", "table6_levels", "table7_design",
           "eq9_surface", "table8_anova", "table8_allowance", "eq10_bounds", "paper_comparisons",
           "FACTORS", "TABLE8_FIELDS"]

FACTORS = ("restitution", "static_friction", "rolling_friction")
"""Natural-unit factor columns of Tables 5 and 6 (Table 7's A, B, C)."""

TABLE8_FIELDS = (("sum_of_squares", "sum_of_squares"), ("f_value", "f_value"), ("p_value", "p_value"))
"""(Table 8 CSV column, AnovaRow attribute) pairs compared number by number."""

_CURVES = {
    "eq6": ("table2_restitution", "restitution_x1", "rebound_height_y1_mm"),
    "eq7": ("table3_static_friction", "static_friction_x2", "inclination_angle_y2_deg"),
    "eq8": ("table4_rolling_friction", "rolling_friction_x3", "rolling_distance_y3_mm"),
}


@dataclass(frozen=True)
class Comparison:
    """One printed number of the paper next to beetdem's recomputation.

    ``relation`` says how they are compared: ``"approx"`` — agree when
    |beetdem − paper| <= tolerance; ``"below"`` — the paper prints an upper bound
    ("<0.0001"), agree when beetdem < paper; ``"info"`` — no printed value
    (``paper_text`` empty), reported for information only.
    """

    section: str
    quantity: str
    paper_text: str
    beetdem: float
    tolerance: float
    note: str = ""
    relation: str = "approx"

    @property
    def paper(self) -> float | None:
        return float(self.paper_text) if self.paper_text else None

    @property
    def difference(self) -> float | None:
        return None if self.paper is None else self.beetdem - self.paper

    @property
    def agrees(self) -> bool | None:
        if self.relation == "info":
            return None
        if self.relation == "below":
            return self.beetdem < self.paper
        return abs(self.difference) <= self.tolerance

    def as_dict(self) -> dict:
        d = asdict(self)
        d.update(paper=self.paper, difference=self.difference, agrees=self.agrees)
        return d


# ---------------------------------------------------------------- building blocks

def table_curve(equation: str, replace: dict | None = None) -> stats.QuadraticCurve:
    """Quadratic fit of the table behind ``equation`` ('eq6', 'eq7', 'eq8').

    ``replace`` maps a row index (0-based) to a substitute y, for what-if checks
    such as Table 3's fourth angle (see NOTES.md).
    """
    table, xcol, ycol = _CURVES[equation]
    frame = load_paper_table(table, (xcol, ycol))
    y = frame[ycol].to_numpy(dtype=float).copy()
    for row, value in (replace or {}).items():
        y[row] = value
    return stats.fit_quadratic(frame[xcol].to_numpy(dtype=float), y)


def printed_equation(equation: str) -> dict[str, str]:
    """Printed terms of ``equation`` as text (``printed_equations.csv``)."""
    frame = load_paper_table("printed_equations", ("equation", "term", "value"), raw=True)
    rows = frame[frame["equation"] == equation]
    if rows.empty:
        raise ValueError(f"no printed equation {equation!r} in printed_equations.csv")
    return dict(zip(rows["term"], rows["value"]))


def table6_levels() -> stats.FactorLevels:
    """−1/0/+1 levels from Table 5's steepest-ascent path (Section 3.4.2)."""
    t5 = load_paper_table("table5_steepest_ascent", FACTORS + ("relative_error_pct",))
    return stats.levels_from_path(t5[list(FACTORS)].to_numpy(float), t5["relative_error_pct"], FACTORS)


def table7_design(alpha: str = "exact") -> tuple[np.ndarray, np.ndarray]:
    """Table 7's coded design (23, 3) and response Y [%].

    ``alpha='printed'`` keeps the axial levels as printed (±1.682);
    ``alpha='exact'`` replaces them by the rotatable α = 8^(1/4) = 1.68179…,
    after checking that they agree to the printed digits.
    """
    t7 = load_paper_table("table7_ccd", ("A_coded", "B_coded", "C_coded", "relative_error_Y_pct"))
    coded = t7[["A_coded", "B_coded", "C_coded"]].to_numpy(float)
    y = t7["relative_error_Y_pct"].to_numpy(float)
    if alpha == "printed":
        return coded, y
    if alpha != "exact":
        raise ValueError(f"alpha must be 'exact' or 'printed', got {alpha!r}")
    a = stats.rotatable_alpha(3)
    axial = np.abs(coded) > 1.0 + 1e-9
    if np.any(np.abs(np.abs(coded[axial]) - a) > 0.0005 + 1e-12):
        raise ValueError(f"Table 7's axial levels {np.unique(coded[axial])} are not ±{a:.4f} to 3 decimals")
    coded = coded.copy()
    coded[axial] = np.sign(coded[axial]) * a
    return coded, y


def eq9_surface(alpha: str = "exact", response=None) -> stats.QuadraticSurface:
    """Full quadratic model of Table 7 (Eq. 9), optionally with a substitute response."""
    coded, y = table7_design(alpha)
    return stats.fit_quadratic_surface(coded, y if response is None else response, ("A", "B", "C"))


def table8_anova(alpha: str = "exact", ss_type: int = 3, response=None) -> dict[str, stats.AnovaRow]:
    """ANOVA of Eq. 9 keyed by Table 8's ``source`` names."""
    return {row.source: row for row in stats.anova(eq9_surface(alpha, response), ss_type)}


def table8_allowance(ss_type: int = 3) -> dict[tuple[str, str], float]:
    """Worst-case shift of every Table 8 entry from Table 7's printed rounding.

    Y printed to 2 decimals (±0.005 each) and α printed as 1.682 (±0.0005):
    w_Y Σ|∂s/∂Y_i| + w_α |∂s/∂α|, plus the exact second-order term n·w_Y² for
    sums of squares (see :mod:`beetdem.stats.rounding`), evaluated with Table 7
    as printed.  Keys are (source, field) with field one of ``sum_of_squares``,
    ``f_value``, ``p_value``.
    """
    coded, y = table7_design("printed")
    axial = np.abs(coded) > 1.0 + 1e-9
    keys = [(r.source, f) for r in stats.anova(eq9_surface("printed"), ss_type)
            for _, f in TABLE8_FIELDS if getattr(r, f) is not None]

    def entries(yv, a):
        c = coded.copy()
        c[axial] = np.sign(c[axial]) * a
        rows = {r.source: r for r in stats.anova(stats.fit_quadratic_surface(c, yv, ("A", "B", "C")), ss_type)}
        return np.array([getattr(rows[s], f) for s, f in keys])

    by_y = stats.worst_case_rounding_shift(lambda v: entries(v, 1.682), y, 0.005)
    by_alpha = stats.worst_case_rounding_shift(lambda v: entries(y, v[0]), np.array([1.682]), 0.0005)
    total = by_y + by_alpha
    return {key: float(t + (y.size * 0.005 ** 2 if key[1] == "sum_of_squares" else 0.0))
            for key, t in zip(keys, total)}


def eq10_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Eq. 10's natural-unit bounds (3, 2) and the paper's chosen point (3,)."""
    t = load_paper_table("eq10_optimum", ("factor", "lower", "upper", "chosen")).set_index("factor")
    t = t.loc[list(FACTORS)]
    return t[["lower", "upper"]].to_numpy(float), t["chosen"].to_numpy(float)


# ---------------------------------------------------------------- comparisons

def _cmp(section, quantity, text, value, tol=None, note=""):
    tol = printed_half_unit(text) if tol is None else tol
    return Comparison(section, quantity, str(text), float(value), float(tol), note)


def _curves() -> list[Comparison]:
    out = []
    sections = {"eq6": "3.1 Eq. 6 (Table 2)", "eq7": "3.2 Eq. 7 (Table 3)", "eq8": "3.3 Eq. 8 (Table 4)"}
    for eq, section in sections.items():
        printed = printed_equation(eq)
        curve = table_curve(eq)
        note = "Table 3 as printed (row 4 = 37.28); NOTES.md item 4" if eq == "eq7" else ""
        for term, attr in (("a_x2", "a"), ("b_x", "b"), ("c", "c")):
            out.append(_cmp(section, f"{eq} {term}", printed[term], getattr(curve, attr), note=note))
        r2_tol = 0.5e-4 if printed["r_squared"] == "1" else None
        out.append(_cmp(section, f"{eq} R^2", printed["r_squared"], curve.r_squared, r2_tol))
        out.append(_cmp(section, f"{eq} x at y = {printed['target_y']}", printed["solved_x"],
                        curve.inverse(float(printed["target_y"]))))
        if eq == "eq7":
            fixed = table_curve("eq7", replace={3: 37.26})
            for term, attr in (("a_x2", "a"), ("b_x", "b"), ("c", "c")):
                out.append(_cmp(section, f"eq7 {term} (row 4 = 37.26)", printed[term],
                                getattr(fixed, attr), note="Table 3 row 4 read as 37.26 (NOTES.md item 4)"))
    return out


def _bench() -> list[Comparison]:
    out = []
    reb = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm", "restitution_e"),
                           raw=True)
    for _, r in reb.iterrows():
        e = stats.restitution_from_heights(float(r["drop_height_H0_mm"]), float(r["rebound_mean_H1_mm"]))
        out.append(_cmp("2.2.1 Eq. 1", f"e at H0 = {r['drop_height_H0_mm']} mm", r["restitution_e"], e))
    q = quantities("measured_bench")
    for end in ("min", "max"):
        e = stats.restitution_from_heights(float(q["rebound_range_drop_height_H0_mm"]),
                                           float(q[f"rebound_range_{end}_H1_mm"]))
        out.append(_cmp("2.2.1 Eq. 1", f"e range {end} (H0 = {q['rebound_range_drop_height_H0_mm']} mm)",
                        q[f"restitution_range_{end}_e"], e))
    alpha = float(q["sliding_angle_alpha_deg"])
    out.append(_cmp("2.2.1 Eq. 2", "mu_s = tan(alpha)", q["static_friction_mu_s"],
                    stats.static_friction_from_angle(alpha)))
    mur = stats.rolling_friction_from_distances(float(q["rolling_incline_distance_S_mm"]),
                                                float(q["rolling_incline_angle_beta_deg"]),
                                                float(q["rolling_horizontal_distance_L_mm"]))
    out.append(_cmp("2.2.1 Eq. 4", "mu_r from S, beta, L", q["rolling_friction_mu_r"], mur))
    return out


def _validation() -> list[Comparison]:
    out = []
    summary = load_paper_table("validation_summary", ("experiment", "measured_mm", "measured_deg", "mean_mm",
                                                      "mean_deg", "relative_error_pct", "section"), raw=True)
    runs = load_paper_table("validation_runs", ("experiment", "simulated_mm", "simulated_deg"))
    for _, r in summary.iterrows():
        unit = "mm" if r["measured_mm"] else "deg"
        measured = float(r[f"measured_{unit}"])
        mean_text = r[f"mean_{unit}"]
        sel = runs[runs["experiment"] == r["experiment"]][f"simulated_{unit}"].to_numpy(float)
        section = f"{r['section'].split(';')[0]} Eq. 5"
        if sel.size:
            out.append(_cmp(section, f"{r['experiment']} mean of runs [{unit}]", mean_text, sel.mean()))
            raw_err = stats.relative_error_pct(sel.mean(), measured)
            c = _cmp(section, f"{r['experiment']} error, unrounded mean [%]", r["relative_error_pct"], raw_err)
            if not c.agrees:
                c = _cmp(section, c.quantity, c.paper_text, raw_err,
                         note="the paper rounded the mean first (NOTES.md item 10)")
            out.append(c)
        out.append(_cmp(section, f"{r['experiment']} error, printed mean [%]", r["relative_error_pct"],
                        stats.relative_error_pct(float(mean_text), measured)))
    t5 = load_paper_table("table5_steepest_ascent", ("group", "simulated_angle_deg", "measured_angle_deg",
                                                     "relative_error_pct"), raw=True)
    for _, r in t5.iterrows():
        out.append(_cmp("3.4.2 Table 5 Eq. 5", f"group {r['group']} relative error [%]", r["relative_error_pct"],
                        stats.relative_error_pct(float(r["simulated_angle_deg"]),
                                                 float(r["measured_angle_deg"]))))
    return out


def _rsm() -> list[Comparison]:
    out = []
    levels = table6_levels()
    t6 = load_paper_table("table6_coding", ("coded_level",) + FACTORS, raw=True)
    a = stats.rotatable_alpha(3)
    for _, r in t6.iterrows():
        z = float(r["coded_level"])
        z = np.sign(z) * a if abs(z) > 1 else z
        natural = levels.natural(np.full(3, z))
        for i, f in enumerate(FACTORS):
            out.append(_cmp("3.4.2 Table 6 (Table 5 c, d, e)", f"{f} at coded {r['coded_level']}", r[f],
                            natural[i]))
    printed = printed_equation("eq9")
    surface = eq9_surface("exact")
    for term, value in surface.coefficients.items():
        key = "intercept" if term == "Intercept" else term
        out.append(_cmp("3.4.3 Eq. 9 (Table 7)", f"eq9 {key}", printed[key], value))
    out.append(_cmp("3.4.3 Eq. 9 (Table 7)", "eq9 R^2", printed["r_squared"], surface.r_squared))
    out.append(Comparison("3.4.3 Eq. 9 (Table 7)", "eq9 adjusted R^2", "", surface.adj_r_squared, 0.0,
                          "not printed by the paper", "info"))
    out.append(Comparison("3.4.3 Eq. 9 (Table 7)", "eq9 predicted R^2 (PRESS)", "", surface.predicted_r_squared,
                          0.0, "not printed by the paper", "info"))
    t8 = load_paper_table("table8_anova", ("source", "sum_of_squares", "df", "f_value", "p_value", "p_below"),
                          raw=True)
    rows = table8_anova("exact", 3)
    # the rounding allowance is reported beside the sharp comparison (NOTES.md item 16)
    allowance = table8_allowance(3)
    for _, r in t8.iterrows():
        row = rows[r["source"]]
        out.append(_cmp("3.4.3 Table 8 (type III SS)", f"{r['source']} df", r["df"], row.df, 0.0))
        for col, attr in TABLE8_FIELDS:
            if r[col]:
                out.append(_cmp("3.4.3 Table 8 (type III SS)", f"{r['source']} {col}", r[col], getattr(row, attr),
                                note=f"Table 7 rounding could move it by {allowance[(r['source'], attr)]:.2g}"))
        if r["p_below"]:
            out.append(Comparison("3.4.3 Table 8 (type III SS)", f"{r['source']} p_value (printed <{r['p_below']})",
                                  r["p_below"], row.p_value, 0.0, "printed as an upper bound", "below"))
    return out


def _optimum() -> list[Comparison]:
    surface = eq9_surface("exact")
    levels = table6_levels()
    bounds, chosen = eq10_bounds()
    minima = stats.constrained_minima(surface, levels, bounds)
    best = minima[0]
    note = f"{len(minima)} distinct local minimum/minima in the Eq. 10 box; NOTES.md item 22"
    chosen_text = load_paper_table("eq10_optimum", ("factor", "chosen"), raw=True).set_index("factor")["chosen"]
    out = []
    for i, f in enumerate(FACTORS):
        out.append(_cmp("3.4.5 Eq. 10", f"{f}: model minimum vs paper's choice", chosen_text[f],
                        best.natural[i], note=note))
    out.append(Comparison("3.4.5 Eq. 10", "predicted Y [%] at the model minimum", "", best.predicted, 0.0,
                          "the paper prints no predicted Y", "info"))
    out.append(Comparison("3.4.5 Eq. 10", "predicted Y [%] at the paper's choice", "",
                          surface.predict(levels.coded(chosen)), 0.0, "the paper prints no predicted Y", "info"))
    return out


def paper_comparisons() -> list[Comparison]:
    """Every recomputed number of the paper next to its printed value (see module docstring)."""
    return _curves() + _bench() + _validation() + _rsm() + _optimum()
