"""The threading layer beetdem asks Numba for (beetdem/_jit.py): OpenMP first where it
loads, the user's NUMBA_THREADING_LAYER honoured, and no result depending on the layer.

Each case runs in a fresh interpreter, because Numba picks its layer once per process, at
the first parallel launch."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.property

ROOT = Path(__file__).resolve().parents[2]

RUN = """
import hashlib, json, numba
import numpy as np
from tests.property.property_scenes import clumps_over_floor, simulate
bodies, walls = clumps_over_floor([0.1 * k % 1.0 for k in range(1, 22)])
sim = simulate(bodies, walls, steps=300, threads=2)
h = hashlib.sha256()
for a in (sim.pos, sim.quat, sim.vel, sim.angmom, sim.pair_hist[:sim.n_pairs], sim.slot_hist):
    h.update(np.ascontiguousarray(a).tobytes())
print(json.dumps({"layer": numba.threading_layer(), "hash": h.hexdigest()}))
"""


def _run(**env):
    full = {k: v for k, v in os.environ.items()
            if k not in ("NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY")}
    full.update(env, NUMBA_NUM_THREADS="2", PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", RUN], env=full, cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def _omp_loads() -> bool:
    probe = "from numba.np.ufunc import omppool"
    return subprocess.run([sys.executable, "-c", probe], capture_output=True).returncode == 0


def test_the_default_layer_is_openmp_where_it_loads_and_the_users_choice_is_kept():
    default, chosen = _run(), _run(NUMBA_THREADING_LAYER="workqueue")
    assert default["layer"] == ("omp" if _omp_loads() else default["layer"])
    assert default["layer"] in ("omp", "tbb", "workqueue")
    assert chosen["layer"] == "workqueue"
    assert chosen["hash"] == default["hash"], "the threading layer changed a result"
