"""The tethered system's footprint in the xy plane, as far as the team can know it.

The team knows neither the cable lengths nor the payload, but each estimated tension T^_i
points along cable i, from the payload to UAV i, so the lines ``p_i - s T^_i`` through the
UAVs meet at the payload. :func:`estimate_payload` intersects them in the least-squares sense,
each weighted by its tension (a slack cable says nothing):

    (sum_i w_i P_i + lam I) x = sum_i w_i P_i p_i + lam x0,   P_i = I - d_i d_i^T,  w_i = Gamma_i,

with a small ``lam`` pulling an undetermined direction (all cables parallel) to the prior
``x0`` below the UAVs' centroid. The planner keeps the estimate as an xy offset from the
UAVs' centroid and carries it with the desired formation.

The footprint is the convex hull of the UAVs' xy and the payload's: it contains every cable
(each is a segment from a UAV to the payload). Its clearance to a cylinder of centre q and
radius r, seen from the desired centroid w_c with u = (q - w_c) / |q - w_c|, is

    rho = |q - w_c| - r - h(u) - r_body,     h(u) = tau log sum_j exp((x_j - w_c) . u / tau),

h a soft maximum (temperature tau, m) of the footprint's extent towards the cylinder over its
points x_j (UAVs and payload). rho never exceeds the true gap (a smooth, conservative support
function). Its gradient splits into a part common to every UAV, which moves the team as a
whole away from the cylinder and around it (Remark 1, Fig. 4 right of the paper), and a part
that sums to zero over the team, which pulls in the UAVs reaching out towards it (the shape).
The planner applies the first in full and the second at 1/n of its weight: the full gradient
of a maximum puts n times the team's push on the one UAV that reaches out furthest and folds
the formation up against the cylinder instead of moving it.

A moving cylinder is replaced, for each query point, by the closest point of the segment its
centre sweeps over ``horizon`` s at its observed velocity: the team keeps clear of where it is
going, not only where it is. The gradients hold that point (exact for a UAV's own distance to
the swept segment; for the footprint it leaves out how the closest point turns u).
"""

from __future__ import annotations

import math

from tetherlift.jit import kernel
from tetherlift.plan.potentials import repulsion


@kernel
def swept_center(centers, velocities, k, horizon, px, py):
    """The point of the segment cylinder k's centre (``centers`` (m, 2) m) sweeps over
    ``horizon`` s at its velocity (``velocities`` (m, 2) m/s) closest to (px, py) m; a static
    cylinder's centre is itself."""
    cx, cy = centers[k, 0], centers[k, 1]
    sx, sy = horizon * velocities[k, 0], horizon * velocities[k, 1]
    len2 = sx * sx + sy * sy
    if len2 <= 0.0:
        return cx, cy
    s = ((px - cx) * sx + (py - cy) * sy) / len2
    s = min(1.0, max(0.0, s))
    return cx + s * sx, cy + s * sy


@kernel
def estimate_payload(uav_pos, tension, prior_drop, out):
    """Least-squares payload position (m) from the UAV positions (n, 3) m and the tension
    estimates (n, 3) N, written into ``out`` (3,); returns the summed tension weight (N), 0
    when no cable carries anything (``out`` is then left alone). ``prior_drop`` (m) places
    the prior that far below the UAVs' centroid."""
    n = uav_pos.shape[0]
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    b0 = b1 = b2 = 0.0
    total = 0.0
    cx = cy = cz = 0.0
    for i in range(n):
        tx, ty, tz = tension[i, 0], tension[i, 1], tension[i, 2]
        w = math.sqrt(tx * tx + ty * ty + tz * tz)
        px, py, pz = uav_pos[i, 0], uav_pos[i, 1], uav_pos[i, 2]
        cx += px
        cy += py
        cz += pz
        if w <= 0.0:
            continue
        dx, dy, dz = tx / w, ty / w, tz / w
        total += w
        m00, m01, m02 = w * (1.0 - dx * dx), -w * dx * dy, -w * dx * dz
        m11, m12, m22 = w * (1.0 - dy * dy), -w * dy * dz, w * (1.0 - dz * dz)
        a00 += m00
        a01 += m01
        a02 += m02
        a11 += m11
        a12 += m12
        a22 += m22
        b0 += m00 * px + m01 * py + m02 * pz
        b1 += m01 * px + m11 * py + m12 * pz
        b2 += m02 * px + m12 * py + m22 * pz
    if total <= 0.0:
        return 0.0
    lam = 1e-3 * total
    x0, y0, z0 = cx / n, cy / n, cz / n - prior_drop
    a00 += lam
    a11 += lam
    a22 += lam
    b0 += lam * x0
    b1 += lam * y0
    b2 += lam * z0
    # Cramer's rule on the symmetric positive definite 3 x 3 system
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    out[0] = (c00 * b0 + c01 * b1 + c02 * b2) / det
    out[1] = (c01 * b0 + c11 * b1 + c12 * b2) / det
    out[2] = (c02 * b0 + c12 * b1 + c22 * b2) / det
    return total


