"""Plane geometry for the metrics and figures: convex hulls and pairwise distances."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from tetherlift.jit import kernel


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull of (k, 2) points, counter-clockwise, as (h, 2) (scipy's Qhull); fewer
    than three distinct or collinear points are returned as they are, without repeats."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(pts) < 3:
        return pts
    try:
        return pts[ConvexHull(pts).vertices]
    except QhullError:  # collinear: the segment's two ends
        axis = pts[-1] - pts[0]
        order = np.argsort(pts @ axis)
        return pts[[order[0], order[-1]]]


def pair_distances(positions: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Distances of every UAV pair i < j over time: (K, n(n-1)/2) m from (K, n, 3), and the
    pairs."""
    n = positions.shape[1]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    i, j = np.array(pairs).T
    return np.linalg.norm(positions[:, i] - positions[:, j], axis=2), pairs


CHUNK_ELEMENTS = 2_000_000  # distances computed at once, bounding the memory of large teams


@kernel
def _pair_minima(positions, closest, pair_min):
    """Each sample's closest pair distance into ``closest`` (K,) and each pair's least
    distance over the samples into ``pair_min`` (n(n-1)/2,), pairs in np.triu_indices order,
    from (K, n, 3) positions: O(K n^2) time, no (K, n^2) memory."""
    samples, n = positions.shape[0], positions.shape[1]
    closest[:] = np.inf
    pair_min[:] = np.inf
    for k in range(samples):
        p = 0
        for i in range(n):
            for j in range(i + 1, n):
                dx = positions[k, i, 0] - positions[k, j, 0]
                dy = positions[k, i, 1] - positions[k, j, 1]
                dz = positions[k, i, 2] - positions[k, j, 2]
                d2 = dx * dx + dy * dy + dz * dz
                closest[k] = min(closest[k], d2)
                pair_min[p] = min(pair_min[p], d2)
                p += 1
    for k in range(samples):
        closest[k] = np.sqrt(closest[k])
    for p in range(pair_min.shape[0]):
        pair_min[p] = np.sqrt(pair_min[p])


def near_pairs(positions: np.ndarray, within_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The pairs that matter for separation, with their distances over time, in memory that
    grows with the pairs kept, not with all n(n-1)/2.

    From (K, n, 3) positions (m), keeps every pair that comes within ``within_m`` at some
    sample, and every pair that is the closest of some sample, so that the row minimum of
    the distances returned is the closest pair's distance at every sample. Returns
    ``(distances (K, P) m, pairs (P, 2) int, i < j)``.
    """
    positions = np.ascontiguousarray(positions, dtype=float)
    samples, n = positions.shape[:2]
    i, j = np.triu_indices(n, k=1)
    if samples == 0 or len(i) == 0:
        return np.zeros((samples, 0)), np.zeros((0, 2), dtype=np.int64)
    closest, pair_min = np.empty(samples), np.empty(len(i))
    _pair_minima(positions, closest, pair_min)
    keep = pair_min <= max(within_m, float(closest.max()))
    pairs = np.stack([i[keep], j[keep]], axis=1)
    distances = np.linalg.norm(positions[:, pairs[:, 0]] - positions[:, pairs[:, 1]], axis=2)
    return distances, pairs


def pair_distance_percentiles(positions: np.ndarray, q: list[float]) -> np.ndarray:
    """Percentiles ``q`` (%) over all pairs of each sample's distances: (len(q), K) m from
    (K, n, 3), computed a block of samples at a time."""
    samples, n = positions.shape[:2]
    pairs = n * (n - 1) // 2
    block = max(1, CHUNK_ELEMENTS // max(pairs, 1))
    out = np.empty((len(q), samples))
    i, j = np.triu_indices(n, k=1)
    for start in range(0, samples, block):
        rows = positions[start : start + block]
        d = np.linalg.norm(rows[:, i] - rows[:, j], axis=2)
        out[:, start : start + block] = np.percentile(d, q, axis=1)
    return out


def inside_hulls(points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Whether each ``query[k]`` (K, 2) lies inside the convex hull of ``points[k]`` (K, n, 2),
    vectorised over k: a point is inside exactly when the bearings to the points leave no
    angular gap wider than pi."""
    d = points - query[:, None, :]
    bearing = np.sort(np.arctan2(d[..., 1], d[..., 0]), axis=1)
    gaps = np.diff(bearing, axis=1, append=bearing[:, :1] + 2.0 * np.pi)
    return gaps.max(axis=1) <= np.pi + 1e-12
