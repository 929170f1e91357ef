"""Kernels that borrow their arrays (beetdem/_jit.py: ``kernel(borrow=True)``) are compiled
without Numba's reference-counting runtime: a call to one costs no atomic incref/decref per
array argument.  On a one-body scene that bookkeeping had been most of the step (the
tilting plate 21 → 7 µs per step, bench/README.md, "Reference counting of array
arguments").  Their results are bitwise those of the counted kernels: the one-thread
(borrowed twins) against two-thread (counted parallel kernels) comparison of
tests/property/test_scene_invariance.py covers the step.

The machine code is inspected in a fresh process with an empty Numba cache (code loaded
from the cache cannot be inspected)."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from numba.core.errors import TypingError

from beetdem._jit import kernel, serial
from beetdem.engine import integrate, neighbours

pytestmark = pytest.mark.physics

ROOT = Path(__file__).resolve().parents[2]

PROBE = textwrap.dedent('''
    import json, sys
    import numpy as np
    from beetdem._jit import kernel, serial

    def increfs(dispatcher):
        """Calls of NRT_incref in the compiled code of every signature (callees included)."""
        n = 0
        for ir in dispatcher.inspect_llvm().values():
            assert "define" in ir, "no LLVM IR to inspect"
            n += ir.count("call void @NRT_incref")
        return n

    def row_sum(a, i):
        return a[i, 0] + a[i, 1] + a[i, 2]

    counted_row_sum = kernel(row_sum)
    borrowed_row_sum = kernel(borrow=True)(row_sum)

    @kernel
    def sum_counted(a):
        s = 0.0
        for i in range(a.shape[0]):
            s += counted_row_sum(a, i)
        return s

    @kernel(borrow=True)
    def sum_borrowed(a):
        s = 0.0
        for i in range(a.shape[0]):
            s += borrowed_row_sum(a, i)
        return s

    a = np.random.default_rng(3).normal(size=(50, 3))
    out = {"same": sum_counted(a) == sum_borrowed(a), "borrowed": increfs(sum_borrowed)}
    if "--slide" in sys.argv:
        import gc
        from numba.core.runtime import rtsys
        from beetdem.engine import contacts
        from beetdem.engine.simulation import Simulation
        from beetdem.experiments import slide
        before = rtsys.get_allocation_stats()
        p = slide.SlideParams()
        sim = Simulation(slide.build_scene(p), threads=1)
        sim.advance(20)
        sim = Simulation(slide.build_tilt_scene(p, sim.pos[0], sim.quat[0], sim.vel[0],
                                                sim.omega[0]), dt=sim.dt, threads=1)
        sim.advance(20)
        del sim
        gc.collect()
        after = rtsys.get_allocation_stats()
        out["nrt_allocations"] = after.alloc - before.alloc
        out["nrt_unfreed"] = (after.alloc - before.alloc) - (after.free - before.free)
        twin = serial(contacts.wall_forces)
        out["wall_forces_twin"] = increfs(twin)
        # the control: the same source compiled with the runtime, for the same signature
        import numba
        counted = numba.njit(error_model="numpy")(twin.py_func)
        counted.compile(twin.signatures[0])
        out["wall_forces_counted"] = increfs(counted)
    print(json.dumps(out))
''')


def _probe(tmp_path, *args) -> dict:
    script = tmp_path / "probe_borrow.py"
    script.write_text(PROBE)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"), NUMBA_NRT_STATS="1",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True,
                         env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.splitlines()[-1])


def test_a_borrowing_kernel_counts_no_references_and_gives_the_same_result(tmp_path):
    r = _probe(tmp_path)
    assert r["same"]
    assert r["borrowed"] == 0


@pytest.fixture(scope="module")
def slide_probe(tmp_path_factory):
    """One fresh-process tilting-plate probe (its compilation is most of this file's time)."""
    return _probe(tmp_path_factory.mktemp("borrow"), "--slide")


def test_the_tilting_plate_wall_contacts_count_no_references(slide_probe):
    """The one-body mesh-wall step (mesh detection, Voronoi checks, the contact law) runs in
    the serial twin of wall_forces without one incref; compiled with the runtime, the same
    source increfs its arrays (the control)."""
    r = slide_probe
    assert r["wall_forces_counted"] > 0
    assert r["wall_forces_twin"] == 0


def test_borrowing_kernels_leak_nothing(slide_probe):
    """Everything the runtime allocated during the settle and tilt (the neighbour build's
    scratch arrays, called from the borrowing step) is freed again."""
    r = slide_probe
    assert r["nrt_allocations"] > 0
    assert r["nrt_unfreed"] == 0


@kernel(borrow=True)
def _allocates(n):
    return np.zeros(n)


def test_a_kernel_that_allocates_cannot_borrow():
    with pytest.raises(TypingError):
        _allocates(3)


def test_a_parallel_kernel_keeps_the_runtime_and_only_its_serial_twin_borrows():
    assert integrate.kick.targetoptions.get("_nrt", True) is not False
    assert serial(integrate.kick).targetoptions["_nrt"] is False
    assert neighbours.build_pairs.targetoptions.get("_nrt", True) is not False  # it allocates
