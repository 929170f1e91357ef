"""The code version of a run store: a hash of the sources a run depends on, taken as code.

Stores are keyed by it (:class:`beetdem.calibrate.runner.ResultStore`; the pipelines also name
their store folders after it), so that a result computed by other code is never handed back.
Each file enters as its name and its syntax tree with every bare string statement (docstrings)
removed, dumped without source positions: editing a comment, a docstring or the layout keeps the
version, any change of the code itself gives a new one.  The dump is that of the running
Python's :mod:`ast`, so another Python version may give another code version.
"""

from __future__ import annotations

import ast
import hashlib
from pathlib import Path


def _is_bare_string(statement: ast.stmt) -> bool:
    return (isinstance(statement, ast.Expr) and isinstance(statement.value, ast.Constant)
            and isinstance(statement.value.value, str))


def code_tree(source: str, filename: str = "<source>") -> str:
    """The dump of ``source``'s syntax tree without bare string statements or positions."""
    tree = ast.parse(source, filename=filename)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and any(_is_bare_string(s) for s in body):
            node.body = [s for s in body if not _is_bare_string(s)] or [ast.Pass()]
    return ast.dump(tree, include_attributes=False)


def update_with_sources(h, paths) -> None:
    """Feed each file's name and :func:`code_tree` into the hash object ``h``, in order."""
    for p in map(Path, paths):
        h.update(p.name.encode())
        h.update(code_tree(p.read_text(encoding="utf-8"), str(p)).encode())


def source_version(paths) -> str:
    """Short (12 hex digits) SHA-256 of the sources ``paths`` as code (module docstring)."""
    h = hashlib.sha256()
    update_with_sources(h, paths)
    return h.hexdigest()[:12]
