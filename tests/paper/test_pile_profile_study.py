"""The pile-profile study (reference/paper/NOTES.md, "Why the angle grows with the pile"):
the same 30 lifted piles (250, 400 and 600 beets, 10 seeds each, beetdem's CCD centre) read
under the 15–85 % window and under the window in root diameters.  These tests read its rows in
reference/regenerated/pile_profile_study.csv; the declared reading and the insensitivity rule
are the ones stated before the runs."""

import numpy as np
import pandas as pd
import pytest

from beetdem.experiments.common import APEX_DIAMETERS, TOE_DIAMETERS
from beetdem.reference import reference_dir

pytestmark = pytest.mark.paper


@pytest.fixture(scope="module")
def study():
    d = pd.read_csv(reference_dir("regenerated") / "pile_profile_study.csv")
    return d.pivot_table(index="seed", columns="n_beets",
                         values=["run_angle_deg", "default_deg", "absolute_deg"])


def _insensitive(a, b) -> bool:
    """|Δ| < max(0.5°, 2·SE_Δ) over two independent sets of piles (the lift study's rule)."""
    se = np.hypot(a.std(ddof=1) / np.sqrt(len(a)), b.std(ddof=1) / np.sqrt(len(b)))
    return abs(b.mean() - a.mean()) < max(0.5, 2.0 * se)


def test_the_study_has_ten_piles_of_each_size_read_the_way_the_runs_read_them(study):
    assert list(study["default_deg"].columns) == [250, 400, 600]
    assert study["default_deg"].notna().sum().tolist() == [10, 10, 10]
    np.testing.assert_allclose(study["default_deg"], study["run_angle_deg"], atol=1e-3)


def test_the_study_read_the_window_the_experiments_now_measure_in():
    import json

    meta = json.loads((reference_dir("regenerated") / "pile_profile_study.meta.json").read_text())
    assert (meta["toe_d"], meta["apex_d"]) == (TOE_DIAMETERS, APEX_DIAMETERS)


def test_the_rise_with_the_number_of_beets_is_mostly_the_fraction_window(study):
    """Declared reading: the 250 → 600 rise (paired by seed) under the window in root diameters
    is less than half the rise under the 15–85 % window."""
    rise_fraction = (study["default_deg"][600] - study["default_deg"][250]).mean()
    rise_diameters = (study["absolute_deg"][600] - study["absolute_deg"][250]).mean()
    assert rise_fraction > 0
    assert abs(rise_diameters) < 0.5 * rise_fraction


def test_under_the_window_in_root_diameters_more_beets_are_insensitive_by_the_rule(study):
    """250 → 400 and 400 → 600 beets by the lift study's rule.  Only 10 seeds per size: the rule's
    2·SE_Δ is 2.3–3.4°, so this says no difference was detected, not that the angle is converged
    to 0.5° (NOTES.md)."""
    a = study["absolute_deg"]
    assert _insensitive(a[250], a[400])
    assert _insensitive(a[400], a[600])
