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

Scene set-up only (a few numbers per body or wall), not for kernels: ``fma`` is exact
rational arithmetic where ``math.fma`` (Python ≥ 3.13) is missing.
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


fma = getattr(math, "fma", _fma_exact)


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
