"""The payload the team estimates from its tension vectors is where an independent static
solution hangs it."""

import numpy as np
import pytest
from scipy.optimize import nnls

from tests.sim.test_statics import CASES, lowest_point_reference
from tetherlift.plan.footprint import estimate_payload
from tetherlift.vehicles import GRAVITY_M_S2


def static_tensions(uavs, lengths, mass_kg):
    """The hanging point (lowest point in every cable's ball) and the tension vectors (n, 3)
    N of the cables at their length, by NNLS on their directions; slack ones carry zero."""
    point = lowest_point_reference(uavs, lengths)
    direction = uavs - point
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    at_length = np.abs(np.linalg.norm(uavs - point, axis=1) - lengths) < 1e-7
    magnitude = np.zeros(len(lengths))
    magnitude[at_length], _ = nnls(
        direction[at_length].T, np.array([0.0, 0.0, mass_kg * GRAVITY_M_S2])
    )
    return point, magnitude[:, None] * direction


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_tension_lines_meet_at_the_static_payload(case):
    uavs, lengths, mass = CASES[case]
    uavs, lengths = np.asarray(uavs, float), np.asarray(lengths, float)
    point, tension = static_tensions(uavs, lengths, mass)
    out = np.zeros(3)
    weight = estimate_payload(uavs, tension, 1.0, out)
    assert weight == pytest.approx(np.linalg.norm(tension, axis=1).sum())
    # the prior's pull (1e-3 of the weight) is the only bias; near-vertical cables leave the
    # height weakly determined, so it shows there: 0.1-0.2 % of a cable (6-11 mm) here
    assert np.linalg.norm(out - point) < 0.003 * lengths.max()


def test_slack_cables_say_nothing_and_no_tension_leaves_the_estimate_alone():
    uavs, lengths, mass = CASES["n6-uneven"]
    uavs, lengths = np.asarray(uavs, float), np.asarray(lengths, float)
    point, tension = static_tensions(uavs, lengths, mass)
    assert np.sum(np.linalg.norm(tension, axis=1) > 0.0) < len(lengths)  # some are slack
    out = np.zeros(3)
    estimate_payload(uavs, tension, 1.0, out)
    assert np.linalg.norm(out - point) < 0.003 * lengths.max()
    held = np.array([1.0, 2.0, 3.0])
    assert estimate_payload(uavs, np.zeros_like(tension), 1.0, held) == 0.0
    assert held.tolist() == [1.0, 2.0, 3.0]
