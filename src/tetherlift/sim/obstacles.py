"""What the simulator reports about the cylinders (nothing is enforced), and the geometry
it reports from, written once: :mod:`tetherlift.analysis.contacts` measures a log's
clearances with the same kernels. Where the cylinders are comes from
:mod:`tetherlift.cylinders`. Every distance is in the xy plane (the cylinders are vertical
and unbounded in height).
"""

import math

from tetherlift.jit import inline_kernel, kernel

# a box's 8 corners, corner c with the signs of bits 2, 1, 0 of c on x, y, z (body frame,
# tetherlift.sim.params.box_corners): its 12 edges (corners differing in one bit) and its 6
# faces (one bit fixed), each face's corners in order round it
BOX_EDGES = tuple((a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1)
BOX_FACES = tuple(
    (fixed, fixed | p, fixed | p | q, fixed | q)
    for bit, p, q in ((4, 2, 1), (2, 4, 1), (1, 4, 2))
    for fixed in (0, bit)
)


@kernel
def closest_point_2d(ax, ay, bx, by, px, py):
    """(x, y) m: the point of the segment a-b closest to the point p, in the plane."""
    ux, uy = bx - ax, by - ay
    len2 = ux * ux + uy * uy
    s = 0.0
    if len2 > 0.0:
        s = ((px - ax) * ux + (py - ay) * uy) / len2
        s = min(1.0, max(0.0, s))
    return ax + s * ux, ay + s * uy


@kernel
def segment_point_distance_2d(ax, ay, bx, by, px, py):
    """Distance (m) from point p to the segment a-b in the plane."""
    x, y = closest_point_2d(ax, ay, bx, by, px, py)
    return math.sqrt((x - px) ** 2 + (y - py) ** 2)  # hypot costs more: a hot path


@inline_kernel
def _corner_xy(pos, rotation, corners, c):
    """Corner c of ``corners`` (8, 3) m, body frame, in world xy (m) for a body at ``pos``
    (3,) m with ``rotation`` (3, 3) body to world."""
    x = pos[0] + rotation[0, 0] * corners[c, 0] + rotation[0, 1] * corners[c, 1]
    y = pos[1] + rotation[1, 0] * corners[c, 0] + rotation[1, 1] * corners[c, 1]
    return x + rotation[0, 2] * corners[c, 2], y + rotation[1, 2] * corners[c, 2]


@kernel
def _on_outline(pos, rotation, corners, a, b):
    """Whether the shadow of edge a-b of the box is on its outline: every corner's shadow on
    one side of its line."""
    ax, ay = _corner_xy(pos, rotation, corners, a)
    bx, by = _corner_xy(pos, rotation, corners, b)
    left = right = False
    for c in range(8):
        cx, cy = _corner_xy(pos, rotation, corners, c)
        turn = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        left |= turn > 1e-12
        right |= turn < -1e-12
    return not (left and right)


@kernel
def box_gap_xy(pos, rotation, corners, px, py):
    """m: from the point (px, py) to the outline of a box seen from above (its shadow in xy:
    the box's 8 ``corners`` (8, 3) m, body frame, of a body at ``pos`` (3,) m with
    ``rotation`` (3, 3) body to world), negative inside it. The point is inside when it is
    inside a face's shadow; outside, the nearest edge's shadow is on the outline; inside,
    only the edges on the outline count (a tilted box's shadow has edges across it)."""
    inside = False
    for f in range(len(BOX_FACES)):
        face = BOX_FACES[f]
        above = below = 0
        for j in range(4):
            ax, ay = _corner_xy(pos, rotation, corners, face[j])
            bx, by = _corner_xy(pos, rotation, corners, face[(j + 1) % 4])
            turn = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
            above += turn > 0.0
            below += turn < 0.0
        inside |= above == 4 or below == 4  # one side of every edge (edge-on: neither)
    gap = math.inf
    for e in range(len(BOX_EDGES)):
        a, b = BOX_EDGES[e]
        if inside and not _on_outline(pos, rotation, corners, a, b):
            continue
        ax, ay = _corner_xy(pos, rotation, corners, a)
        bx, by = _corner_xy(pos, rotation, corners, b)
        gap = min(gap, segment_point_distance_2d(ax, ay, bx, by, px, py))
    return -gap if inside else gap


@kernel
def obstacle_report(
    uav_pos,
    body_radius,
    payload_pos,
    payload_rotation,
    payload_corners,
    anchors,
    centers,
    radius,
    clearance,
    cable_hits,
    payload_hits,
):
    """Clearance (n, m) m of each UAV's body sphere to each cylinder surface (negative inside),
    and whether each cable segment (n, m: from its UAV to its anchor on the payload,
    ``anchors`` (n, 3) m) or the payload (m,) overlaps a cylinder (in xy): a point mass's
    point (``payload_corners`` (0, 3)), or a rigid box's outline (its 8 corners, body frame,
    turned by ``payload_rotation``; :func:`box_gap_xy`)."""
    n = uav_pos.shape[0]
    m = centers.shape[0]
    reach_m = 0.0  # the payload's farthest corner from its centre: no shadow reaches further
    for c in range(payload_corners.shape[0]):
        corner = payload_corners[c]
        reach_m = max(reach_m, math.sqrt(corner[0] ** 2 + corner[1] ** 2 + corner[2] ** 2))
    for k in range(m):
        cx, cy, rk = centers[k, 0], centers[k, 1], radius[k]
        gap = math.sqrt((payload_pos[0] - cx) ** 2 + (payload_pos[1] - cy) ** 2)
        if reach_m > 0.0 and gap < rk + reach_m:  # near enough for a rigid box's outline
            gap = box_gap_xy(payload_pos, payload_rotation, payload_corners, cx, cy)
        payload_hits[k] = gap < rk
        for i in range(n):
            ux, uy = uav_pos[i, 0] - cx, uav_pos[i, 1] - cy
            clearance[i, k] = math.sqrt(ux * ux + uy * uy) - rk - body_radius[i]
            cable_hits[i, k] = (
                segment_point_distance_2d(
                    anchors[i, 0], anchors[i, 1], uav_pos[i, 0], uav_pos[i, 1], cx, cy
                )
                < rk
            )


@kernel
def payload_gaps(payload_pos, payload_rotation, payload_corners, centers, gaps) -> None:
    """``gaps`` (K, m) m: at each of K samples, from each cylinder's axis (``centers``
    (K, m, 2) m) to the payload (``payload_pos`` (K, 3) m, ``payload_rotation`` (K, 3, 3)
    body to world, ``payload_corners`` as :func:`obstacle_report` takes them), in xy,
    negative inside a rigid box's outline: what :func:`obstacle_report` compares with each
    radius, for a log."""
    rigid = payload_corners.shape[0] > 0
    for t in range(centers.shape[0]):
        for k in range(centers.shape[1]):
            cx, cy = centers[t, k, 0], centers[t, k, 1]
            if rigid:
                gaps[t, k] = box_gap_xy(
                    payload_pos[t], payload_rotation[t], payload_corners, cx, cy
                )
            else:
                dx, dy = payload_pos[t, 0] - cx, payload_pos[t, 1] - cy
                gaps[t, k] = math.sqrt(dx * dx + dy * dy)


@kernel
def cable_gaps(uav_pos, anchors, centers, gaps) -> None:
    """``gaps`` (K, n, m) m: at each of K samples, from each cylinder's axis (``centers``
    (K, m, 2) m) to each cable's segment from its UAV (``uav_pos`` (K, n, 3) m) to its
    anchor (``anchors`` (K, n, 3) m), in xy: what :func:`obstacle_report` compares with each
    radius, for a log."""
    for t in range(centers.shape[0]):
        for i in range(uav_pos.shape[1]):
            for k in range(centers.shape[1]):
                gaps[t, i, k] = segment_point_distance_2d(
                    anchors[t, i, 0],
                    anchors[t, i, 1],
                    uav_pos[t, i, 0],
                    uav_pos[t, i, 1],
                    centers[t, k, 0],
                    centers[t, k, 1],
                )
