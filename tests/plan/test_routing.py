"""Routes round the cylinders: shortest, clear of every circle, and found even where the
full margin closes the way the team came in."""

import itertools

import numpy as np

from tetherlift.plan.routing import route_around, route_with_margin
from tetherlift.sim.obstacles import segment_point_distance_2d


def path_length(start, corners, goal):
    points = np.vstack([start, corners, goal])
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def clearance(start, corners, goal, centers, radii):
    points = np.vstack([start, corners, goal])
    gaps = [
        segment_point_distance_2d(*a, *b, *c) - r
        for a, b in itertools.pairwise(points)
        for c, r in zip(centers, radii, strict=True)
    ]
    return min(gaps)


def test_a_free_line_needs_no_corner_and_a_circle_is_rounded_near_the_tangent_path():
    start, goal = np.array([-5.0, 0.0]), np.array([5.0, 0.0])
    assert route_around(start, goal, np.array([[0.0, 3.0]]), np.array([1.0])).shape == (0, 2)
    centers, radii = np.array([[0.0, 0.0]]), np.array([1.0])
    corners = route_around(start, goal, centers, radii)
    # the shortest path: two tangents of sqrt(24) and the arc between them
    tangent_path = 2.0 * np.sqrt(24.0) + (np.pi - 2.0 * np.arccos(1.0 / 5.0))
    length = path_length(start, corners, goal)
    assert tangent_path <= length < 1.03 * tangent_path
    assert clearance(start, corners, goal, centers, radii) >= -1e-9


def cup():
    """Seven circles of radius 0.5 on an arc of radius 2.5 about the origin, open towards
    -x, with the team at the origin and its goal beyond the cup at (+8, 0)."""
    angles = np.linspace(-0.75 * np.pi, 0.75 * np.pi, 7)
    centers = 2.5 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return centers, np.full(7, 0.5)


def test_a_cup_whose_mouth_the_full_margin_closes_is_left_on_a_smaller_margin():
    centers, radii = cup()
    start, goal = np.zeros(2), np.array([8.0, 0.0])
    mouth = np.linalg.norm(centers[0] - centers[-1]) - 2 * 0.5  # 2.54 m between surfaces
    margin = 0.7 * mouth  # grown by it, the end circles overlap and close the mouth
    assert route_around(start, goal, centers, radii + margin) is None
    corners = route_with_margin(start, goal, centers, radii, margin)
    assert corners is not None and len(corners) > 0
    # out through the mouth (x < -1.5 first), round the cup, and clear of the bare circles
    assert corners[0][0] < -1.5
    assert clearance(start, corners, goal, centers, radii) > 0.0


def test_no_path_through_a_closed_ring_is_none():
    angles = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    centers = 2.5 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    radii = np.full(12, 0.8)
    assert route_with_margin(np.zeros(2), np.array([8.0, 0.0]), centers, radii, 1.0) is None
