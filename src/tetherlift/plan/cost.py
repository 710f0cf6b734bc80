"""The planning cost J2 of (3) and its gradient, for the whole team in one compiled call.

J2 (m^2/s) sums the spacing bands V_ij of every pair, each UAV body's obstacle potential
(weight 1 - c) and the team's terms c n [V_tar + V_obs of the footprint]; the potentials are in
:mod:`tetherlift.plan.potentials`, the footprint in :mod:`tetherlift.plan.footprint`, the
formulas in :mod:`tetherlift.plan.planner`.

Three more formation terms, which the planner adds to grad J2 (they are not part of
:func:`cost_gradient`): :func:`separation_guard`; :func:`level_term`, which (when the
planner keeps a rigid payload level) holds each UAV's height in the formation near the
start's; and :func:`payload_inside_term`, which keeps the estimated payload inside the
formation. For each edge (i, next_i) of the start's ring (the UAVs in angular order about
the start centroid, counter-clockwise), the payload's signed distance to the edge's line
(positive inside), ``delta = (e x w) / |e|`` with ``e = w_next - w_i``, ``w = p_L - w_i`` in
xy, is held off zero by a one-sided spring ``hull_gain (hull_range - delta)^2 / 2`` below
``hull_range`` (a spring, not a barrier: a payload that starts on or over an edge is eased
in, not thrown). The payload point is the desired centroid plus the estimated offset, so the
gradient is exact for it. Tension sharing alone has many equilibria with equal tensions,
among them a triangle folded into a line with the payload below its middle UAV, on the
polygon's edge; this term picks those with the payload inside.
"""

from __future__ import annotations

import math

from tetherlift.jit import inline_kernel, kernel
from tetherlift.plan.footprint import footprint_term, swept_center
from tetherlift.plan.potentials import repulsion, spacing_band, target_bowl


@kernel
def obstacle_term(pp, x, y, margin, centers, velocities, radii, k, weight, out):
    """Add ``weight`` x V_obs of cylinder k at the xy point (x, y) with clearance margin
    ``margin`` (m) to out[0], and its xy gradient to out[1], out[2]. ``out`` is a (3,)
    accumulator. A moving cylinder counts as the path it sweeps (see
    :mod:`tetherlift.plan.footprint`)."""
    qx, qy = swept_center(centers, velocities, k, pp.obstacle_horizon, x, y)
    dx = x - qx
    dy = y - qy
    dist = math.sqrt(dx * dx + dy * dy)
    v, dv = repulsion(dist - radii[k] - margin, pp.obstacle_range, pp.obstacle_gain)
    if dv != 0.0 or v != 0.0:
        inv = 1.0 / max(dist, 1e-12)
        out[0] += weight * v
        out[1] += weight * dv * dx * inv
        out[2] += weight * dv * dy * inv


@inline_kernel
def payload_inside_term(pp, pos, payload_offset, grad):
    """Add the payload-inside spring of every ring edge (see the module docstring) to
    ``grad`` (n, 3) at desired positions ``pos`` (n, 3) m; return its value (m^2/s)."""
    n = pos.shape[0]
    if pp.hull_range <= 0.0:
        return 0.0
    px = payload_offset[0]
    py = payload_offset[1]
    for i in range(n):
        px += pos[i, 0] / n
        py += pos[i, 1] / n
    value = 0.0
    common_x = 0.0
    common_y = 0.0
    for i in range(n):
        j = pp.ring_next[i]
        ex = pos[j, 0] - pos[i, 0]
        ey = pos[j, 1] - pos[i, 1]
        length = max(math.sqrt(ex * ex + ey * ey), 1e-12)
        wx = px - pos[i, 0]
        wy = py - pos[i, 1]
        delta = (ex * wy - ey * wx) / length
        if delta >= pp.hull_range:
            continue
        depth = pp.hull_range - delta
        value += 0.5 * pp.hull_gain * depth * depth
        dv = -pp.hull_gain * depth
        # d delta / d e = (w_y, -w_x) / L - delta e / L^2;  d delta / d w = (-e_y, e_x) / L
        de_x = wy / length - delta * ex / (length * length)
        de_y = -wx / length - delta * ey / (length * length)
        dw_x = -ey / length
        dw_y = ex / length
        grad[j, 0] += dv * de_x
        grad[j, 1] += dv * de_y
        grad[i, 0] -= dv * (de_x + dw_x)
        grad[i, 1] -= dv * (de_y + dw_y)
        common_x += dv * dw_x / n
        common_y += dv * dw_y / n
    for i in range(n):
        grad[i, 0] += common_x
        grad[i, 1] += common_y
    return value


