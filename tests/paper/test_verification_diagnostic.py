"""The session-7 diagnostic of the beet–beet verification piles (NOTES.md, "Verification runs
against the CCD centre"): reads ``reference/regenerated/verification_seed_check.csv`` next to the
Table 7 and verification runs it was made against — those of session 9, read with the 15–85 %
window alone and kept in ``reference/regenerated/fraction_window/`` since the tables were
regenerated with the window in root diameters (session 10) — and checks each reading the notes
state."""

import numpy as np
import pandas as pd
import pytest

from beetdem.reference import load_table, reference_dir

pytestmark = pytest.mark.paper

CENTRE = (0.8, 1.0, 0.13)
RECOMMENDED = (0.811, 1.034, 0.132)


def _rows(point):
    v = load_table("regenerated", "verification_seed_check")
    at = np.isclose(v.restitution, point[0]) & np.isclose(v.static_friction, point[1]) \
        & np.isclose(v.rolling_friction, point[2])
    return v[at]


def _session9(name):
    return pd.read_csv(reference_dir("regenerated") / "fraction_window" / f"{name}.csv")


def _centre_piles():
    t = _session9("table7")
    c = t[(t.A_coded == 0) & (t.B_coded == 0) & (t.C_coded == 0)]
    return np.concatenate([np.array(s.split(";"), float) for s in c.pile_angles_deg])


def _verification(name):
    o = _session9("beet_beet_optimum")
    return o[o.set == name]


def _se(x):
    return np.std(x, ddof=1) / np.sqrt(len(x))


def test_recommended_point_at_seed_2501_repeats_its_committed_verification_pile():
    committed = _verification("iso_recommended")
    rerun = _rows(RECOMMENDED)
    first = float(committed[committed.seed == 2501].simulated_angle_deg.iloc[0])
    assert float(rerun[rerun.seed == 2501].angle_deg.iloc[0]) == pytest.approx(first, abs=1e-3)


def test_verification_seed_family_gives_the_design_centre_angle_at_the_centre():
    b = _rows(CENTRE).angle_deg.to_numpy()
    assert len(b) == 6
    centre = _centre_piles()
    delta = b.mean() - centre.mean()
    assert abs(delta) < 2.0 * np.hypot(_se(b), _se(centre))


def test_recommended_point_lies_above_the_centre_over_all_its_piles():
    c = _rows(RECOMMENDED)
    iso = np.concatenate([_verification("iso_recommended").simulated_angle_deg.to_numpy(),
                          c[c.seed != 2501].angle_deg.to_numpy()])
    centre = np.concatenate([_centre_piles(), _rows(CENTRE).angle_deg.to_numpy()])
    assert len(iso) == 12 and len(centre) == 33
    assert iso.mean() - centre.mean() > 2.0 * np.hypot(_se(iso), _se(centre))


def test_recommended_point_misses_the_measured_angle_by_more_than_one_percent_over_twelve_piles():
    c = _rows(RECOMMENDED)
    iso = np.concatenate([_verification("iso_recommended").simulated_angle_deg.to_numpy(),
                          c[c.seed != 2501].angle_deg.to_numpy()])
    assert abs(iso.mean() - 31.41) / 31.41 > 0.01
