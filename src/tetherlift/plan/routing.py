"""Routing around the cylinders the team knows: ahead, in a scene that holds still, and
when the potentials leave it stalled.

A team in front of a cup of cylinders (a local minimum of J2) sees the target's pull balanced
by the obstacles' push and stops. The paper's remedy is a series of waypoints; this module
makes them. Each cylinder is inflated by the team's footprint (its radius about the centroid
plus a body radius, and half the obstacles' range of influence), and the shortest path of the
centroid from where it is to its goal is found on the visibility graph of polygons drawn just
outside the inflated circles (``scipy.sparse.csgraph.dijkstra``). Its corners become
waypoints, flown in order; the planner's own potentials still shape the formation on the way.
When the inflated circles leave no path (a team deep in a cup whose mouth the full margin
closes, though the team came in through it), the margin is cut in steps down to the bare
cylinders, and the potentials squeeze the formation through what the route leaves.

Cylinders are taken where they are when the route is made (a moving one is inflated by the
path it sweeps over the planner's horizon as well). Routing reads the observation (obstacles)
and the planner's own state only.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import dijkstra

CORNERS = 16  # corners of the polygon drawn around each inflated cylinder
# shares of the footprint's margin, tried in turn: the largest that leaves a path is used
INFLATION_SHARES = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0)


def _segment_clearance(a: np.ndarray, b: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """(P, m) distance from each cylinder centre (m, 2) to each segment a[p]-b[p] (P, 2)."""
    ab = (b - a)[:, None, :]
    ap = centers[None, :, :] - a[:, None, :]
    length2 = np.sum(ab * ab, axis=2)
    s = np.clip(np.sum(ap * ab, axis=2) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    return np.linalg.norm(ap - s[..., None] * ab, axis=2)


def route_around(start_xy, goal_xy, centers, radii) -> np.ndarray | None:
    """The corners (k, 2) m of the shortest path from ``start_xy`` to ``goal_xy`` that keeps
    out of the circles (``centers`` (m, 2) m, inflated ``radii`` (m,) m); empty when the
    straight line is free, ``None`` when no path exists. A circle that contains the start or
    the goal is shrunk to pass just inside it."""
    start = np.asarray(start_xy, dtype=float)
    goal = np.asarray(goal_xy, dtype=float)
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float)
    for end in (start, goal):
        radii = np.minimum(radii, 0.99 * np.linalg.norm(end - centers, axis=1))
    angle = 2.0 * np.pi * (np.arange(CORNERS) + 0.5) / CORNERS
    ring = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    corner_radius = radii * 1.02 / np.cos(np.pi / CORNERS)  # the polygon contains the circle
    corners = (centers[:, None, :] + corner_radius[:, None, None] * ring[None]).reshape(-1, 2)
    inside = np.linalg.norm(corners[:, None, :] - centers[None], axis=2) < radii[None]
    nodes = np.concatenate([start[None], goal[None], corners[~inside.any(axis=1)]])
    count = len(nodes)
    i, j = np.triu_indices(count, k=1)
    gap = _segment_clearance(nodes[i], nodes[j], centers) - radii[None]
    free = np.all(gap >= -1e-9, axis=1)
    if free[0]:  # the pair (start, goal) comes first
        return np.zeros((0, 2))
    length = np.linalg.norm(nodes[i] - nodes[j], axis=1)
    graph = np.zeros((count, count))
    graph[i[free], j[free]] = length[free]
    _, previous = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if previous[1] < 0:
        return None
    path = []
    k = previous[1]
    while k != 0:
        path.append(nodes[k])
        k = previous[k]
    return np.array(path[::-1]).reshape(-1, 2)


def route_with_margin(start_xy, goal_xy, centers, radii, margin) -> np.ndarray | None:
    """:func:`route_around` the circles grown by ``margin`` (m), or by the largest of
    :data:`INFLATION_SHARES` of it that leaves a path; ``None`` if even the bare circles
    leave none."""
    for share in INFLATION_SHARES:
        corners = route_around(start_xy, goal_xy, centers, np.asarray(radii) + share * margin)
        if corners is not None:
            return corners
    return None


def reroute(pp, ps, obs) -> None:
    """Insert the route around the observed cylinders from the desired centroid to the
    current goal into the planner state ``ps`` (as many corners as its capacity holds), and
    clear ``ps.replan``. ``pp`` are the planner's params, ``obs`` the packed observation."""
    ps.replan[0] = False
    centroid = ps.pos.mean(axis=0)
    index, count = int(ps.route_index[0]), int(ps.route_count[0])
    goal = ps.route[index] if index < count else obs.target
    swept = np.linalg.norm(obs.obstacle_velocity, axis=1) * pp.obstacle_horizon
    centers = obs.obstacle_center + 0.5 * pp.obstacle_horizon * obs.obstacle_velocity
    margin = pp.route_clearance + 0.5 * pp.obstacle_range
    corners = route_with_margin(
        centroid[:2], goal[:2], centers, obs.obstacle_radius + 0.5 * swept, margin
    )
    if corners is None or len(corners) == 0:
        return
    room = ps.route.shape[0] - count
    corners = corners[:room]
    legs = np.linalg.norm(np.diff(np.vstack([centroid[:2], corners, goal[:2]]), axis=0), axis=1)
    along = np.cumsum(legs)[:-1] / max(legs.sum(), 1e-12)
    heights = centroid[2] + along * (goal[2] - centroid[2])
    added = np.column_stack([corners, heights[: len(corners)]])
    ps.route[index + len(added) : count + len(added)] = ps.route[index:count].copy()
    ps.route[index : index + len(added)] = added
    ps.route_count[0] = count + len(added)
    ps.best_distance[0] = np.inf
    ps.since_progress[0] = 0
