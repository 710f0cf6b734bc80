"""Attitude dynamics of the UAVs: the paper's Euler model and the full SO(3) rigid body.

Both integrate one step of classical RK4 with the torques held over the step, and record the
world-frame thrust direction ``R e3`` at the four RK4 stage points, so that the translational
RK4 (which depends on the attitude but not the other way round) uses exactly the stage values a
joint RK4 of the whole state would use.

Per-UAV attitude vector (7 entries) in :func:`attitude_step`:

* Euler model: ``(roll, pitch, yaw, droll, dpitch, dyaw, unused)`` in rad and rad/s.
  Equations (1d)-(1f): ``ddroll = dpitch dyaw (Iy - Iz)/Ix + tau_x/Ix`` and cyclic.
* SO(3) model: ``(qw, qx, qy, qz, wx, wy, wz)``, quaternion body to world and body rates rad/s.
  ``dq = q (x) (0, w) / 2``, ``I dw = tau - w x (I w)``; the quaternion is renormalised after
  the step.
"""

import math

from tetherlift.jit import kernel
from tetherlift.rotations import (
    body_rates_from_euler_rates,
    euler_from_rotation,
    euler_rates_from_body_rates,
    quat_from_euler,
    rotation_from_euler,
    rotation_from_quat,
    thrust_direction_from_euler,
    thrust_direction_from_quat,
)
from tetherlift.sim.params import AttitudeModel

EULER = int(AttitudeModel.EULER)  # the model kinds, as the kernels compare them
SO3 = int(AttitudeModel.SO3)


@kernel
def _rhs(model, y, inertia, tau, out):
    """Time derivative of one UAV's 7-entry attitude vector ``y`` (see module doc)."""
    ix, iy, iz = inertia[0], inertia[1], inertia[2]
    if model == EULER:
        dr, dp, dy = y[3], y[4], y[5]
        out[0] = dr
        out[1] = dp
        out[2] = dy
        out[3] = (dp * dy * (iy - iz) + tau[0]) / ix
        out[4] = (dy * dr * (iz - ix) + tau[1]) / iy
        out[5] = (dr * dp * (ix - iy) + tau[2]) / iz
        out[6] = 0.0
    else:
        w, x, yq, z = y[0], y[1], y[2], y[3]
        wx, wy, wz = y[4], y[5], y[6]
        out[0] = -0.5 * (x * wx + yq * wy + z * wz)
        out[1] = 0.5 * (w * wx + yq * wz - z * wy)
        out[2] = 0.5 * (w * wy + z * wx - x * wz)
        out[3] = 0.5 * (w * wz + x * wy - yq * wx)
        out[4] = (tau[0] - (wy * iz * wz - wz * iy * wy)) / ix
        out[5] = (tau[1] - (wz * ix * wx - wx * iz * wz)) / iy
        out[6] = (tau[2] - (wx * iy * wy - wy * ix * wx)) / iz


@kernel
def _thrust_dir(model, y):
    if model == EULER:
        return thrust_direction_from_euler(y[0], y[1], y[2])
    inv = 1.0 / math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    return thrust_direction_from_quat(y[0] * inv, y[1] * inv, y[2] * inv, y[3] * inv)


@kernel
def pack_attitude(model, euler, euler_rate, quat, body_rate, y):
    """Copy the integrated attitude arrays of the active model into ``y`` (n, 7)."""
    n = euler.shape[0]
    for i in range(n):
        if model == EULER:
            for c in range(3):
                y[i, c] = euler[i, c]
                y[i, 3 + c] = euler_rate[i, c]
            y[i, 6] = 0.0
        else:
            for c in range(4):
                y[i, c] = quat[i, c]
            for c in range(3):
                y[i, 4 + c] = body_rate[i, c]


@kernel
def unpack_attitude(model, y, euler, euler_rate, quat, body_rate, rotation):
    """Write the integrated attitude ``y`` back and refresh every derived representation."""
    n = euler.shape[0]
    for i in range(n):
        R = rotation[i]
        if model == EULER:
            r, p, yw = y[i, 0], y[i, 1], y[i, 2]
            euler[i, 0], euler[i, 1], euler[i, 2] = r, p, yw
            euler_rate[i, 0], euler_rate[i, 1], euler_rate[i, 2] = y[i, 3], y[i, 4], y[i, 5]
            rotation_from_euler(r, p, yw, R)
            q = quat_from_euler(r, p, yw)
            for c in range(4):
                quat[i, c] = q[c]
            w = body_rates_from_euler_rates(r, p, y[i, 3], y[i, 4], y[i, 5])
            body_rate[i, 0], body_rate[i, 1], body_rate[i, 2] = w[0], w[1], w[2]
        else:
            inv = 1.0 / math.sqrt(y[i, 0] ** 2 + y[i, 1] ** 2 + y[i, 2] ** 2 + y[i, 3] ** 2)
            for c in range(4):
                quat[i, c] = y[i, c] * inv
            for c in range(3):
                body_rate[i, c] = y[i, 4 + c]
            rotation_from_quat(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3], R)
            r, p, yw = euler_from_rotation(R)
            euler[i, 0], euler[i, 1], euler[i, 2] = r, p, yw
            er = euler_rates_from_body_rates(r, p, y[i, 4], y[i, 5], y[i, 6])
            euler_rate[i, 0], euler_rate[i, 1], euler_rate[i, 2] = er[0], er[1], er[2]


@kernel
def attitude_step(model, y, inertia, torque, h, k, ytmp, thrust_dir_stages):
    """Advance every UAV's attitude ``y`` (n, 7) by ``h`` seconds with RK4, in place.

    ``torque`` (n, 3) N m is held over the step. ``k`` (4, n, 7) and ``ytmp`` (n, 7) are scratch.
    ``thrust_dir_stages`` (4, n, 3) receives the unit thrust direction (world frame) at the
    RK4 stage points t, t + h/2 (twice, as RK4 evaluates it) and t + h.
    """
    n = y.shape[0]
    for i in range(n):
        tau = torque[i]
        inertia_i = inertia[i]
        for s in range(4):
            if s == 0:
                for c in range(7):
                    ytmp[i, c] = y[i, c]
            else:
                a = h if s == 3 else 0.5 * h
                for c in range(7):
                    ytmp[i, c] = y[i, c] + a * k[s - 1, i, c]
            b = _thrust_dir(model, ytmp[i])
            thrust_dir_stages[s, i, 0] = b[0]
            thrust_dir_stages[s, i, 1] = b[1]
            thrust_dir_stages[s, i, 2] = b[2]
            _rhs(model, ytmp[i], inertia_i, tau, k[s, i])
        for c in range(7):
            y[i, c] += h / 6.0 * (k[0, i, c] + 2.0 * k[1, i, c] + 2.0 * k[2, i, c] + k[3, i, c])
