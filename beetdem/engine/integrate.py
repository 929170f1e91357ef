"""Time integration of rigid bodies: velocity Verlet for translation, a symplectic
splitting for rotation (:func:`beetdem.engine.rotation.free_rotation`), and the
per-body reduction of contact forces in a fixed order.  Isotropic bodies
(I1 = I2 = I3: every single sphere) take the exact spherical-top rotation and the
rolling impulse with ω ∥ L instead (same equations, no body-frame machinery).

Velocity-dependent forces (dashpots) are evaluated with the predicted
end-of-step velocities v(t+dt) ≈ v(t+dt/2) + dt/2·a(t) and spring increments
with the mid-step velocities, which keeps the scheme second order for the
damped Hertz–Mindlin law.
"""

import math

import numpy as np

from beetdem._jit import kernel, prange
from beetdem.engine.rotation import (cross, free_rotation, quat_mul, quat_normalised, quat_rotate,
                                     world_omega)


@kernel(borrow=True)
def _rolling_impulse(m_r, h, q0, q1, q2, q3, lx, ly, lz, i1, i2, i3):
    """EDEM type-A rolling impulse −min(M_r h, J_stop) ω̂ on one body (scalars).

    M_r = Σ μr |Fn| R_i over the body's contacts; ω̂ its angular velocity
    direction.  J_stop is the impulse that brings the angular velocity along ω̂
    to zero, so the constant torque can never reverse a spin within a step.
    Returns (applied, lx, ly, lz, dx, dy, dz): whether an impulse was applied (else
    nothing changes), the new angular momentum and ω̂.
    """
    if m_r <= 0.0:
        return False, lx, ly, lz, 0.0, 0.0, 0.0
    wx, wy, wz = world_omega(q0, q1, q2, q3, lx, ly, lz, i1, i2, i3)
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if w <= 0.0:
        return False, lx, ly, lz, 0.0, 0.0, 0.0
    dx, dy, dz = wx / w, wy / w, wz / w
    ix, iy, iz = world_omega(q0, q1, q2, q3, dx, dy, dz, i1, i2, i3)
    s = dx * ix + dy * iy + dz * iz  # ω̂ᵀ I⁻¹ ω̂
    j = min(m_r * h, w / s)
    return True, lx - j * dx, ly - j * dy, lz - j * dz, dx, dy, dz


@kernel(borrow=True)
def _rolling_impulse_isotropic(m_r, h, lx, ly, lz):
    """:func:`_rolling_impulse` for an isotropic body: ω ∥ L, ω̂ᵀI⁻¹ω̂ = 1/I, so the
    impulse that stops the spin is |L| itself: ΔL = −min(M_r h, |L|) L̂."""
    if m_r <= 0.0:
        return False, lx, ly, lz, 0.0, 0.0, 0.0
    ll = math.sqrt(lx * lx + ly * ly + lz * lz)
    if ll <= 0.0:
        return False, lx, ly, lz, 0.0, 0.0, 0.0
    dx, dy, dz = lx / ll, ly / ll, lz / ll
    j = min(m_r * h, ll)
    return True, lx - j * dx, ly - j * dy, lz - j * dz, dx, dy, dz


@kernel(inline=True)
def _rolling_impulse_body(iso, m_r, h, q0, q1, q2, q3, lx, ly, lz, i1, i2, i3):
    """The rolling impulse of one body: the isotropic form when ``iso`` (I1 = I2 = I3),
    else the general one (both return (applied, lx, ly, lz, dx, dy, dz))."""
    if iso:
        return _rolling_impulse_isotropic(m_r, h, lx, ly, lz)
    return _rolling_impulse(m_r, h, q0, q1, q2, q3, lx, ly, lz, i1, i2, i3)


@kernel
def _rolling_kick(b, h, quat, angmom, inertia, omega_dir, roll):
    """EDEM type-A rolling impulse on body b (general inertia), see :func:`_rolling_impulse`."""
    ok, lx, ly, lz, dx, dy, dz = _rolling_impulse(
        roll[b], h, quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3], angmom[b, 0],
        angmom[b, 1], angmom[b, 2], inertia[b, 0], inertia[b, 1], inertia[b, 2])
    if ok:
        omega_dir[b, 0], omega_dir[b, 1], omega_dir[b, 2] = dx, dy, dz
        angmom[b, 0], angmom[b, 1], angmom[b, 2] = lx, ly, lz


@kernel
def _spherical_top_rotation(qw, qx, qy, qz, wx, wy, wz, dt):
    """Exact orientation update of an isotropic body (a spherical top) over dt: with
    I1 = I2 = I3 a torque-free body spins at the constant world ω = L/I, so
    q ← (cos ½|ω|dt, sin ½|ω|dt ω̂) ⊗ q (then normalised)."""
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if w <= 0.0:
        return qw, qx, qy, qz
    half = 0.5 * w * dt
    s = math.sin(half) / w
    hw, hx, hy, hz = math.cos(half), s * wx, s * wy, s * wz
    qw, qx, qy, qz = quat_mul(hw, hx, hy, hz, qw, qx, qy, qz)
    return quat_normalised(qw, qx, qy, qz)