@inline_kernel
def level_term(pp, pos, grad):
    """Add the level-keeping spring to ``grad`` (n, 3) at desired positions ``pos`` (n, 3) m;
    return its value (m^2/s): ``level_spring / 2 sum_i e_i^2``, e_i how far the UAV's height
    above the formation's mean height has moved from its own at the start (``level_offset``)
    beyond ``level_tolerance`` either way (0 inside). grad_i is ``level_spring e_i`` along
    z less the mean of those, which moves the mean height and no one's offset."""
    n = pos.shape[0]
    if pp.level_spring <= 0.0:
        return 0.0
    mean = 0.0
    for i in range(n):
        mean += pos[i, 2] / n
    value = 0.0
    excess_mean = 0.0
    for i in range(n):
        e = pos[i, 2] - mean - pp.level_offset[i]
        e = math.copysign(max(abs(e) - pp.level_tolerance, 0.0), e)
        value += 0.5 * pp.level_spring * e * e
        grad[i, 2] += pp.level_spring * e
        excess_mean += pp.level_spring * e / n
    for i in range(n):
        grad[i, 2] -= excess_mean
    return value


@inline_kernel
def separation_guard(pp, pos, observed, grad):
    """Add the spacing wall of each pair's *observed* distance (``observed`` (n, 3) m, the
    measured UAV positions) to ``grad`` (n, 3), pushing the desired positions ``pos`` apart
    along the observed line between the two; return the wall's value (m^2/s).

    Not part of J2's gradient: the desired formation can keep its bands while tracking errors
    bring two bodies together, which the wall on ``pos`` alone does not see. Its gain is
    ``guard_share`` of the wall's: a measured distance lags the command, and at the full gain
    the feedback shook lab-scale teams into each other (see ``plan.gains``)."""
    n = pos.shape[0]
    value = 0.0
    for i in range(n):
        for j in range(i + 1, n):
            dx = observed[i, 0] - observed[j, 0]
            dy = observed[i, 1] - observed[j, 1]
            dz = observed[i, 2] - observed[j, 2]
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= pp.spacing_min[i, j] * pp.spacing_min[i, j]:
                continue
            d = math.sqrt(d2)
            contact = pp.body_radius[i] + pp.body_radius[j]
            v, dv = repulsion(
                d - contact, pp.spacing_min[i, j] - contact, pp.guard_share * pp.spacing_gain[i, j]
            )
            value += 2.0 * v
            s = 2.0 * dv / max(d, 1e-12)
            grad[i, 0] += s * dx
            grad[i, 1] += s * dy
            grad[i, 2] += s * dz
            grad[j, 0] -= s * dx
            grad[j, 1] -= s * dy
            grad[j, 2] -= s * dz
    return value


