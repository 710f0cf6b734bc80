"""One rule for a mission's success, shared by the campaign, its report and compare: a
completed mission whose outcome is reached or landed_safely; a table from before outcomes
by its target and contacts."""

import pytest

from tetherlift.analysis.metrics import mission_succeeded


@pytest.mark.parametrize(
    ("metrics", "succeeded"),
    [
        ({"completed": True, "outcome": "reached"}, True),
        ({"completed": True, "outcome": "landed_safely", "reached_target": False}, True),
        ({"completed": True, "outcome": "failed", "reached_target": True}, False),
        ({"completed": False, "outcome": "reached"}, False),
        ({"completed": True, "reached_target": True, "collisions": 0}, True),
        ({"completed": True, "outcome": None, "reached_target": True, "collisions": 2}, False),
    ],
)
def test_a_mission_succeeds_by_its_outcome(metrics, succeeded):
    assert mission_succeeded(metrics) is succeeded


def test_a_payload_rests_on_the_floor_by_its_lowest_point_and_its_weight():
    """A 1 m thick box lying flat has its centre 0.5 m up and rests; the same box hanging
    8 cm above the floor, or tilted 30 degrees about x with its lowest corner there, does not,
    nor one just above the floor with its 10 kg on the cables; a point mass rests by its own
    height."""
    from types import SimpleNamespace

    import numpy as np

    from tetherlift.analysis.metrics import REST_HEIGHT_M, rests_on_floor
    from tetherlift.vehicles import GRAVITY_M_S2

    def rests(z, quat=(1.0, 0.0, 0.0, 0.0), model="rigid", speed=0.0, lifted=0.0):
        pull = lifted * 10.0 * GRAVITY_M_S2 / 4.0  # N up on each of four cables
        log = SimpleNamespace(
            time=np.array([60.0]),
            payload_pos=np.array([[0.0, 0.0, z]]),
            payload_vel=np.array([[speed, 0.0, 0.0]]),
            payload_quat=np.array([quat]),
            tension=np.tile([0.0, 0.0, pull], (1, 4, 1)),
        )
        scenario = SimpleNamespace(
            payload=SimpleNamespace(model=model, size=(2.0, 2.0, 1.0), mass=10.0),
            faults=SimpleNamespace(payload_mass=[]),
            ground=SimpleNamespace(height=0.0),
            settle_speed=0.05,
        )
        return rests_on_floor(log, scenario)

    assert rests(0.5) and rests(0.5 + REST_HEIGHT_M - 1e-6) and rests(0.5, lifted=0.49)
    assert not rests(0.58) and not rests(0.5, speed=0.1)
    assert not rests(0.5 + REST_HEIGHT_M / 2, lifted=1.0)
    half = np.radians(15.0)  # 30 degrees about x: the lowest corner 1 sin 30 + 0.5 cos 30 down
    tilted = (np.cos(half), np.sin(half), 0.0, 0.0)
    drop = np.sin(np.radians(30.0)) + 0.5 * np.cos(np.radians(30.0))
    assert rests(drop + 0.01, tilted) and not rests(drop + 0.08, tilted)
    assert rests(0.01, model="point") and not rests(0.5, model="point")


def test_a_set_down_is_judged_by_its_touchdown_speed_and_by_contacts_with_the_crew():
    """The touchdown is the first sample after the call with the payload within
    REST_HEIGHT_M of the floor, its speed the fastest of the 0.1 s up to it; a set-down
    faster than TOUCHDOWN_SPEED_MAX_M_S is not safe. A dead UAV hitting a crew UAV counts
    against the crew; two lost UAVs meeting, or a lost UAV's cylinder, do not."""
    from types import SimpleNamespace

    import numpy as np

    from tetherlift.analysis.metrics import (
        REST_HEIGHT_M,
        TOUCHDOWN_SPEED_MAX_M_S,
        crew_contacts,
        touchdown,
    )

    t = np.arange(0.0, 4.0, 0.01)
    descent = 0.3  # m/s, from 1 m; on the floor from 10/3 s
    z = np.maximum(1.0 - descent * t, 0.0)
    vz = np.where(z > 0.0, -descent, 0.0)
    vel = np.column_stack([np.zeros_like(t), np.zeros_like(t), vz])
    log = SimpleNamespace(time=t, payload_pos=np.column_stack([0 * t, 0 * t, z]), payload_vel=vel)
    scenario = SimpleNamespace(
        payload=SimpleNamespace(model="point"), ground=SimpleNamespace(height=0.0)
    )
    landing = touchdown(log, scenario, after_s=1.0)
    first_low = t[np.argmax(z <= REST_HEIGHT_M)]
    assert landing["touchdown_at_s"] == first_low
    assert landing["touchdown_speed_m_s"] == pytest.approx(descent)
    assert descent <= TOUCHDOWN_SPEED_MAX_M_S
    assert touchdown(log, scenario, after_s=None)["touchdown_at_s"] is None
    fast = SimpleNamespace(time=t, payload_pos=log.payload_pos, payload_vel=vel * 3.0)
    assert touchdown(fast, scenario, 1.0)["touchdown_speed_m_s"] > TOUCHDOWN_SPEED_MAX_M_S

    k, far, hit = len(t), np.full((len(t), 3), 1.0), np.full((len(t), 3), 1.0)
    hit[100:110, 0] = -0.1  # pair (0, 1): the lost UAV 0 falls onto crew UAV 1
    clearances = {
        "uav_uav": hit,
        "uav_uav_pairs": np.array([[0, 1], [0, 2], [1, 2]]),
        "uav_obstacle": np.ones((k, 3)),
        "cable_obstacle": np.ones((k, 3)),
        "payload_obstacle": np.ones((k, 1)),
    }
    assert crew_contacts(clearances, np.array([0])) == 1
    assert crew_contacts(clearances, np.array([0, 1])) == 0  # both lost
    lost_on_cylinder = {**clearances, "uav_uav": far, "uav_obstacle": hit}
    assert crew_contacts(lost_on_cylinder, np.array([0])) == 0
    assert crew_contacts(lost_on_cylinder, np.array([2])) == 1  # crew UAV 0 on a cylinder
