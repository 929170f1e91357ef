"""Loading the stored reference tables (``reference/`` at the repository root).

Three kinds of stored numbers are kept apart (see ``reference/paper/README.md``):
``reference/paper/`` holds values transcribed from the paper and is never
regenerated; ``reference/regenerated/`` holds what beetdem's own simulations
give.  This module only *reads* them.  Its whole public API:

``reference_dir(kind="paper") -> Path``
    The directory ``<repo>/reference/<kind>``, located as
    ``Path(beetdem.__file__).parents[1] / "reference"``; ``FileNotFoundError``
    naming the path when it is absent (e.g. an installed wheel without the
    repository).
``load_table(kind, name, required_columns=(), *, raw=False) -> DataFrame``
    Read ``<name>.csv`` (the suffix is optional) from ``reference_dir(kind)``;
    ``ValueError`` naming the file and every missing column when one of
    ``required_columns`` is absent.  ``raw=True`` keeps every cell as the
    printed text (``str``; empty cells become ``""``) so that the number of
    printed digits survives; otherwise pandas parses numbers.
``load_paper_table(name, required_columns=(), *, raw=False) -> DataFrame``
    ``load_table("paper", ...)``.
``quantities(name, kind="paper") -> dict[str, str]``
    For long tables with ``quantity`` and ``value`` columns: the mapping
    quantity -> printed value text.
``printed_half_unit(text) -> float``
    Half a unit of the last printed digit of a number as printed
    ("597" -> 0.5, "0.1653" -> 5e-05, "7.7e10" -> 5e8): the rounding
    uncertainty of a transcribed value.
"""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

import beetdem

__all__ = [
    "reference_dir",
    "load_table",
    "load_paper_table",
    "quantities",
    "printed_half_unit",
]


def reference_dir(kind: str = "paper") -> Path:
    """Return ``<repo>/reference/<kind>``; FileNotFoundError if it does not exist."""
    root = Path(beetdem.__file__).resolve().parents[1] / "reference"
    path = root / kind
    if not path.is_dir():
        raise FileNotFoundError(
            f"reference directory {path} not found (beetdem must be run from a "
            f"checkout of the repository, installed with 'pip install -e .')")
    return path


def load_table(kind: str, name: str, required_columns=(), *, raw: bool = False) -> pd.DataFrame:
    """Read ``reference/<kind>/<name>.csv`` and check that its required columns exist.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If any of ``required_columns`` is missing (all missing columns are named).
    """
    filename = name if name.endswith(".csv") else f"{name}.csv"
    path = reference_dir(kind) / filename
    if not path.is_file():
        raise FileNotFoundError(f"reference table {path} not found")
    if raw:
        frame = pd.read_csv(path, dtype=str, keep_default_na=False)
    else:
        frame = pd.read_csv(path)
    missing = [c for c in required_columns if c not in frame.columns]
    if missing:
        raise ValueError(
            f"reference table {path.name} lacks column(s) {', '.join(map(repr, missing))}; "
            f"it has {', '.join(map(repr, frame.columns))}")
    return frame


def load_paper_table(name: str, required_columns=(), *, raw: bool = False) -> pd.DataFrame:
    """Read a table transcribed from the paper (``reference/paper/<name>.csv``)."""
    return load_table("paper", name, required_columns, raw=raw)


def quantities(name: str, kind: str = "paper") -> dict[str, str]:
    """Mapping quantity -> printed value text of a long table (columns ``quantity``, ``value``)."""
    frame = load_table(kind, name, ("quantity", "value"), raw=True)
    duplicated = frame["quantity"][frame["quantity"].duplicated()].tolist()
    if duplicated:
        raise ValueError(f"reference table {name}: duplicated quantities {duplicated}")
    return dict(zip(frame["quantity"], frame["value"]))


_NUMBER = re.compile(r"^[+-]?(\d*)(?:\.(\d*))?(?:[eE]([+-]?\d+))?$")


def printed_half_unit(text: str) -> float:
    """Half a unit of the last printed digit of ``text`` ("12.16" -> 0.005).

    Raises ValueError if ``text`` is not a plain decimal number.
    """
    match = _NUMBER.match(str(text).strip())
    if match is None or not (match.group(1) or match.group(2)):
        raise ValueError(f"not a printed number: {text!r}")
    decimals = len(match.group(2) or "")
    exponent = int(match.group(3) or 0)
    return 0.5 * 10.0 ** (exponent - decimals)
