"""Obstacle motion and the clearance and intersection reports, against hand computations."""

import numpy as np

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
