"""A per-step record of one body, written inside the jitted step loop.

A one-body experiment that watches every step (the drop test's impact and rebound
flight) would otherwise return to Python after each step — about 15 µs of dispatch
and Python per step against 2.4 µs of simulation.  ``Simulation.trace(n, body)``
advances ``n`` steps and returns one row per step, the state at the end of the step
(SI units), columns :data:`TRACE_COLUMNS`:

time                t [s]
x, y, z             centre of mass [m]
vx, vy, vz          velocity of the centre of mass [m/s]
lowest_z            minᵢ (zᵢ − rᵢ) over the body's element spheres: height of its lowest
                    surface point above the plane z = 0 [m]
wall_contacts       number of element–wall contacts of the body
max_wall_overlap    largest element–wall overlap of the body (0 without contact) [m]
wall_fx, _fy, _fz   total wall contact force on the body [N], summed element by
                    element, slot by slot
"""

from beetdem._jit import kernel

TRACE_COLUMNS = ("time", "x", "y", "z", "vx", "vy", "vz", "lowest_z", "wall_contacts",
                 "max_wall_overlap", "wall_fx", "wall_fy", "wall_fz")
N_TRACE = len(TRACE_COLUMNS)


@kernel(borrow=True)
def record_body(trace, row, t, b, pos, vel, body_elem_start, elem_pos, elem_radius, slot_n,
                slot_delta, slot_force):
    """Write body ``b``'s probe at time ``t`` into ``trace[row]``."""
    out = trace[row]
    out[0] = t
    for c in range(3):
        out[1 + c] = pos[b, c]
        out[4 + c] = vel[b, c]
    lowest = elem_pos[body_elem_start[b], 2] - elem_radius[body_elem_start[b]]
    n_contacts = 0
    overlap = 0.0
    fx = fy = fz = 0.0
    for e in range(body_elem_start[b], body_elem_start[b + 1]):
        lowest = min(lowest, elem_pos[e, 2] - elem_radius[e])
        for s in range(slot_n[e]):
            n_contacts += 1
            overlap = max(overlap, slot_delta[e, s])
            fx += slot_force[e, s, 0]
            fy += slot_force[e, s, 1]
            fz += slot_force[e, s, 2]
    out[7] = lowest
    out[8] = n_contacts
    out[9] = overlap
    out[10], out[11], out[12] = fx, fy, fz
