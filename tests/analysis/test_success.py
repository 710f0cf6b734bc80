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
