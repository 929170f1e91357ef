"""Issue 6 acceptance: "where beetdem's ANOVA ranks the factors differently from the paper, the
report says so; it is a finding, not a failure" (the tolerance check ``table8_factor_ranking``,
kind ``ranking``: the factors ordered by the F value of their linear term in Table 8)."""

import pandas as pd
import pytest

from beetdem.reference import reference_dir
from beetdem.tolerance_report import evaluate, evaluate_check, format_report, load_checks

pytestmark = pytest.mark.paper

CHECK = next(c for c in load_checks() if c["name"] == "table8_factor_ranking")


def _table8(folder, f_values, p_values):
    rows = [dict(source=s, f_value=f, p_value=p) for s, f, p in zip("ABC", f_values, p_values)]
    pd.DataFrame(rows).to_csv(folder / "table8.csv", index=False)
    return folder


def test_the_paper_ranks_static_friction_then_restitution_then_rolling_friction(tmp_path):
    """Section 3.4.4: μs > e > μr, the order of Table 8's F values (80.2, 41.2, 15.9)."""
    row, = evaluate_check(CHECK, tmp_path)       # no regenerated Table 8 yet
    assert row.status == "missing"
    paper = pd.read_csv(reference_dir("paper") / "table8_anova.csv").set_index("source")
    assert list(paper.loc[["A", "B", "C"], "f_value"].sort_values(ascending=False).index) == ["B", "A", "C"]


def test_the_same_order_agrees(tmp_path):
    row, = evaluate_check(CHECK, _table8(tmp_path, (41.0, 80.0, 16.0), (1e-4, 1e-4, 2e-3)))
    assert (row.status, row.regenerated, row.reference) == ("agrees", 1.0, "B > A > C")
    assert "draw" not in row.difference


def test_a_different_order_is_reported_as_a_finding_not_a_failure(tmp_path):
    row, = evaluate_check(CHECK, _table8(tmp_path, (1.0, 0.5, 3.0), (0.3, 0.5, 0.1)))
    assert row.status == "differs" and row.regenerated == pytest.approx(-1.0)   # reversed
    assert row.difference.startswith("beetdem: C (rolling friction) > A (restitution) > B (static friction)")
    assert "order is a draw" in row.difference      # no term significant at 5 %
    assert "1 differ (not failures)" in format_report([row]) and "0 fail" in format_report([row])


def test_the_committed_table8_states_beetdems_order():
    """Read from the committed full-fidelity Table 8, whatever its order is."""
    row, = (r for r in evaluate() if r.check == "table8_factor_ranking")
    t8 = pd.read_csv(reference_dir("regenerated") / "table8.csv").set_index("source")
    ours = list(t8.loc[["A", "B", "C"], "f_value"].sort_values(ascending=False).index)
    assert row.status == ("agrees" if ours == ["B", "A", "C"] else "differs")
    assert row.difference.startswith("beetdem: " + " > ".join(ours[:1]))
