"""Rotation helpers shared by the simulator and the flight stack (numba-compiled, scalar code).

Conventions
-----------
* Euler angles are ZYX (yaw psi, pitch theta, roll phi) stored as ``(roll, pitch, yaw)`` in rad,
  with ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` mapping body to world.
* Quaternions are ``(w, x, y, z)``, unit norm, body to world.
* Body rates ``omega`` are in the body frame, rad/s.
"""

import math

import numpy as np

from tetherlift.jit import kernel


@kernel
def thrust_direction_from_euler(roll, pitch, yaw):
    """World-frame body z axis ``R e3`` for ZYX Euler angles (rad). Returns a 3-tuple."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp)


@kernel
def thrust_direction_from_quat(w, x, y, z):
    """World-frame body z axis ``R e3`` of a unit quaternion (w, x, y, z). Returns a 3-tuple."""
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))


@kernel
def rotation_from_euler(roll, pitch, yaw, out):
    """Write ``Rz(yaw) Ry(pitch) Rx(roll)`` (body to world) into the 3x3 array ``out``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    out[0, 0] = cy * cp
    out[0, 1] = cy * sp * sr - sy * cr
    out[0, 2] = cy * sp * cr + sy * sr
    out[1, 0] = sy * cp
    out[1, 1] = sy * sp * sr + cy * cr
    out[1, 2] = sy * sp * cr - cy * sr
    out[2, 0] = -sp
    out[2, 1] = cp * sr
    out[2, 2] = cp * cr


@kernel
def rotation_from_quat(w, x, y, z, out):
    """Write the rotation matrix (body to world) of a unit quaternion into ``out`` (3x3)."""
    out[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[0, 1] = 2.0 * (x * y - w * z)
    out[0, 2] = 2.0 * (x * z + w * y)
    out[1, 0] = 2.0 * (x * y + w * z)
    out[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[1, 2] = 2.0 * (y * z - w * x)
    out[2, 0] = 2.0 * (x * z - w * y)
    out[2, 1] = 2.0 * (y * z + w * x)
    out[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@kernel
def euler_from_rotation(R):
    """ZYX Euler angles ``(roll, pitch, yaw)`` in rad of a rotation matrix (body to world)."""
    s = -R[2, 0]
    s = min(1.0, max(-1.0, s))
    pitch = math.asin(s)
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


@kernel
def quat_from_euler(roll, pitch, yaw):
    """Unit quaternion (w, x, y, z) of ZYX Euler angles (rad)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


@kernel
def body_rates_from_euler_rates(roll, pitch, droll, dpitch, dyaw):
    """Body rates (rad/s) from ZYX Euler angle rates: ``omega = W(roll, pitch) d(euler)/dt``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    return (
        droll - dyaw * sp,
        dpitch * cr + dyaw * sr * cp,
        -dpitch * sr + dyaw * cr * cp,
    )


@kernel
def euler_rates_from_body_rates(roll, pitch, wx, wy, wz):
    """ZYX Euler angle rates (rad/s) from body rates; singular at pitch = +-pi/2."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, tp = math.cos(pitch), math.tan(pitch)
    a = wy * sr + wz * cr
    return (wx + a * tp, wy * cr - wz * sr, a / cp)


def rotation_matrices_from_euler(euler: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) for an (n, 3) array of ZYX Euler angles; plain-Python helper."""
    euler = np.asarray(euler, dtype=float).reshape(-1, 3)
    out = np.empty((euler.shape[0], 3, 3))
    for i in range(euler.shape[0]):
        rotation_from_euler(euler[i, 0], euler[i, 1], euler[i, 2], out[i])
    return out


@kernel
def euler_from_quat(w, x, y, z):
    """ZYX Euler angles ``(roll, pitch, yaw)`` in rad of a unit quaternion (body to world)."""
    s = min(1.0, max(-1.0, 2.0 * (w * y - x * z)))
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, math.asin(s), yaw


@kernel
def euler_and_rates_from_quat(w, x, y, z, wx, wy, wz):
    """:func:`euler_from_quat` and :func:`euler_rates_from_body_rates` of the body rates
    ``(wx, wy, wz)`` (rad/s) in one: ``(roll, pitch, yaw, droll, dpitch, dyaw)``. The roll's
    and the pitch's sines and cosines come from the quaternion, not from its angles (a state
    estimator writes both every step for every UAV)."""
    s = min(1.0, max(-1.0, 2.0 * (w * y - x * z)))
    roll_sin, roll_cos = 2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)
    roll = math.atan2(roll_sin, roll_cos)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    norm = math.sqrt(roll_sin * roll_sin + roll_cos * roll_cos)
    sr, cr = (roll_sin / norm, roll_cos / norm) if norm > 0.0 else (0.0, 1.0)
    cp = math.sqrt(1.0 - s * s)  # pitch within +-pi/2: its cosine is >= 0
    a = wy * sr + wz * cr
    return roll, math.asin(s), yaw, wx + a * s / cp, wy * cr - wz * sr, a / cp


@kernel
def quat_multiply(aw, ax, ay, az, bw, bx, by, bz):
    """The Hamilton product ``a b`` of two quaternions (w, x, y, z)."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@kernel
def rotate_quat(q, i, wx, wy, wz):
    """Turn row ``i`` of the (n, 4) quaternions ``q`` by the body-frame rotation vector
    ``(wx, wy, wz)`` (rad): ``q <- q exp(w / 2)``, renormalised."""
    square = wx * wx + wy * wy + wz * wz
    if square < 1e-4:  # |w| < 0.01 rad (a control step's turn): Taylor, error below 1e-14
        s = 0.5 - square / 48.0
        dw, dx, dy, dz = 1.0 - square / 8.0, wx * s, wy * s, wz * s
    else:
        angle = math.sqrt(square)
        s = math.sin(0.5 * angle) / angle
        dw, dx, dy, dz = math.cos(0.5 * angle), wx * s, wy * s, wz * s
    w, x, y, z = quat_multiply(q[i, 0], q[i, 1], q[i, 2], q[i, 3], dw, dx, dy, dz)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    q[i, 0] = w / norm
    q[i, 1] = x / norm
    q[i, 2] = y / norm
    q[i, 3] = z / norm


@kernel
def rotate_vector(w, x, y, z, v0, v1, v2):
    """``R(q) v``: the body-frame vector ``v`` in the world frame, for a unit quaternion."""
    return (
        (1.0 - 2.0 * (y * y + z * z)) * v0
        + 2.0 * (x * y - w * z) * v1
        + 2.0 * (x * z + w * y) * v2,
        2.0 * (x * y + w * z) * v0
        + (1.0 - 2.0 * (x * x + z * z)) * v1
        + 2.0 * (y * z - w * x) * v2,
        2.0 * (x * z - w * y) * v0
        + 2.0 * (y * z + w * x) * v1
        + (1.0 - 2.0 * (x * x + y * y)) * v2,
    )
