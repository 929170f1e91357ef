"""The run stores' code version counts code, not comments or docstrings
(beetdem.calibrate.source_version)."""

import pytest

from beetdem.calibrate.beet_beet import code_version
from beetdem.calibrate.source_version import source_version

pytestmark = pytest.mark.physics

CODE = '''"""Module docstring."""

FACTOR = 2.0
"""What FACTOR is."""


def scale(x):
    """Scale x."""
    return FACTOR * x   # a comment
'''


def _version(tmp_path, text, name="m.py"):
    f = tmp_path / name
    f.write_text(text)
    return source_version([f])


def test_a_docstring_comment_or_layout_edit_keeps_the_code_version(tmp_path):
    edited = (CODE.replace("Module docstring.", "Another docstring, longer.")
              .replace("Scale x.", "Scale x [m].").replace("# a comment", "# another")
              .replace('"""What FACTOR is."""\n', "").replace("def scale", "\n\ndef scale"))
    assert _version(tmp_path, edited) == _version(tmp_path, CODE)


def test_a_code_edit_changes_the_code_version(tmp_path):
    base = _version(tmp_path, CODE)
    assert _version(tmp_path, CODE.replace("2.0", "2.5")) != base
    assert _version(tmp_path, CODE.replace("FACTOR * x", "x * FACTOR")) != base
    assert _version(tmp_path, CODE, name="other.py") != base


def test_a_function_whose_body_is_only_a_docstring_is_still_hashed(tmp_path):
    only_doc = 'def f():\n    """Nothing yet."""\n'
    assert _version(tmp_path, only_doc) == _version(tmp_path, "def f():\n    pass\n")
    assert _version(tmp_path, only_doc) != _version(tmp_path, "def g():\n    pass\n")


def test_the_pipelines_code_version_is_twelve_hex_digits():
    v = code_version()
    assert len(v) == 12 and int(v, 16) >= 0
