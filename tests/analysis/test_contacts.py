"""Every part of the tethered system is checked against the cylinders: a cylinder that passes
between two UAVs cuts a cable and sits inside the polygon while no UAV body touches it."""

from types import SimpleNamespace

import numpy as np

from tetherlift.analysis.contacts import (
    contact_episodes,
    contact_events,
    obstacle_in_polygon,
    system_clearances,
)
from tetherlift.sim.obstacles import segment_point_distance_2d


def test_segment_point_distance_against_hand_values():
    a, b = np.array([0.0, 0.0]), np.array([4.0, 0.0])
    for p, d in (([2.0, 3.0], 3.0), ([-3.0, 4.0], 5.0), ([7.0, -4.0], 5.0)):
        assert segment_point_distance_2d(*a, *b, *p) == d


def test_a_cylinder_between_the_uavs_and_one_through_a_cable_are_both_seen():
    # Four UAVs on a 4 m square, the payload below the centre; a 0.3 m cylinder drives in
    # along y = 0 to (1, 0), between the cables, and out again.
    uavs = np.array([[2.0, 2.0, 5.0], [-2.0, 2.0, 5.0], [-2.0, -2.0, 5.0], [2.0, -2.0, 5.0]])
    path = np.concatenate([np.linspace(6.0, 1.0, 6), np.linspace(1.0, 6.0, 6)])
    k = len(path)
    log = SimpleNamespace(
        time=np.arange(k) * 0.1,
        uav_pos=np.repeat(uavs[None], k, axis=0),
        payload_pos=np.zeros((k, 3)),
        cable_anchor=np.zeros((k, len(uavs), 3)),  # a point mass holds every cable
        obstacle_center=np.stack([path, np.zeros(k)], axis=1)[:, None, :],
        cable_cut=np.zeros((k, len(uavs)), dtype=bool),
    )
    scenario = SimpleNamespace(
        obstacles=[SimpleNamespace(radius=0.3)],
        airframe_array=lambda name: np.full(len(uavs), 0.2),
        payload=SimpleNamespace(model="point"),
    )
    clearance = system_clearances(log, scenario)
    row = int(np.argmin(path))
    # at (1, 0) it is 1/sqrt(2) m from cables 1 and 4 (the diagonals to (2, +-2)), less 0.3
    np.testing.assert_allclose(clearance["cable_obstacle"][row, [0, 3], 0], 0.5**0.5 - 0.3)
    assert sum(contact_episodes(clearance).values()) == 0
    inside = obstacle_in_polygon(log)
    assert inside[row] and not inside[0]  # inside the polygon, touching nothing
    # along the diagonal y = x instead: through cable 1 (one episode) and past UAV 1's body
    # at (2, 2) twice, on the way in and out; the payload at the origin stays clear
    log.obstacle_center[:, 0, 1] = path
    episodes = contact_episodes(system_clearances(log, scenario))
    assert episodes == {
        "uav_obstacle": 2,
        "uav_uav": 0,
        "cable_obstacle": 1,
        "payload_obstacle": 0,
    }

    # each contact says where: UAV 1's centre, and on cable 1 (from (2, 2) to the origin)
    # the point nearest the cylinder's axis, which is the axis itself
    firsts = [e for e in contact_events(log, scenario) if e.first]
    assert [e.kind for e in firsts] == ["uav_obstacle", "uav_obstacle", "cable_obstacle"]
    assert firsts[0].xy == (2.0, 2.0)
    cables = [e for e in contact_events(log, scenario) if e.kind == "cable_obstacle"]
    in_contact = system_clearances(log, scenario)["cable_obstacle"] < 0.0
    assert len(cables) == np.sum(in_contact) > 2
    for event in cables:  # the axis runs along the cable, so the nearest point is on it
        np.testing.assert_allclose(event.xy, log.obstacle_center[event.sample, 0])


def test_a_rigid_payloads_clearance_is_its_outlines_and_its_cables_run_to_their_anchors():
    """A 4 m beam along x, level at the origin, turned 90 degrees about z at the second
    sample: a cylinder beside its end is 0.1 m clear (a point mass would be 1.3 m), one over
    its middle is inside it; each cable runs from its UAV to its own corner."""
    from tetherlift.analysis.contacts import payload_clearance

    quarter = np.array([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])
    log = SimpleNamespace(
        payload_pos=np.zeros((2, 3)),
        payload_quat=np.array([[1.0, 0.0, 0.0, 0.0], quarter]),
        obstacle_center=np.array([[[1.5, 0.5], [1.0, 0.0]], [[1.5, 0.5], [1.0, 0.0]]]),
    )
    scenario = SimpleNamespace(payload=SimpleNamespace(model="rigid", size=(4.0, 0.2, 0.2)))
    gap = payload_clearance(log, scenario, np.array([0.3, 0.3]))
    np.testing.assert_allclose(gap[0], [0.5 - 0.1 - 0.3, -(0.1 + 0.3)], atol=1e-12)
    # turned along y: the first is 1.5 - 0.1 m off its side, the second 1 - 0.1 m
    np.testing.assert_allclose(gap[1], [1.4 - 0.3, 0.9 - 0.3], atol=1e-12)
