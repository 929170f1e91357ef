"""The statistics layer and the reference loader stand alone: no Numba, no engine."""

import subprocess
import sys

import pytest

pytestmark = pytest.mark.paper


def test_stats_reference_and_paper_stats_import_without_numba_or_engine():
    code = ("import sys, beetdem.stats, beetdem.reference, beetdem.paper_stats; "
            "bad = sorted(m for m in sys.modules if m == 'numba' or m.startswith('numba.') "
            "or m.startswith('beetdem.') and m.split('.')[1] not in ('stats', 'reference', 'paper_stats', 'materials')); "
            "print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
