"""The per-UAV pieces of the admittance model (5) that every planner built on F1 and F2
shares: the regularised cable direction, F1's scale and cap, the motion limits, and the
step that publishes a desired state and integrates it (see :mod:`tetherlift.plan.planner`
for the formulas)."""

from __future__ import annotations

import math

from tetherlift.jit import inline_kernel

SLACK_CREEP = 0.25  # the share of F1's cap left to a slack cable (creeping it taut)


@inline_kernel
def cable_direction(t, lift):
    """u_i: the tension estimate ``t`` (3,) N lifted by ``lift`` N along +z, normalised
    (straight up when it carries nothing)."""
    ux, uy, uz = t[0], t[1], t[2] + lift
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    if norm > 1e-9:
        return ux / norm, uy / norm, uz / norm
    return 0.0, 0.0, 1.0


@inline_kernel
def share_scale(pp, i, mean):
    """kappa_i: F1's scale for UAV i (``share_gain`` per UAV weight, or per ``mean`` N, the
    mean estimated tension, when the cables carry more than the UAV weighs; or the fixed
    scale)."""
    if pp.share_gain > 0.0:
        load = max(pp.weight[i], mean)
        return pp.share_gain * (pp.k2 + pp.k1 * pp.k3) / (pp.k1 * load)
    return pp.share_scale


@inline_kernel
def capped_share(pp, raw, gamma, mean):
    """|F1_i| = ``raw`` within the cap, shrunk with the UAV's share ``gamma / mean`` down to
    SLACK_CREEP of it for a slack cable."""
    cap = pp.max_share
    if mean > 0.0:
        cap *= min(1.0, max(SLACK_CREEP, gamma / mean))
    return min(max(raw, -cap), cap)


@inline_kernel
def limit_motion(pp, vel, acc, jerk):
    """Keep one UAV's desired acceleration within ``max_accel`` (its jerk then loses the
    component that would grow the magnitude: the derivative of the saturated vector) and stop
    it accelerating beyond ``max_speed``. vel, acc, jerk: (3,) views, changed in place."""
    norm = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
    if norm > pp.max_accel:
        scale = pp.max_accel / norm
        radial = (jerk[0] * acc[0] + jerk[1] * acc[1] + jerk[2] * acc[2]) / (norm * norm)
        for a in range(3):
            jerk[a] = scale * (jerk[a] - radial * acc[a])
            acc[a] *= scale
    speed2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]
    if speed2 >= pp.max_speed * pp.max_speed:
        along = (acc[0] * vel[0] + acc[1] * vel[1] + acc[2] * vel[2]) / speed2
        if along > 0.0:
            for a in range(3):
                acc[a] -= along * vel[a]


@inline_kernel
def publish_and_integrate(pp, pos, vel, acc, jerk, ref, i):
    """Write UAV i's desired state (rows of pos, vel, acc, jerk) into ``ref``, then advance
    it one step (semi-implicit Euler, the speed held within ``max_speed``)."""
    speed2 = 0.0
    for a in range(3):
        ref.pos[i, a] = pos[i, a]
        ref.vel[i, a] = vel[i, a]
        ref.acc[i, a] = acc[i, a]
        ref.jerk[i, a] = jerk[i, a]
        vel[i, a] += pp.dt * acc[i, a]
        speed2 += vel[i, a] * vel[i, a]
    scale = 1.0 if speed2 <= pp.max_speed * pp.max_speed else pp.max_speed / math.sqrt(speed2)
    for a in range(3):
        vel[i, a] *= scale
        pos[i, a] += pp.dt * vel[i, a]
