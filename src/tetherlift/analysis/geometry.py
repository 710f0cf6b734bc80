"""Plane geometry for the metrics and figures: convex hulls and pairwise distances."""

from __future__ import annotations

import numpy as np


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull of (k, 2) points, counter-clockwise, as (h, 2) (Andrew's chain)."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def inside_convex(hull: np.ndarray, point: np.ndarray) -> bool:
    """Whether ``point`` (2,) lies inside (or on) the counter-clockwise convex ``hull``."""
    if len(hull) < 3:
        return False
    edge = np.roll(hull, -1, axis=0) - hull
    to_point = np.asarray(point) - hull
    return bool(np.all(edge[:, 0] * to_point[:, 1] - edge[:, 1] * to_point[:, 0] >= -1e-12))


def pair_distances(positions: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Distances of every UAV pair i < j over time: (K, n(n-1)/2) m from (K, n, 3), and the
    pairs."""
    n = positions.shape[1]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    i, j = np.array(pairs).T
    return np.linalg.norm(positions[:, i] - positions[:, j], axis=2), pairs
