"""The tension-compensated sliding-mode position law (18) and the desired attitude (14).

For UAV i (mass m), with ``e = p_d - p`` and the sliding surface ``s = C_p e + e'``, the
desired force (world frame, N) is

    F = m (p_d'' + C_p e' + R_p s) - m g + T^,     g = (0, 0, -9.81) m/s^2

so that ``s' = -R_p s + (T - T^) / m`` (Appendix B). Saturation keeps every later step
defined: ``F_z`` is kept at or above ``0.2 m |g|`` and the horizontal part is scaled so the
vector stays within ``max_tilt`` of vertical. The thrust magnitude is the paper's
``u_F = F_z / (cos(roll) cos(pitch))`` at the measured attitude, with the cosine floored at
``cos(max_tilt)``, then clipped to the UAV's own thrust limits.

Desired roll and pitch come from (14) with the unit vector ``u = F / |F|`` and the measured
yaw: ``roll_d = asin(u_x s_psi - u_y c_psi)``, ``pitch_d = asin((u_x c_psi + u_y s_psi) /
cos(roll_d))``; the tilt limit keeps both arguments below ``sin(max_tilt) < 1``.

Their rates come without numerical differentiation, from ``F'``:
``F' = m (p_d''' + C_p e'' + R_p s') + Td^`` with ``e'' = p_d'' - a^`` and the UAV's
acceleration estimated from its own model, ``a^ = (u_F,prev R e3 - T^) / m + g``, and the
tension rate from the observer's second state ``Td^``. Then ``u' = (F' - u (u . F')) / |F|``
and the chain rule through (14) gives the angle rates. While the force vector is saturated
the rates are set to zero (the saturated direction does not follow ``F'``).
"""

import math

from tetherlift.jit import kernel
from tetherlift.rotations import thrust_direction_from_euler

THRUST_SATURATED = 0
TILT_SATURATED = 1
TORQUE_SATURATED = 2
VERTICAL_FORCE_FLOOR = 0.2  # F_z >= this times the UAV's weight


@kernel
def position_law(i, params, obs, ref, cs):
    """Thrust command, force vector and desired attitude and attitude rates of UAV ``i``."""
    m = params.mass[i]
    g = params.gravity
    roll, pitch, yaw = obs.euler[i, 0], obs.euler[i, 1], obs.euler[i, 2]
    d0, d1, d2 = thrust_direction_from_euler(roll, pitch, yaw)
    thrust_prev = cs.thrust_cmd[i]
    f0 = f1 = f2 = 0.0
    fd0 = fd1 = fd2 = 0.0
    for c in range(3):
        e = ref.pos[i, c] - obs.uav_pos[i, c]
        ed = ref.vel[i, c] - obs.uav_vel[i, c]
        s = params.position_c[c] * e + ed
        force = m * (ref.acc[i, c] + params.position_c[c] * ed + params.position_r[c] * s)
        force += cs.tension_est[i, c]
        direction = d0 if c == 0 else (d1 if c == 1 else d2)
        acc_est = (thrust_prev * direction - cs.tension_est[i, c]) / m
        if c == 2:
            force += m * g
            acc_est -= g
        edd = ref.acc[i, c] - acc_est
        sd = params.position_c[c] * ed + edd
        force_rate = m * (ref.jerk[i, c] + params.position_c[c] * edd + params.position_r[c] * sd)
        force_rate += cs.tension_rate_est[i, c]
        if c == 0:
            f0, fd0 = force, force_rate
        elif c == 1:
            f1, fd1 = force, force_rate
        else:
            f2, fd2 = force, force_rate
    limited = False
    fz_min = VERTICAL_FORCE_FLOOR * m * g
    if f2 < fz_min:
        f2 = fz_min
        limited = True
    horizontal = math.hypot(f0, f1)
    horizontal_max = f2 * params.tan_max_tilt
    if horizontal > horizontal_max:
        f0 *= horizontal_max / horizontal
        f1 *= horizontal_max / horizontal
        limited = True
    cs.thrust_vector[i, 0] = f0
    cs.thrust_vector[i, 1] = f1
    cs.thrust_vector[i, 2] = f2
    cs.thrust_vector_rate[i, 0] = fd0
    cs.thrust_vector_rate[i, 1] = fd1
    cs.thrust_vector_rate[i, 2] = fd2
    cs.saturated[i, TILT_SATURATED] = limited

    tilt_cos = max(math.cos(roll) * math.cos(pitch), params.cos_max_tilt)
    thrust = f2 / tilt_cos
    clipped = min(params.thrust_max[i], max(params.thrust_min[i], thrust))
    cs.saturated[i, THRUST_SATURATED] = clipped != thrust
    cs.thrust_cmd[i] = clipped

    norm = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    u0, u1, u2 = f0 / norm, f1 / norm, f2 / norm
    if limited:
        ud0 = ud1 = 0.0
    else:
        along = u0 * fd0 + u1 * fd1 + u2 * fd2
        ud0 = (fd0 - u0 * along) / norm
        ud1 = (fd1 - u1 * along) / norm
    sy, cy = math.sin(yaw), math.cos(yaw)
    yaw_rate = obs.euler_rate[i, 2]
    roll_arg = u0 * sy - u1 * cy
    roll_d = math.asin(min(1.0, max(-1.0, roll_arg)))
    cr_d, sr_d = math.cos(roll_d), math.sin(roll_d)
    pitch_num = u0 * cy + u1 * sy
    pitch_arg = pitch_num / cr_d
    pitch_d = math.asin(min(1.0, max(-1.0, pitch_arg)))
    roll_d_rate = (ud0 * sy - ud1 * cy + pitch_num * yaw_rate) / cr_d
    pitch_num_rate = ud0 * cy + ud1 * sy + (-u0 * sy + u1 * cy) * yaw_rate
    pitch_arg_rate = (pitch_num_rate * cr_d + pitch_num * sr_d * roll_d_rate) / (cr_d * cr_d)
    pitch_d_rate = pitch_arg_rate / math.cos(pitch_d)
    cs.euler_d[i, 0] = roll_d
    cs.euler_d[i, 1] = pitch_d
    cs.euler_d[i, 2] = ref.yaw[i]
    cs.euler_rate_d[i, 0] = roll_d_rate
    cs.euler_rate_d[i, 1] = pitch_d_rate
    cs.euler_rate_d[i, 2] = 0.0
    cs.known_force[i, 0] = clipped * d0
    cs.known_force[i, 1] = clipped * d1
    cs.known_force[i, 2] = clipped * d2 - m * g