@kernel
def cost_gradient(
    pp,
    pos,
    obstacle_center,
    obstacle_velocity,
    obstacle_radius,
    target,
    payload_offset,
    grad,
    acc3,
    soft,
    parts,
):
    """J2 at desired positions ``pos`` (n, 3) m towards ``target`` (3,) m, with the payload's
    estimated xy offset from the centroid ``payload_offset`` (2,) m; writes grad J2 (n, 3)
    m/s into ``grad``, J2's spacing, obstacle and target parts (m^2/s) into ``parts`` (3,),
    and returns J2. ``acc3`` (3,) and ``soft`` (n + 1,) are scratch."""
    n = pos.shape[0]
    c = pp.c
    spacing = 0.0
    obstacles = 0.0
    for i in range(n):
        for a in range(3):
            grad[i, a] = 0.0
    # V_ij over ordered pairs: each unordered pair counted twice. The wall acts on the 3D
    # distance, the spring on the horizontal one (a UAV may climb or sink to share the load).
    for i in range(n):
        for j in range(i + 1, n):
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            flat = math.sqrt(dx * dx + dy * dy)
            d = math.sqrt(flat * flat + dz * dz)
            contact = pp.body_radius[i] + pp.body_radius[j]
            v, dv, dv_flat = spacing_band(
                d,
                flat,
                contact,
                pp.spacing_min[i, j],
                pp.spacing_max[i, j],
                pp.spacing_rest[i, j],
                pp.spacing_gain[i, j],
                pp.spacing_spring,
                pp.spacing_shape,
            )
            spacing += 2.0 * v
            s = 2.0 * dv / max(d, 1e-12)
            s_flat = 2.0 * dv_flat / max(flat, 1e-12)
            grad[i, 0] += (s + s_flat) * dx
            grad[i, 1] += (s + s_flat) * dy
            grad[i, 2] += s * dz
            grad[j, 0] -= (s + s_flat) * dx
            grad[j, 1] -= (s + s_flat) * dy
            grad[j, 2] -= s * dz
    cx = 0.0
    cy = 0.0
    cz = 0.0
    margin = 0.0
    for i in range(n):
        cx += pos[i, 0]
        cy += pos[i, 1]
        cz += pos[i, 2]
        margin = max(margin, pp.body_radius[i])
    cx /= n
    cy /= n
    cz /= n
    # The farthest any UAV or the payload estimate reaches from the centroid, plus the most
    # the soft support function adds (tau log(n + 1)): a cylinder whose swept path is out of
    # range from the centroid by more than this reaches neither term below.
    reach2 = payload_offset[0] * payload_offset[0] + payload_offset[1] * payload_offset[1]
    for i in range(n):
        ox = pos[i, 0] - cx
        oy = pos[i, 1] - cy
        reach2 = max(reach2, ox * ox + oy * oy)
    reach = math.sqrt(reach2) + pp.footprint_softness * math.log(n + 1.0)
    for k in range(obstacle_radius.shape[0]):
        qx, qy = swept_center(obstacle_center, obstacle_velocity, k, pp.obstacle_horizon, cx, cy)
        far = math.sqrt((qx - cx) ** 2 + (qy - cy) ** 2) - obstacle_radius[k] - reach - margin
        if far >= max(pp.obstacle_range, pp.team_obstacle_range):
            continue
        # Each UAV's own obstacle potential, weight (1 - c).
        for i in range(n):
            acc3[0] = 0.0
            acc3[1] = 0.0
            acc3[2] = 0.0
            obstacle_term(
                pp,
                pos[i, 0],
                pos[i, 1],
                pp.body_radius[i],
                obstacle_center,
                obstacle_velocity,
                obstacle_radius,
                k,
                1.0 - c,
                acc3,
            )
            obstacles += acc3[0]
            grad[i, 0] += acc3[1]
            grad[i, 1] += acc3[2]
        # The team terms c n [V_tar(p_c) + sum_k V_obs(footprint_k)]; d p_c / d p_i = I / n.
        obstacles += footprint_term(
            pp, pos, payload_offset, qx, qy, obstacle_radius[k], margin, c * n, grad, soft
        )
    ex = cx - target[0]
    ey = cy - target[1]
    ez = cz - target[2]
    dist = math.sqrt(ex * ex + ey * ey + ez * ez)
    v_tar, dv_tar = target_bowl(dist, pp.target_gain, pp.target_knee)
    inv = 1.0 / max(dist, 1e-12)
    gx = c * dv_tar * ex * inv
    gy = c * dv_tar * ey * inv
    gz = c * dv_tar * ez * inv
    for i in range(n):
        grad[i, 0] += gx
        grad[i, 1] += gy
        grad[i, 2] += gz
    parts[0] = spacing
    parts[1] = obstacles
    parts[2] = c * n * v_tar
    return spacing + obstacles + parts[2]
