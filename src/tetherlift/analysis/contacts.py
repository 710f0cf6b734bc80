"""Clearances of the whole tethered system to the cylinders, and its contact episodes.

The cylinders are vertical and unbounded in height, so every clearance is measured in the xy
plane (m, negative when intersecting):

* ``uav_obstacle`` (K, n, m): UAV body (a disc of ``body_radius``) to cylinder surface;
* ``cable_obstacle`` (K, n, m): cable i, the segment from UAV i to the payload (a slack
  cable hangs in the vertical plane through its ends, so its xy trace is the same
  segment), to cylinder surface;
* ``payload_obstacle`` (K, m): the payload (a point mass) to cylinder surface;
* ``uav_uav`` (K, n(n-1)/2): the gap between two UAV bodies.

An episode is a contact of one pair (a body and a cylinder, or two bodies) from the sample
it starts to the sample it ends; :func:`contact_episodes` counts them per kind.
"""

from __future__ import annotations

import numpy as np

from tetherlift.analysis.geometry import inside_hulls, pair_distances
from tetherlift.loop import RunLog
from tetherlift.scenarios.config import Scenario

KINDS = ("uav_obstacle", "uav_uav", "cable_obstacle", "payload_obstacle")


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance (m) from points ``p`` to segments ``a``-``b`` in the plane, broadcast over
    the leading axes (each of shape (..., 2))."""
    ab = b - a
    length2 = np.sum(ab * ab, axis=-1)
    s = np.sum((p - a) * ab, axis=-1) / np.where(length2 > 0.0, length2, 1.0)
    s = np.clip(np.where(length2 > 0.0, s, 0.0), 0.0, 1.0)
    return np.linalg.norm(a + s[..., None] * ab - p, axis=-1)


def system_clearances(log: RunLog, scenario: Scenario) -> dict[str, np.ndarray]:
    """Every clearance of the module docstring, keyed by kind."""
    uav = log.uav_pos[:, :, None, :2]  # (K, n, 1, 2)
    payload = log.payload_pos[:, None, None, :2]  # (K, 1, 1, 2)
    centre = log.obstacle_center[:, None, :, :]  # (K, 1, m, 2)
    radius = np.array([o.radius for o in scenario.obstacles], dtype=float)
    body = scenario.uav.body_radius
    separation, _ = pair_distances(log.uav_pos)
    return {
        "uav_obstacle": np.linalg.norm(uav - centre, axis=-1) - radius - body,
        "uav_uav": separation - 2.0 * body,
        "cable_obstacle": segment_point_distance(uav, payload, centre) - radius,
        "payload_obstacle": np.linalg.norm(payload[:, 0] - centre[:, 0], axis=-1) - radius,
    }


def _episodes(contact: np.ndarray) -> int:
    """How many times a column of a (K, ...) boolean array turns True (a True first sample
    counts)."""
    f = contact.reshape(contact.shape[0], -1)
    if f.shape[0] == 0:
        return 0
    return int(f[0].sum() + np.sum(f[1:] & ~f[:-1]))


def contact_episodes(clearances: dict[str, np.ndarray]) -> dict[str, int]:
    """Contact episodes (clearance below zero) of each kind."""
    return {kind: _episodes(clearances[kind] < 0.0) for kind in KINDS}


def obstacle_in_polygon(log: RunLog) -> np.ndarray:
    """(K,) bool: some cylinder's centre lies inside the UAVs' xy convex polygon."""
    m = log.obstacle_center.shape[1]
    inside = np.zeros(len(log.time), dtype=bool)
    for k in range(m):
        inside |= inside_hulls(log.uav_pos[:, :, :2], log.obstacle_center[:, k])
    return inside
