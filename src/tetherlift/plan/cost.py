"""The planning cost J2 of (3) and its gradient, for the whole team in one compiled call.

J2 (m^2/s) sums the spacing bands V_ij of every pair, each UAV body's obstacle potential
(weight 1 - c) and the team's terms c n [V_tar + V_obs of the footprint]; the potentials are in
:mod:`tetherlift.plan.potentials`, the footprint in :mod:`tetherlift.plan.footprint`, the
formulas in :mod:`tetherlift.plan.planner`.
"""

from __future__ import annotations

import math

from tetherlift.jit import kernel
from tetherlift.plan.footprint import footprint_term, swept_center
from tetherlift.plan.potentials import repulsion, spacing_band, target_bowl


@kernel
def obstacle_term(pp, x, y, margin, centers, velocities, radii, weight, out):
    """Add ``weight`` x the V_obs sum at the xy point (x, y) with clearance margin ``margin``
    (m) to out[0], and its xy gradient to out[1], out[2]. ``out`` is a (3,) accumulator.
    Moving cylinders count as the path they sweep (see :mod:`tetherlift.plan.footprint`)."""
    for k in range(radii.shape[0]):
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
    # Each UAV's own obstacle potential, weight (1 - c).
    cx = 0.0
    cy = 0.0
    cz = 0.0
    margin = 0.0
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
            1.0 - c,
            acc3,
        )
        obstacles += acc3[0]
        grad[i, 0] += acc3[1]
        grad[i, 1] += acc3[2]
        cx += pos[i, 0]
        cy += pos[i, 1]
        cz += pos[i, 2]
        margin = max(margin, pp.body_radius[i])
    cx /= n
    cy /= n
    cz /= n
    # The team terms c n [V_tar(p_c) + sum_k V_obs(footprint_k)]; d p_c / d p_i = I / n.
    for k in range(obstacle_radius.shape[0]):
        qx, qy = swept_center(obstacle_center, obstacle_velocity, k, pp.obstacle_horizon, cx, cy)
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
