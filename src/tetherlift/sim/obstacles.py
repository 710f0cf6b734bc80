"""Moving vertical cylinders and what the simulator reports about them (nothing is enforced).

A cylinder's centre follows its waypoints piecewise linearly, holds the first one before the
first time, and drifts at its ``velocity`` after the last one (see :class:`Cylinder`).
"""

import math

from tetherlift.jit import kernel


@kernel
def _waypoint_segment(t, a, b, wp_time):
    """Where time ``t`` falls among one cylinder's waypoints ``a..b``: returns ``(j, s)`` with
    ``j = -1`` before the first time, ``j = b`` from the last one on, else the segment
    ``[j, j + 1]`` and the fraction ``s`` along it. A single waypoint counts as the last."""
    if t >= wp_time[b]:
        return b, 0.0
    if t <= wp_time[a]:
        return -1, 0.0
    j = a
    while wp_time[j + 1] < t:
        j += 1
    return j, (t - wp_time[j]) / (wp_time[j + 1] - wp_time[j])


@kernel
def obstacle_centers(t, wp_start, wp_time, wp_xy, velocity, out):
    """Write every cylinder's centre (m, 2) in m at time ``t`` (s) into ``out``."""
    for k in range(out.shape[0]):
        a = wp_start[k]
        b = wp_start[k + 1] - 1
        j, s = _waypoint_segment(t, a, b, wp_time)
        for c in range(2):
            if j < 0:
                out[k, c] = wp_xy[a, c]
            elif j == b:
                out[k, c] = wp_xy[b, c] + velocity[k, c] * (t - wp_time[b])
            else:
                out[k, c] = wp_xy[j, c] + s * (wp_xy[j + 1, c] - wp_xy[j, c])


@kernel
def obstacle_velocities(t, wp_start, wp_time, wp_xy, velocity, out):
    """Write every cylinder's velocity (m, 2) in m/s at time ``t`` (s) into ``out``."""
    for k in range(out.shape[0]):
        a = wp_start[k]
        b = wp_start[k + 1] - 1
        j, _ = _waypoint_segment(t, a, b, wp_time)
        for c in range(2):
            if j < 0:
                out[k, c] = 0.0
            elif j == b:
                out[k, c] = velocity[k, c]
            else:
                out[k, c] = (wp_xy[j + 1, c] - wp_xy[j, c]) / (wp_time[j + 1] - wp_time[j])


@kernel
def segment_point_distance_2d(ax, ay, bx, by, px, py):
    """Distance (m) from point p to the segment a-b in the plane."""
    ux, uy = bx - ax, by - ay
    len2 = ux * ux + uy * uy
    s = 0.0
    if len2 > 0.0:
        s = ((px - ax) * ux + (py - ay) * uy) / len2
        s = min(1.0, max(0.0, s))
    dx, dy = ax + s * ux - px, ay + s * uy - py
    return math.sqrt(dx * dx + dy * dy)


@kernel
def obstacle_report(
    uav_pos, body_radius, payload_pos, centers, radius, clearance, cable_hits, payload_hits
):
    """Clearance (n, m) m of each UAV's body sphere to each cylinder surface (negative inside),
    and whether each cable segment (n, m) or the payload (m,) lies inside a cylinder (in xy)."""
    n = uav_pos.shape[0]
    m = centers.shape[0]
    for k in range(m):
        cx, cy, rk = centers[k, 0], centers[k, 1], radius[k]
        dx, dy = payload_pos[0] - cx, payload_pos[1] - cy
        payload_hits[k] = dx * dx + dy * dy < rk * rk
        for i in range(n):
            ux, uy = uav_pos[i, 0] - cx, uav_pos[i, 1] - cy
            clearance[i, k] = math.sqrt(ux * ux + uy * uy) - rk - body_radius[i]
            cable_hits[i, k] = (
                segment_point_distance_2d(
                    payload_pos[0], payload_pos[1], uav_pos[i, 0], uav_pos[i, 1], cx, cy
                )
                < rk
            )
