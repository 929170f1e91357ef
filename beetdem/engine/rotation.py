"""Quaternion and small-vector helpers for kernels (scalar in, tuple out, no allocation).

Quaternions are (w, x, y, z), unit, rotating body-frame vectors into the world frame.
"""

import math

from beetdem._jit import kernel


@kernel
def quat_rotate(qw, qx, qy, qz, vx, vy, vz):
    """v' = q v q*  (rotation of a body-frame vector into the world frame)."""
    tx = 2.0 * (qy * vz - qz * vy)
    ty = 2.0 * (qz * vx - qx * vz)
    tz = 2.0 * (qx * vy - qy * vx)
    return (vx + qw * tx + (qy * tz - qz * ty),
            vy + qw * ty + (qz * tx - qx * tz),
            vz + qw * tz + (qx * ty - qy * tx))


@kernel
def quat_rotate_inverse(qw, qx, qy, qz, vx, vy, vz):
    """v' = q* v q  (world frame into body frame)."""
    return quat_rotate(qw, -qx, -qy, -qz, vx, vy, vz)


@kernel
def quat_mul(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product a ⊗ b."""
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@kernel
def quat_normalised(qw, qx, qy, qz):
    s = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return qw * s, qx * s, qy * s, qz * s


@kernel
def axis_angle_rotate(ux, uy, uz, angle, vx, vy, vz):
    """Rodrigues: rotate v about the unit axis u by ``angle`` [rad]."""
    c = math.cos(angle)
    s = math.sin(angle)
    d = (ux * vx + uy * vy + uz * vz) * (1.0 - c)
    return (vx * c + (uy * vz - uz * vy) * s + ux * d,
            vy * c + (uz * vx - ux * vz) * s + uy * d,
            vz * c + (ux * vy - uy * vx) * s + uz * d)


@kernel
def cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@kernel
def world_omega(qw, qx, qy, qz, lx, ly, lz, i1, i2, i3):
    """ω = R I⁻¹ Rᵀ L for a body of principal inertia (i1, i2, i3) [rad/s]."""
    bx, by, bz = quat_rotate_inverse(qw, qx, qy, qz, lx, ly, lz)
    return quat_rotate(qw, qx, qy, qz, bx / i1, by / i2, bz / i3)


@kernel
def free_rotation(qw, qx, qy, qz, lx, ly, lz, i1, i2, i3, dt):
    """Advance the orientation of a torque-free rigid body by ``dt``.

    Symmetric splitting of the free-rotor Hamiltonian T = Σ L_k²/(2 I_k) into
    exact rotations about the body axes, order 3-2-1-2-3 with half steps on the
    outer axes (Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107, 5840,
    1997).  Symplectic and time-reversible; |L| is conserved exactly and the
    world-frame angular momentum L (given) is unchanged by construction.
    """
    bx, by, bz = quat_rotate_inverse(qw, qx, qy, qz, lx, ly, lz)
    for stage in range(5):
        if stage == 0 or stage == 4:
            axis = 2
            h = 0.5 * dt
        elif stage == 1 or stage == 3:
            axis = 1
            h = 0.5 * dt
        else:
            axis = 0
            h = dt
        if axis == 0:
            ang = bx / i1 * h
            c = math.cos(ang)
            s = math.sin(ang)
            by, bz = c * by + s * bz, -s * by + c * bz
            hw, hx, hy, hz = math.cos(0.5 * ang), math.sin(0.5 * ang), 0.0, 0.0
        elif axis == 1:
            ang = by / i2 * h
            c = math.cos(ang)
            s = math.sin(ang)
            bz, bx = c * bz + s * bx, -s * bz + c * bx
            hw, hx, hy, hz = math.cos(0.5 * ang), 0.0, math.sin(0.5 * ang), 0.0
        else:
            ang = bz / i3 * h
            c = math.cos(ang)
            s = math.sin(ang)
            bx, by = c * bx + s * by, -s * bx + c * by
            hw, hx, hy, hz = math.cos(0.5 * ang), 0.0, 0.0, math.sin(0.5 * ang)
        qw, qx, qy, qz = quat_mul(qw, qx, qy, qz, hw, hx, hy, hz)
    return quat_normalised(qw, qx, qy, qz)
