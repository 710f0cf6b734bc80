"""Hull and point-in-hull geometry of the metrics, against scipy's independent versions."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, Delaunay

from tetherlift.analysis.geometry import convex_hull, inside_hulls, pair_distances


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 9))
def test_hull_and_inside_test_agree_with_scipy(seed, n):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-5.0, 5.0, (n, 2))
    hull = convex_hull(points)
    reference = points[ConvexHull(points).vertices]
    assert {tuple(p) for p in np.round(hull, 12)} == {tuple(p) for p in np.round(reference, 12)}
    queries = rng.uniform(-6.0, 6.0, (200, 2))
    expected = Delaunay(points).find_simplex(queries) >= 0
    got = inside_hulls(np.broadcast_to(points, (200, n, 2)), queries)
    assert np.array_equal(got, expected)


def test_pair_distances():
    p = np.array([[[0.0, 0, 0], [3, 4, 0], [0, 0, 2]]])
    d, pairs = pair_distances(p)
    assert pairs == [(0, 1), (0, 2), (1, 2)]
    assert np.allclose(d[0], [5.0, 2.0, np.sqrt(29.0)])
