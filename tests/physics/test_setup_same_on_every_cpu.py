"""A scene's set-up gives the same numbers whatever BLAS kernel OpenBLAS picks for the CPU
(beetdem/engine/fdot.py; NOTES.md, "Results that depended on the CPU"): a quaternion
normalised with ``numpy.linalg.norm`` differed in its last bit between an AVX-512 and an
AVX2 machine, and a pile built from it ended elsewhere."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beetdem.engine import fdot

pytestmark = pytest.mark.physics

ROOT = Path(__file__).resolve().parents[2]

SCENE = """
import hashlib, numpy as np
from beetdem.engine.scene import Scene
from beetdem.engine.simulation import Simulation
from beetdem.engine.walls import PlaneWall, rectangle
from beetdem.experiments.common import perturbed_orientation, rotate
from beetdem.geometry import representative_beet_template
t = representative_beet_template()
rng = np.random.default_rng(3)
sc = Scene()
sc.add_wall(PlaneWall(point=(0, 0, 0), normal=(0.3, -0.2, 1.7)))
sc.add_wall(rectangle((0, 0, 0.5), (0.1, 0.7, 0.9), (1.0, 0.2, 0.0), 0.6, 0.4))
for k in range(40):
    q = perturbed_orientation(rng.standard_normal(4) * 3.0, k, 0.7)
    sc.add_body(t, (0.3 * k, 0.1, 0.5), rng.standard_normal(4))
    sc.add_body(t, (0.3 * k, 0.9, 0.5), q)
    sc.add_body(t, (0.3 * k, 1.7, 0.5), q, (0.0, 0.0, 0.0), tuple(rng.standard_normal(3)))
sim = Simulation(sc)
h = hashlib.sha256()
for a in (sim.quat, rotate(sim.quat[3], t.offsets), sim.angmom):
    h.update(np.ascontiguousarray(a).tobytes())
for a in sim._tuples()[3]:
    if isinstance(a, np.ndarray):
        h.update(np.ascontiguousarray(a).tobytes())
print(h.hexdigest())
"""


def _digest(coretype: str | None) -> str:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    env.pop("OPENBLAS_CORETYPE", None)
    if coretype:
        env["OPENBLAS_CORETYPE"] = coretype
    out = subprocess.run([sys.executable, "-c", SCENE], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def _openblas_x86() -> bool:
    import platform

    cfg = str(np.show_config(mode="dicts")).lower()
    return platform.machine() in ("x86_64", "AMD64") and "openblas" in cfg


@pytest.mark.skipif(not _openblas_x86(), reason="needs numpy on OpenBLAS on x86-64 (OPENBLAS_CORETYPE)")
def test_scene_setup_is_the_same_with_the_sse2_and_the_cpus_own_blas_kernel():
    """Core2 (SSE2, two lanes) is a kernel every x86-64 CPU can run, and its ddot rounds
    differently from the AVX2 and AVX-512 kernels; the set-up must not see the difference."""
    assert _digest("Core2") == _digest(None)


def test_initial_angular_momentum_is_r_i_rt_omega():
    """fdot.angular_momentum is L = R I Rᵀ ω (to rounding) whatever order it rounds in."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = rng.standard_normal(4)
        q /= np.linalg.norm(q)
        w, x, y, z = q
        rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        inertia, omega = rng.uniform(0.1, 2.0, 3), rng.standard_normal(3)
        expected = rot @ np.diag(inertia) @ rot.T @ omega
        assert np.allclose(fdot.angular_momentum(rot, inertia, omega), expected, rtol=1e-13, atol=1e-15)


def test_numpy_norm_depends_on_the_order_of_rounding_that_fdot_fixes():
    """The motive, shown without BLAS: the same four squares summed with and without fused
    multiply–adds differ in the last bit for some unit quaternions; fdot gives one answer."""
    rng = np.random.default_rng(0)
    differ = 0
    for q in rng.standard_normal((200, 4)):
        a, b, c, d = q
        plain = ((a * a + b * b) + c * c) + d * d
        fused = float(Fraction(d) * Fraction(d) + Fraction(float(Fraction(c) * Fraction(c) + Fraction(
            float(Fraction(b) * Fraction(b) + Fraction(a * a))))))
        differ += plain != fused
        assert fdot.dot(q, q) == fused
    assert differ > 0


