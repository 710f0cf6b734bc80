"""Where the planner is going: the current waypoint, passing it, and noticing a stall.

The planner's route (``PlannerState.route``) holds the waypoints flown before the
observation's target. A stall (no progress towards the goal for ``stall_window`` steps,
outside the target's knee) sets ``replan``; the caller then routes round the cylinders
(:mod:`tetherlift.plan.routing`).
"""

from __future__ import annotations

import math

from tetherlift.jit import inline_kernel


@inline_kernel
def current_goal(ps, target, out):
    """The point flown to now (into ``out``): the route's current waypoint, or the target."""
    k = ps.route_index[0]
    for a in range(3):
        out[a] = ps.route[k, a] if k < ps.route_count[0] else target[a]


@inline_kernel
def watch_progress(pp, ps, goal):
    """Pass an intermediate waypoint within ``waypoint_radius``; notice a stall (the
    centroid has not come ``stall_progress`` closer to the goal for ``stall_window`` steps,
    outside the target's knee) and ask for a route."""
    n = ps.pos.shape[0]
    dist2 = 0.0
    for a in range(3):
        centroid = 0.0
        for i in range(n):
            centroid += ps.pos[i, a] / n
        dist2 += (centroid - goal[a]) * (centroid - goal[a])
    dist = math.sqrt(dist2)
    intermediate = ps.route_index[0] < ps.route_count[0]
    if intermediate and dist <= pp.waypoint_radius:
        ps.route_index[0] += 1
        ps.best_distance[0] = math.inf
        ps.since_progress[0] = 0
        return
    if dist < ps.best_distance[0] - pp.stall_progress:
        ps.best_distance[0] = dist
        ps.since_progress[0] = 0
        return
    ps.since_progress[0] += pp.plan_every
    if ps.since_progress[0] >= pp.stall_window and dist > pp.target_knee:
        ps.stalls[0] += 1
        ps.replan[0] = True
        ps.since_progress[0] = 0
        ps.best_distance[0] = dist
