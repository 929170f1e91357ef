"""Dot products and norms of short vectors with the same rounding on every CPU.

``numpy.dot`` and ``numpy.linalg.norm`` of a 1-D float64 vector call OpenBLAS's ``ddot``,
whose kernel OpenBLAS picks at run time by CPU.  For fewer than 16 elements every kernel
runs the same C loop ``dot += x[i] * y[i]``, but compiled for AVX-512 (SkylakeX) it is a
fused multiply–add per element and compiled for Haswell or Zen it is a multiply and an add:
the last bit differs, a body's quaternion normalised with it differs, and a pile — a
chaotic system — ends elsewhere (NOTES.md, "Results that depended on the CPU").  These
functions compute that loop as the SkylakeX kernel does, a chain of correctly rounded
fused multiply–adds from 0, on any CPU: on the AVX-512 machines where beetdem's
committed runs were made they return what ``numpy`` returned there, bit for bit.

Scene set-up only (a few numbers per body or wall), not for kernels.  Where ``math.fma``
(Python ≥ 3.13) is missing, ``fma`` splits a·b exactly into two doubles (Dekker's product) and
rounds their sum with the addend once (``math.fsum``, correctly rounded).  Exact rational
arithmetic (:func:`_fma_exact`, about 8× slower) remains for operands of very large or very
small (non-zero) magnitude, where that split is not exact, and is the reference the tests hold
the fast path to.
"""

from __future__ import annotations

import math
from fractions import Fraction


def _fma_exact(a: float, b: float, c: float) -> float:
    """a·b + c rounded once (IEEE 754 fusedMultiplyAdd, round to nearest)."""
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return a * b + c
    exact = Fraction(a) * Fraction(b) + Fraction(c)
    if exact == 0:  # the sign of an exact zero, as IEEE 754 gives it for round to nearest
        return a * b + c
    try:
        return float(exact)  # int / int in CPython is correctly rounded
    except OverflowError:
        return math.inf if exact > 0 else -math.inf


_SPLITTER = 134217729.0   # 2**27 + 1: Veltkamp's split of a double into two halves of ≤ 26 bits
_SPLIT_MIN, _SPLIT_MAX = 2.0 ** -450, 2.0 ** 450


def _two_product(a: float, b: float) -> tuple[float, float]:
    """(p, e) with p = fl(a·b) and p + e = a·b exactly (Dekker 1971, "A floating-point technique
    for extending the available precision", with Veltkamp's split), for |a| and |b| in
    [2⁻⁴⁵⁰, 2⁴⁵⁰]: no partial product or error term then overflows or falls below the normal
    range, so every operation of the algorithm is exact."""
    p = a * b
    t = _SPLITTER * a
    a_hi = t - (t - a)
    a_lo = a - a_hi
    t = _SPLITTER * b
    b_hi = t - (t - b)
    b_lo = b - b_hi
    return p, ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


def _fma_split(a: float, b: float, c: float) -> float:
    """a·b + c rounded once, as :func:`_fma_exact`: a·b = p + e exactly, then the correctly
    rounded sum fsum(p, e, c).  A product with a zero factor is a signed zero, whose sum with c
    the float addition gives exactly; an exact zero result takes its IEEE sign the same way;
    operands outside the split's exact range, and a sum that overflows, go to :func:`_fma_exact`."""
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return a * b + c
    if a == 0.0 or b == 0.0:
        return a * b + c
    if not (_SPLIT_MIN <= abs(a) <= _SPLIT_MAX and _SPLIT_MIN <= abs(b) <= _SPLIT_MAX):
        return _fma_exact(a, b, c)
    p, e = _two_product(a, b)
    try:
        s = math.fsum((p, e, c))
    except OverflowError:
        return _fma_exact(a, b, c)
    return s if s != 0.0 else a * b + c


fma = getattr(math, "fma", _fma_split)


def dot(x, y) -> float:
    """Σ xᵢ·yᵢ as the sequential chain s ← fma(xᵢ, yᵢ, s) from s = 0."""
    if len(x) != len(y):
        raise ValueError(f"dot of vectors of lengths {len(x)} and {len(y)}")
    s = 0.0
    for a, b in zip(x, y):
        s = fma(float(a), float(b), s)
    return s


def norm(x) -> float:
    """Euclidean norm √(x·x) with :func:`dot`."""
    return math.sqrt(dot(x, x))


def angular_momentum(rot, inertia, omega) -> list[float]:
    """L = R · (I ⊙ (Rᵀ · ω)) for a 3×3 rotation R (body → world), principal inertia I and
    world angular velocity ω, in one fixed order of fused multiply–adds, the same on every CPU,
    chosen to reproduce what ``rot @ (inertia * (rot.T @ omega))`` gave on the AVX-512 machines
    that made beetdem's committed runs.

    numpy hands both products to OpenBLAS's ``dgemv``, whose kernel depends on the CPU.  The
    order here was found by trial on the AMD machine: of 64 orders of the two products (fused
    or not, ascending, descending or mixed), three reproduce the committed calibrated μs (the
    tilting-plate test is the one experiment that starts a body spinning), and this one is
    chosen as the way a fused C loop would round them — Rᵀ·ω as the chain s ← fma(R_ci, ω_c, s)
    over c = 0, 1, 2 (:func:`dot` of column i), R·w as fma(a2, x2, fma(a0, x0, a1·x1)).  Not
    checked on an AVX-512 machine; the plain unfused order gives what ``OPENBLAS_CORETYPE=Core2``
    gives (NOTES.md, "Session 20, found")."""
    body = [dot([rot[0][i], rot[1][i], rot[2][i]], omega) * float(inertia[i]) for i in range(3)]
    return [fma(float(rot[r][2]), body[2], fma(float(rot[r][0]), body[0], float(rot[r][1]) * body[1]))
            for r in range(3)]
