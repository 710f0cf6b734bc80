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


def pair_distances(positions: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Distances of every UAV pair i < j over time: (K, n(n-1)/2) m from (K, n, 3), and the
    pairs."""
    n = positions.shape[1]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    i, j = np.array(pairs).T
    return np.linalg.norm(positions[:, i] - positions[:, j], axis=2), pairs


def inside_hulls(points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Whether each ``query[k]`` (K, 2) lies inside the convex hull of ``points[k]`` (K, n, 2),
    vectorised over k: a point is inside exactly when the bearings to the points leave no
    angular gap wider than pi."""
    d = points - query[:, None, :]
    bearing = np.sort(np.arctan2(d[..., 1], d[..., 0]), axis=1)
    gaps = np.diff(bearing, axis=1, append=bearing[:, :1] + 2.0 * np.pi)
    return gaps.max(axis=1) <= np.pi + 1e-12
