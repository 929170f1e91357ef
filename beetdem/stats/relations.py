"""The paper's closed-form bench relations (Eqs. 1, 2, 4 and 5).

Inputs in the units the paper prints (mm, degrees, %) are accepted where the
relation is scale-free (ratios of lengths); angles are in degrees at this edge
and converted to radians inside.
"""

from __future__ import annotations


import numpy as np

__all__ = ["restitution_from_heights", "static_friction_from_angle",
           "rolling_friction_from_distances", "relative_error_pct"]


def _positive(name, value):
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return arr


def restitution_from_heights(drop_height, rebound_height):
    """Eq. 1: e = v1/v0 = √(H1/H0) (any common length unit)."""
    h0 = _positive("drop height H0", drop_height)
    h1 = np.asarray(rebound_height, dtype=float)
    if not np.all(np.isfinite(h1)) or np.any(h1 < 0):
        raise ValueError(f"rebound height H1 must be finite and >= 0, got {rebound_height!r}")
    return np.sqrt(h1 / h0)[()]


def static_friction_from_angle(angle_deg):
    """Eq. 2: μs = tan α, α the critical sliding angle in degrees (0 <= α < 90)."""
    a = np.asarray(angle_deg, dtype=float)
    if not np.all(np.isfinite(a)) or np.any((a < 0) | (a >= 90)):
        raise ValueError(f"sliding angle must lie in [0, 90) degrees, got {angle_deg!r}")
    return np.tan(np.radians(a))[()]


def rolling_friction_from_distances(incline_distance, incline_angle_deg, horizontal_distance):
    """Eq. 4: μr = S sin β / (S cos β + L) (S, L in a common length unit, β in degrees).

    From the energy balance m g S sin β = μr m g (S cos β + L) (Eq. 3).
    """
    s = _positive("incline distance S", incline_distance)
    beta = np.asarray(incline_angle_deg, dtype=float)
    if not np.all(np.isfinite(beta)) or np.any((beta <= 0) | (beta >= 90)):
        raise ValueError(f"incline angle must lie in (0, 90) degrees, got {incline_angle_deg!r}")
    big_l = np.asarray(horizontal_distance, dtype=float)
    if not np.all(np.isfinite(big_l)) or np.any(big_l < 0):
        raise ValueError(f"horizontal distance L must be finite and >= 0, got {horizontal_distance!r}")
    b = np.radians(beta)
    return (s * np.sin(b) / (s * np.cos(b) + big_l))[()]


def relative_error_pct(simulated, measured):
    """Eq. 5: δ = |θ' − θ| / θ × 100 [%] (θ' simulated, θ measured, θ != 0)."""
    meas = np.asarray(measured, dtype=float)
    sim = np.asarray(simulated, dtype=float)
    if not np.all(np.isfinite(meas)) or np.any(meas == 0):
        raise ValueError(f"measured value must be finite and non-zero, got {measured!r}")
    if not np.all(np.isfinite(sim)):
        raise ValueError(f"simulated value must be finite, got {simulated!r}")
    return (np.abs(sim - meas) / np.abs(meas) * 100.0)[()]
