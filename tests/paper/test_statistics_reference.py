"""Unit tests of beetdem.reference (the loader later tables build on)."""

import pytest

from beetdem import reference

pytestmark = pytest.mark.paper


def test_reference_dir_is_the_repository_reference_folder(repo_root):
    assert reference.reference_dir("paper") == (repo_root / "reference" / "paper").resolve()


def test_missing_column_is_a_clear_value_error_naming_it():
    with pytest.raises(ValueError, match=r"table2_restitution.csv lacks column\(s\) 'nonexistent_mm'"):
        reference.load_paper_table("table2_restitution", ("restitution_x1", "nonexistent_mm"))


def test_missing_table_and_directory_are_file_not_found():
    with pytest.raises(FileNotFoundError, match="no_such_table.csv"):
        reference.load_paper_table("no_such_table")
    with pytest.raises(FileNotFoundError, match="no_such_kind"):
        reference.reference_dir("no_such_kind")


def test_raw_keeps_printed_digits():
    t = reference.load_paper_table("table3_static_friction", raw=True)
    assert t["inclination_angle_y2_deg"][5] == "42.00"


@pytest.mark.parametrize("text, half", [("597", 0.5), ("0.1653", 5e-5), ("12.16", 0.005), ("-0.5376", 5e-5),
                                        ("7.7e10", 5e8), ("3e6", 5e5), ("0.3", 0.05)])
def test_printed_half_unit(text, half):
    assert reference.printed_half_unit(text) == pytest.approx(half)


def test_printed_half_unit_rejects_non_numbers():
    with pytest.raises(ValueError, match="not a printed number"):
        reference.printed_half_unit("<0.0001")
