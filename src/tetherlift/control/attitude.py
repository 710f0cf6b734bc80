"""The sliding-mode attitude law (20), corrected as in Appendix C.

With ``chi = (roll, pitch, yaw)``, ``e = chi_d - chi`` (yaw error wrapped to (-pi, pi]) and
``s_a = C_a e + e'``, the commanded Euler acceleration is
``a = chi_d'' + C_a e' + R_a s_a``, which gives ``s_a' = -R_a s_a`` on the paper's model
(1d)-(1f). The torques (N m) are

* Euler-angle model (the paper's): ``tau = I a - h``, ``h = ((Iy - Iz) pitch' yaw',
  (Iz - Ix) yaw' roll', (Ix - Iy) roll' pitch')``, the gyroscopic terms of (1d)-(1f);
* rigid body (optional): ``tau = I (W a + W' chi') + w x I w``, with ``w = W chi'`` the body
  rates, for an airframe that follows Euler's equation.

``chi_d''`` comes from a first-order filter on the analytic ``chi_d'`` of
:mod:`tetherlift.control.position` (a filtered derivative with time constant
``attitude_acc_filter_s``): the only differentiation in the stack, of a smooth signal.
Torques are clipped to the UAV's own limits.
"""

import math

from tetherlift.control.position import TORQUE_SATURATED
from tetherlift.jit import inline_kernel, kernel


@kernel
def _wrap(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@kernel
def attitude_law(i, params, obs, cs):
    """Body torques of UAV ``i`` from its desired attitude, rates and accelerations."""
    ix, iy, iz = params.inertia[i, 0], params.inertia[i, 1], params.inertia[i, 2]
    a0 = a1 = a2 = 0.0
    for c in range(3):
        e = cs.euler_d[i, c] - obs.euler[i, c]
        if c == 2:
            e = _wrap(e)
        ed = cs.euler_rate_d[i, c] - obs.euler_rate[i, c]
        s = params.attitude_c[c] * e + ed
        acc = cs.euler_acc_d[i, c] + params.attitude_c[c] * ed + params.attitude_r[c] * s
        if c == 0:
            a0 = acc
        elif c == 1:
            a1 = acc
        else:
            a2 = acc
    dr, dp, dy = obs.euler_rate[i, 0], obs.euler_rate[i, 1], obs.euler_rate[i, 2]
    if params.rigid_body_torque:
        roll, pitch = obs.euler[i, 0], obs.euler[i, 1]
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        wx, wy, wz = obs.body_rate[i, 0], obs.body_rate[i, 1], obs.body_rate[i, 2]
        wdx = a0 - a2 * sp - dy * cp * dp
        wdy = a1 * cr - dp * sr * dr + a2 * sr * cp + dy * (cr * dr * cp - sr * sp * dp)
        wdz = -a1 * sr - dp * cr * dr + a2 * cr * cp - dy * (sr * dr * cp + cr * sp * dp)
        t0 = ix * wdx + (iz - iy) * wy * wz
        t1 = iy * wdy + (ix - iz) * wz * wx
        t2 = iz * wdz + (iy - ix) * wx * wy
    else:
        t0, t1, t2 = euler_model_torque(params.inertia[i], a0, a1, a2, dr, dp, dy)
    command_torques(params, cs, i, t0, t1, t2)


@inline_kernel
def euler_model_torque(inertia, a0, a1, a2, dr, dp, dy):
    """The torques (N m) that give Euler accelerations (a0, a1, a2) rad/s^2 on the paper's
    model (1d)-(1f) at Euler rates (dr, dp, dy) rad/s: ``I a - h``."""
    ix, iy, iz = inertia[0], inertia[1], inertia[2]
    return (
        ix * a0 - (iy - iz) * dp * dy,
        iy * a1 - (iz - ix) * dy * dr,
        iz * a2 - (ix - iy) * dr * dp,
    )


@inline_kernel
def command_torques(params, cs, i, t0, t1, t2):
    """UAV i's torque command (t0, t1, t2) N m clipped to its limits into cs.torque_cmd, and
    whether the clip acted into cs.saturated."""
    clipped = False
    for c in range(3):
        t = t0 if c == 0 else (t1 if c == 1 else t2)
        lim = params.torque_max[i, c]
        tc = min(lim, max(-lim, t))
        clipped = clipped or tc != t
        cs.torque_cmd[i, c] = tc
    cs.saturated[i, TORQUE_SATURATED] = clipped
