"""What the simulator reports about the cylinders (nothing is enforced); where they are
comes from :mod:`tetherlift.cylinders`."""

import math

from tetherlift.jit import kernel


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
    uav_pos, body_radius, payload_pos, anchors, centers, radius, clearance, cable_hits, payload_hits
):
    """Clearance (n, m) m of each UAV's body sphere to each cylinder surface (negative inside),
    and whether each cable segment (n, m: from its UAV to its anchor on the payload,
    ``anchors`` (n, 3) m) or the payload's centre (m,) lies inside a cylinder (in xy)."""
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
                    anchors[i, 0], anchors[i, 1], uav_pos[i, 0], uav_pos[i, 1], cx, cy
                )
                < rk
            )
