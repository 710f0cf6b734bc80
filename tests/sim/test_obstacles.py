"""Obstacle motion and the clearance and intersection reports, against hand computations."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import ring
from tetherlift.sim import Cables, Cylinder, Payload, Simulator, UavTeam


def test_moving_cylinders_and_reports():
    uavs = ring(3, 1.5, 6.0)
    obstacles = [
        Cylinder.build([5.0, 0.0], 1.0),  # static
        Cylinder.build([0.0, 10.0], 0.5, velocity=[0.0, -2.0]),  # constant velocity
        Cylinder.build(None, 0.2, waypoints=[[0, 0], [4, 0], [4, 4]], times=[1.0, 2.0, 4.0]),
    ]
    sim = Simulator(
        UavTeam.build(3, body_radius=0.25),
        Payload(1.0),
        Cables.build([3.0] * 3),
        uav_positions=uavs,
        obstacles=obstacles,
    )
    s = sim.state
    assert s.payload_hits.tolist() == [False, False, True]  # payload at the origin
    np.testing.assert_allclose(s.uav_clearance[0, 0], 3.5 - 1.0 - 0.25)
    # every cable segment runs from the origin, inside obstacle 2 of radius 0.2
    assert s.cable_hits[:, 2].all() and not s.cable_hits[:, :2].any()
    for _ in range(3000):  # hold still for 3 s with the weight carried by external forces
        s = sim.step(np.zeros(3), None, np.c_[np.zeros((3, 2)), np.full(3, 4.0 * 9.81 + 9.81 / 3)])
    np.testing.assert_allclose(s.obstacle_center[0], [5.0, 0.0])
    np.testing.assert_allclose(s.obstacle_center[1], [0.0, 10.0 - 2.0 * 3.0], atol=1e-9)
    np.testing.assert_allclose(s.obstacle_center[2], [4.0, 2.0], atol=1e-9)  # halfway up leg 2
    d = np.linalg.norm(s.uav_pos[:, :2] - s.obstacle_center[1], axis=1)
    np.testing.assert_allclose(s.uav_clearance[:, 1], d - 0.5 - 0.25, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    size=st.tuples(*[st.floats(0.05, 3.0)] * 3),
    rotation=st.tuples(*[st.floats(-np.pi, np.pi)] * 3),
    point=st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)),
)
def test_a_boxs_outline_from_above_against_its_corners_convex_hull(size, rotation, point):
    """box_gap_xy against an independent form: the convex hull of the 8 corners' shadows
    (scipy), its distance the least to the hull's edges, negative inside."""
    from scipy.spatial import ConvexHull, Delaunay
    from scipy.spatial.transform import Rotation

    from tetherlift.sim.obstacles import box_gap_xy
    from tetherlift.sim.params import box_corners

    pos, turn = np.array([0.3, -0.2, 1.0]), Rotation.from_euler("xyz", rotation).as_matrix()
    corners = box_corners(np.array(size))
    shadow = (pos + corners @ turn.T)[:, :2]
    hull = ConvexHull(shadow)
    p = np.array(point)
    edges = shadow[hull.vertices], np.roll(shadow[hull.vertices], -1, axis=0)
    u = edges[1] - edges[0]
    s = np.clip(np.sum((p - edges[0]) * u, axis=1) / np.sum(u * u, axis=1), 0.0, 1.0)
    distance = np.min(np.linalg.norm(edges[0] + s[:, None] * u - p, axis=1))
    inside = Delaunay(shadow[hull.vertices]).find_simplex(p) >= 0
    expected = -distance if inside else distance
    assert box_gap_xy(pos, turn, corners, *p) == pytest.approx(expected, abs=1e-9)


def test_a_cylinder_under_a_rigid_plates_edge_is_reported_though_far_from_its_centre():
    """The simulator's per-step payload report (what the environments' reward counts) reads
    a rigid payload's outline: a cylinder 1.2 m from the centre of a plate 3 m long is under
    it; for a point mass it is clear."""
    from tetherlift.sim import RigidPayload

    uavs = np.array([[1.5, 0.5, 4.0], [-1.5, 0.5, 4.0], [-1.5, -0.5, 4.0], [1.5, -0.5, 4.0]])
    attach = np.array([[1.4, 0.4, 0.05], [-1.4, 0.4, 0.05], [-1.4, -0.4, 0.05], [1.4, -0.4, 0.05]])
    cylinder = [Cylinder.build([1.2, 0.0], 0.1)]
    for payload, hit in ((RigidPayload(2.0, attach, (3.0, 1.0, 0.1)), True), (Payload(2.0), False)):
        sim = Simulator(
            UavTeam.build(4, body_radius=0.2),
            payload,
            Cables.build([2.0] * 4),
            uav_positions=uavs,
            obstacles=cylinder,
        )
        assert sim.state.payload_hits.tolist() == [hit]
