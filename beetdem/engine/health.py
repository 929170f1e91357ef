"""Cheap state checks run between steps (the Simulation raises on what they find).

One jitted pass instead of several numpy reductions: the drop test checks its stop
rule, and so the state, after every one of its ~10,000 single steps.
"""

import math

from beetdem._jit import kernel


@kernel
def first_non_finite_body(pos, vel):
    """Index of the first body whose position or velocity has a NaN or infinite
    component, or −1."""
    for b in range(pos.shape[0]):
        for c in range(3):
            if not (math.isfinite(pos[b, c]) and math.isfinite(vel[b, c])):
                return b
    return -1


@kernel
def first_nonzero(flags):
    """Index of the first non-zero entry of ``flags`` (1-D int64), or −1."""
    for k in range(flags.shape[0]):
        if flags[k] != 0:
            return k
    return -1


@kernel
def first_runaway_body(vel, limit):
    """Index of the first body whose speed exceeds ``limit`` [m/s], or −1."""
    lim2 = limit * limit
    for b in range(vel.shape[0]):
        if vel[b, 0] * vel[b, 0] + vel[b, 1] * vel[b, 1] + vel[b, 2] * vel[b, 2] > lim2:
            return b
    return -1
