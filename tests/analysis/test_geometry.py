"""Hull and point-in-hull geometry of the metrics, against scipy's independent versions."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, Delaunay

from tetherlift.analysis.geometry import (
    convex_hull,
    inside_hulls,
    near_pairs,
    pair_distance_percentiles,
    pair_distances,
)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 9))
def test_hull_and_inside_test_agree_with_scipy(seed, n):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-5.0, 5.0, (n, 2))
    hull = convex_hull(points)
    edges = np.roll(hull, -1, axis=0) - hull
    to_points = points[None, :, :] - hull[:, None, :]
    cross = edges[:, None, 0] * to_points[..., 1] - edges[:, None, 1] * to_points[..., 0]
    assert np.all(cross >= -1e-9)  # counter-clockwise, every point on or left of every edge
    assert len(hull) == len(ConvexHull(points).vertices)
    queries = rng.uniform(-6.0, 6.0, (200, 2))
    expected = Delaunay(points).find_simplex(queries) >= 0
    got = inside_hulls(np.broadcast_to(points, (200, n, 2)), queries)
    assert np.array_equal(got, expected)


def test_hull_of_collinear_points_is_their_two_ends():
    hull = convex_hull(np.array([[0.0, 0.0], [2.0, 2.0], [1.0, 1.0], [2.0, 2.0]]))
    assert np.array_equal(hull, [[0.0, 0.0], [2.0, 2.0]])


def test_pair_distances():
    p = np.array([[[0.0, 0, 0], [3, 4, 0], [0, 0, 2]]])
    d, pairs = pair_distances(p)
    assert pairs == [(0, 1), (0, 2), (1, 2)]
    assert np.allclose(d[0], [5.0, 2.0, np.sqrt(29.0)])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 12), st.floats(0.0, 3.0))
def test_near_pairs_keep_every_close_pair_and_each_samples_closest(seed, n, within):
    positions = np.random.default_rng(seed).uniform(-3.0, 3.0, (7, n, 3))
    dense, pairs = pair_distances(positions)
    near, kept = near_pairs(positions, within)
    assert np.allclose(near.min(axis=1), dense.min(axis=1))
    close = {pairs[p] for p in np.flatnonzero(dense.min(axis=0) <= within)}
    assert close <= {tuple(p) for p in kept}
    columns = [pairs.index(tuple(p)) for p in kept]
    assert np.allclose(near, dense[:, columns])


def test_pair_distance_percentiles_match_the_dense_distances():
    positions = np.random.default_rng(3).uniform(-3.0, 3.0, (9, 30, 3))
    dense, _ = pair_distances(positions)
    q = [0, 10, 50, 90, 100]
    assert np.allclose(pair_distance_percentiles(positions, q), np.percentile(dense, q, axis=1))