@kernel
def footprint_term(pp, pos, offset, qx, qy, radius, margin, weight, grad, soft):
    """Add ``weight`` x V_obs(rho) of the footprint's clearance rho to one cylinder (centre
    (qx, qy), ``radius``, body ``margin``, all m) to ``grad`` (n, 3) and return the value.

    ``pos`` (n, 3) m are the desired UAV positions, ``offset`` (2,) m the payload's estimated
    xy offset from their centroid; ``soft`` is (n + 1,) scratch. With ``team_footprint`` off
    the clearance is the centroid's, ``|q - w_c| - radius - margin``, as printed in (3)."""
    n = pos.shape[0]
    cx = 0.0
    cy = 0.0
    for i in range(n):
        cx += pos[i, 0]
        cy += pos[i, 1]
    cx /= n
    cy /= n
    dx, dy = qx - cx, qy - cy
    dist = math.sqrt(dx * dx + dy * dy)
    if dist < 1e-9:
        ux, uy, dist = 1.0, 0.0, 1e-9
    else:
        ux, uy = dx / dist, dy / dist
    if not pp.team_footprint:  # the printed (3): the centroid's own clearance
        value, slope = repulsion(
            dist - radius - margin, pp.team_obstacle_range, pp.team_obstacle_gain
        )
        for i in range(n):
            grad[i, 0] -= weight * slope * ux / n
            grad[i, 1] -= weight * slope * uy / n
        return weight * value
    top = -math.inf
    for i in range(n):
        soft[i] = (pos[i, 0] - cx) * ux + (pos[i, 1] - cy) * uy
        top = max(top, soft[i])
    soft[n] = offset[0] * ux + offset[1] * uy
    top = max(top, soft[n])
    tau = pp.footprint_softness
    total = 0.0
    for j in range(n + 1):
        soft[j] = math.exp((soft[j] - top) / tau)
        total += soft[j]
    extent = top + tau * math.log(total)
    value, slope = repulsion(
        dist - radius - extent - margin, pp.team_obstacle_range, pp.team_obstacle_gain
    )
    if value == 0.0 and slope == 0.0:
        return 0.0
    # d rho / d p_i = (-u + (I - u u^T) s / |q - w_c|) / n - (sigma_i - sigma_U / n) u with
    # s = sum_j sigma_j (x_j - w_c), sigma_U the UAVs' share of the softmax: a part common to
    # every UAV (the team moving as a whole) and a part that sums to zero (the shape). The
    # shape part is applied at 1/n of its weight (see the module docstring).
    sx = soft[n] / total * offset[0]
    sy = soft[n] / total * offset[1]
    sigma_uavs = 0.0
    for i in range(n):
        sigma = soft[i] / total
        sx += sigma * (pos[i, 0] - cx)
        sy += sigma * (pos[i, 1] - cy)
        sigma_uavs += sigma
    along = sx * ux + sy * uy
    scale = weight * slope / n
    gx = scale * (-ux + (sx - along * ux) / dist)
    gy = scale * (-uy + (sy - along * uy) / dist)
    for i in range(n):
        shape = scale * ((soft[i] / total) - sigma_uavs / n)
        grad[i, 0] += gx - shape * ux
        grad[i, 1] += gy - shape * uy
    return weight * value
