"""Readers shared by the tests of the committed large beet-beet sets (test_large_*.py)."""

import json

from beetdem.reference import reference_dir


def set_meta(kind, name):
    """The sidecar of ``reference/<kind>/<name>.csv``."""
    return json.loads((reference_dir(kind) / f"{name}.meta.json").read_text())


def centre_runs(t7):
    """The nine centre runs of a Table 7."""
    return t7[(t7.A_coded == 0) & (t7.B_coded == 0) & (t7.C_coded == 0)]


def pile_angles(row):
    """The angles [deg] of the piles averaged into one run of a Table 7."""
    return [float(a) for a in str(row.pile_angles_deg).split(";")]