@kernel(inline=True)
def _half_kick(b, h, vel, angmom, force, torque, roll, mass, inertia, quat, omega_dir):
    """Half kick of body b over h = dt/2: v += h·F/m, L += h·τ, then the type-A rolling
    impulse (:func:`_rolling_impulse_body`).  Returns (1/m, I1, I2, I3, isotropic)."""
    im = 1.0 / mass[b]
    i1, i2, i3 = inertia[b, 0], inertia[b, 1], inertia[b, 2]
    for c in range(3):
        vel[b, c] += h * force[b, c] * im
        angmom[b, c] += h * torque[b, c]
    iso = i1 == i2 and i2 == i3   # isotropic (every single sphere): ω = L/I in any frame
    ok, lx, ly, lz, dx, dy, dz = _rolling_impulse_body(
        iso, roll[b], h, quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3], angmom[b, 0],
        angmom[b, 1], angmom[b, 2], i1, i2, i3)
    if ok:
        omega_dir[b, 0], omega_dir[b, 1], omega_dir[b, 2] = dx, dy, dz
        angmom[b, 0], angmom[b, 1], angmom[b, 2] = lx, ly, lz
    return im, i1, i2, i3, iso


@kernel(parallel=True, borrow=True)
def kick_drift(dt, pos, quat, vel, angmom, force, torque, roll, mass, inertia, vel_pred,
               w_half, w_pred, omega_dir):
    """First half kick, drift, and the mid-step / predicted velocities."""
    h = 0.5 * dt
    for b in prange(pos.shape[0]):
        im, i1, i2, i3, iso = _half_kick(b, h, vel, angmom, force, torque, roll, mass, inertia,
                                         quat, omega_dir)
        for c in range(3):
            pos[b, c] += dt * vel[b, c]
            vel_pred[b, c] = vel[b, c] + h * force[b, c] * im
        if iso:
            ii = 1.0 / i1
            wx, wy, wz = angmom[b, 0] * ii, angmom[b, 1] * ii, angmom[b, 2] * ii
            q0, q1, q2, q3 = _spherical_top_rotation(quat[b, 0], quat[b, 1], quat[b, 2],
                                                     quat[b, 3], wx, wy, wz, dt)
            quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3] = q0, q1, q2, q3
            w_half[b, 0], w_half[b, 1], w_half[b, 2] = wx, wy, wz
            w_pred[b, 0] = (angmom[b, 0] + h * torque[b, 0]) * ii
            w_pred[b, 1] = (angmom[b, 1] + h * torque[b, 1]) * ii
            w_pred[b, 2] = (angmom[b, 2] + h * torque[b, 2]) * ii
            continue
        q0, q1, q2, q3 = free_rotation(quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3],
                                       angmom[b, 0], angmom[b, 1], angmom[b, 2], i1, i2, i3, dt)
        quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3] = q0, q1, q2, q3
        wx, wy, wz = world_omega(q0, q1, q2, q3, angmom[b, 0], angmom[b, 1], angmom[b, 2], i1, i2, i3)
        w_half[b, 0], w_half[b, 1], w_half[b, 2] = wx, wy, wz
        wx, wy, wz = world_omega(q0, q1, q2, q3, angmom[b, 0] + h * torque[b, 0],
                                 angmom[b, 1] + h * torque[b, 1], angmom[b, 2] + h * torque[b, 2],
                                 i1, i2, i3)
        w_pred[b, 0], w_pred[b, 1], w_pred[b, 2] = wx, wy, wz


@kernel(parallel=True, borrow=True)
def element_positions(pos, quat, elem_body, elem_offset, elem_pos, elem_pos_build, half_skin):
    """World positions of the element spheres; returns how many moved more than
    half the skin since the last neighbour-list build."""
    n_far = 0
    lim = half_skin * half_skin
    for e in prange(elem_body.shape[0]):
        b = elem_body[e]
        x, y, z = quat_rotate(quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3],
                              elem_offset[e, 0], elem_offset[e, 1], elem_offset[e, 2])
        elem_pos[e, 0] = pos[b, 0] + x
        elem_pos[e, 1] = pos[b, 1] + y
        elem_pos[e, 2] = pos[b, 2] + z
        dx = elem_pos[e, 0] - elem_pos_build[e, 0]
        dy = elem_pos[e, 1] - elem_pos_build[e, 1]
        dz = elem_pos[e, 2] - elem_pos_build[e, 2]
        if dx * dx + dy * dy + dz * dz > lim:
            n_far += 1
    return n_far


