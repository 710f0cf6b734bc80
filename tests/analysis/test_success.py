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