@pytest.mark.parametrize("a, b, c", [(0.1, 10.0, -1.0), (1.0 + 2.0 ** -52, 1.0 - 2.0 ** -53, -1.0),
                                     (3.0, 7.0, 0.5), (-2.5, 4.0, 10.0), (1e-300, 1e-10, 0.0),
                                     # exactly half-way between two doubles: ties to even, down and up
                                     (1.0 + 2.0 ** -52, 1.0 + 2.0 ** -52, 2.0 ** -53 - 2.0 ** -104),
                                     (1.0 + 2.0 ** -52, 1.0 + 2.0 ** -52, 2.0 ** -53 + 2.0 ** -52 - 2.0 ** -104),
                                     (2.0 ** -537, 2.0 ** -537, 0.0), (1e200, 1e-200, -1.0)])
def test_fma_rounds_the_exact_product_plus_addend_once(a, b, c):
    exact = Fraction(a) * Fraction(b) + Fraction(c)
    assert fdot.fma(a, b, c) == float(exact)


_doubles = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=2000, deadline=None)
@given(_doubles, _doubles, _doubles)
def test_fast_fma_is_the_exact_rational_fma_bit_for_bit(a, b, c):
    """Dekker's exact product summed by fsum (the fast path used below Python 3.13) against
    exact rational arithmetic, the sign of a zero included."""
    fast, exact = fdot._fma_split(a, b, c), fdot._fma_exact(a, b, c)
    assert fast == exact and math.copysign(1.0, fast) == math.copysign(1.0, exact), (a, b, c)


@settings(max_examples=2000, deadline=None)
@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.integers(-4, 4))
def test_fast_fma_is_exact_where_the_addend_cancels_the_product(a, b, k):
    """c within a few units in the last place of −a·b: the residual is all that is left."""
    c = -(a * b) * (1.0 + k * 2.0 ** -52)
    fast, exact = fdot._fma_split(a, b, c), fdot._fma_exact(a, b, c)
    assert fast == exact and math.copysign(1.0, fast) == math.copysign(1.0, exact), (a, b, c)


def test_fma_of_the_0_1_times_10_residual_is_not_lost():
    assert 0.1 * 10.0 - 1.0 == 0.0
    assert fdot.fma(0.1, 10.0, -1.0) == 2.0 ** -54


def test_fma_overflow_and_non_finite_follow_ieee():
    assert fdot.fma(1e308, 10.0, -1e308) == np.inf and fdot.fma(-1e308, 10.0, 1e308) == -np.inf
    assert np.isnan(fdot.fma(np.nan, 1.0, 0.0)) and fdot.fma(np.inf, 1.0, 0.0) == np.inf


def test_resting_orientation_is_computed_once_and_handed_out_as_a_copy():
    from beetdem.experiments import common
    from beetdem.geometry import representative_beet_template

    t = representative_beet_template()
    common._RESTING.clear()
    first = common.resting_orientation(t, axis=(0.0, 1.0, 0.0))
    first[:] = np.nan   # the caller's array is its own
    again = common.resting_orientation(t, axis=(0.0, 1.0, 0.0))
    common._RESTING.clear()
    assert len(common._RESTING) == 0
    assert np.array_equal(again, common.resting_orientation(t, axis=(0.0, 1.0, 0.0)))
    assert np.isfinite(again).all() and fdot.norm(again) == pytest.approx(1.0, abs=1e-15)


def test_dot_of_vectors_of_different_lengths_is_refused():
    with pytest.raises(ValueError, match="lengths 3 and 2"):
        fdot.dot([1.0, 2.0, 3.0], [1.0, 2.0])


def test_norm_is_the_euclidean_norm():
    assert fdot.norm([3.0, 4.0]) == 5.0 and fdot.norm([1.0, 2.0, 2.0]) == 3.0