@kernel(parallel=True, borrow=True)
def reduce_forces(body_elem_start, pos, mass, gravity, row_start, col_start, col_pair,
                  pair_force, pair_torque, pair_cp, pair_roll, slot_n, slot_force, slot_torque,
                  slot_cp, slot_roll, force, torque, roll, contact_torques=True):
    """Sum contact forces and torques (about the centre of mass) onto each body,
    in a fixed order: element by element, its pair rows, its pair columns, its wall slots.

    ``contact_torques``: add the contacts' own torques (pair_torque, slot_torque);
    False is allowed only when every one of them is +0.0 (no epsd interaction in the
    scene: only epsd writes a nonzero torque), which skips reading them.  Skipping
    an addition of ±0.0 changes no sum here: a sum started at +0.0 never becomes
    −0.0 under round-to-nearest, and s + (±0.0) = s for every other s.

    Each contact adds F and (x_c − x_b) × F, then its own torque M (epsd rolling), to
    the running sums, kept in local variables (registers); force[b] is their force
    sum plus m_b g, torque[b] their torque sum.  Loop bounds and
    pair indices are unsigned (``np.uint64``) so that Numba omits the negative-index
    wrap-around from every access (same indices, same additions).
    """
    for b in prange(pos.shape[0]):
        px, py, pz = pos[b, 0], pos[b, 1], pos[b, 2]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        a4 = 0.0
        a5 = 0.0
        r = 0.0
        for e in range(np.uint64(body_elem_start[b]), np.uint64(body_elem_start[b + 1])):
            for p in range(np.uint64(row_start[e]), np.uint64(row_start[e + 1])):
                fx, fy, fz = pair_force[p, 0], pair_force[p, 1], pair_force[p, 2]
                tx, ty, tz = cross(pair_cp[p, 0] - px, pair_cp[p, 1] - py, pair_cp[p, 2] - pz,
                                   fx, fy, fz)
                a0 += fx
                a1 += fy
                a2 += fz
                a3 += tx
                a4 += ty
                a5 += tz
                if contact_torques:
                    a3 += pair_torque[p, 0]
                    a4 += pair_torque[p, 1]
                    a5 += pair_torque[p, 2]
                r += pair_roll[p, 0]
            for k in range(np.uint64(col_start[e]), np.uint64(col_start[e + 1])):
                p = np.uint64(col_pair[k])
                fx, fy, fz = -pair_force[p, 0], -pair_force[p, 1], -pair_force[p, 2]
                tx, ty, tz = cross(pair_cp[p, 0] - px, pair_cp[p, 1] - py, pair_cp[p, 2] - pz,
                                   fx, fy, fz)
                a0 += fx
                a1 += fy
                a2 += fz
                a3 += tx
                a4 += ty
                a5 += tz
                if contact_torques:
                    a3 -= pair_torque[p, 0]
                    a4 -= pair_torque[p, 1]
                    a5 -= pair_torque[p, 2]
                r += pair_roll[p, 1]
            for s in range(np.uint64(slot_n[e])):
                fx, fy, fz = slot_force[e, s, 0], slot_force[e, s, 1], slot_force[e, s, 2]
                tx, ty, tz = cross(slot_cp[e, s, 0] - px, slot_cp[e, s, 1] - py,
                                   slot_cp[e, s, 2] - pz, fx, fy, fz)
                a0 += fx
                a1 += fy
                a2 += fz
                a3 += tx
                a4 += ty
                a5 += tz
                if contact_torques:
                    a3 += slot_torque[e, s, 0]
                    a4 += slot_torque[e, s, 1]
                    a5 += slot_torque[e, s, 2]
                r += slot_roll[e, s]
        force[b, 0] = a0 + mass[b] * gravity[0]
        force[b, 1] = a1 + mass[b] * gravity[1]
        force[b, 2] = a2 + mass[b] * gravity[2]
        torque[b, 0], torque[b, 1], torque[b, 2] = a3, a4, a5
        roll[b] = r


@kernel(parallel=True, borrow=True)
def kick(dt, vel, angmom, quat, force, torque, roll, mass, inertia, omega, omega_dir):
    """Second half kick; refreshes the angular velocity ω = R I⁻¹ Rᵀ L."""
    h = 0.5 * dt
    for b in prange(vel.shape[0]):
        _, i1, i2, i3, iso = _half_kick(b, h, vel, angmom, force, torque, roll, mass, inertia,
                                        quat, omega_dir)
        if iso:
            ii = 1.0 / inertia[b, 0]
            omega[b, 0], omega[b, 1], omega[b, 2] = angmom[b, 0] * ii, angmom[b, 1] * ii, angmom[b, 2] * ii
            continue
        wx, wy, wz = world_omega(quat[b, 0], quat[b, 1], quat[b, 2], quat[b, 3], angmom[b, 0],
                                 angmom[b, 1], angmom[b, 2], inertia[b, 0], inertia[b, 1], inertia[b, 2])
        omega[b, 0], omega[b, 1], omega[b, 2] = wx, wy, wz
