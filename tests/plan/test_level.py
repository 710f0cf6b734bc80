"""Keeping a rigid payload level (``planner.keep_level``): three UAVs hover with a plate tied
at unequal distances from its centre. The paper's F1 evens the tensions, which tilts the
plate; keeping level holds the UAVs' heights in the formation and the plate near level."""

import numpy as np
import pytest

from tests.conftest import PAPER_UAVS
from tetherlift.analysis.metrics import payload_tilt_deg
from tetherlift.contracts import make_observation_arrays
from tetherlift.plan.gains import LEVEL_TOLERANCE, PlannerGains
from tetherlift.plan.planner import FormationPlanner
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.vehicles import UavTeam

SECONDS = 20.0


def hover(keep_level: bool):
    """Generated seed 49 (a field team of three under a 3.7 m plate), hovering where it
    starts, with no cylinder."""
    mission = random_scenario(49, payload="rigid")
    start = np.array(mission.uavs)
    planner = mission.planner.model_copy(update={"keep_level": keep_level})
    hovering = mission.model_copy(
        update={
            "target": [*start[:, :2].mean(axis=0), float(start[:, 2].mean())],
            "obstacles": [],
            "duration": SECONDS,
            "planner": planner,
        }
    )
    return start, fly(hovering).log


@pytest.fixture(scope="module")
def flights():
    return {keep: hover(keep) for keep in (False, True)}


def test_evening_the_tensions_tilts_the_plate_and_keeping_level_does_not(flights):
    _, paper = flights[False]
    _, level = flights[True]
    assert payload_tilt_deg(paper)[-1] > 20.0  # F1's equal tensions
    assert payload_tilt_deg(level).max() < 5.0


def test_keeping_level_holds_the_heights_in_the_formation_within_its_band(flights):
    start, log = flights[True]
    offsets = start[:, 2] - start[:, 2].mean()
    z = log.uav_pos[:, :, 2]
    change = np.abs(z - z.mean(axis=1, keepdims=True) - offsets)
    radius = np.sqrt(np.mean(np.sum((start[:, :2] - start[:, :2].mean(axis=0)) ** 2, axis=1)))
    assert change.max() < 2.0 * LEVEL_TOLERANCE * radius
    assert log.taut[-1].all()  # no cable left slack


def feed(keep_level: bool, tension, seconds: float):
    """The paper team's planner fed the same ``tension`` (4, 3) N for ``seconds``, its UAVs
    at their desired positions; returns the planner."""
    from tetherlift.observation import Observation

    planner = FormationPlanner(
        UavTeam.build(4, mass=4.0), PAPER_UAVS, PlannerGains(keep_level=keep_level)
    )
    arrays = make_observation_arrays(4, 0)
    arrays.uav_pos[:] = PAPER_UAVS
    arrays.target[:] = PAPER_UAVS.mean(axis=0)
    for _ in range(max(1, round(seconds / 1e-3))):
        ref = planner.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
        arrays.uav_pos[:] = ref.pos
    return planner


def test_a_slack_cable_creeps_taut_but_keeping_level_stops_it_past_its_band():
    """A cable that stays slack (it never tightens here; the others carry 50 N) keeps its
    UAV climbing under the paper's F1; keeping level, the spring holds it within two
    tolerances of the others."""
    tension = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 50.0], [0.0, 0.0, 50.0], [0.0, 0.0, 50.0]])
    rises = {}
    for keep in (False, True):
        planner = feed(keep, tension, 30.0)
        rise = planner.reference.pos[:, 2] - PAPER_UAVS[:, 2]
        rises[keep] = rise[0] - rise[1:].mean()
    assert rises[False] > 3.0  # metres, and still climbing
    tolerance = feed(True, tension, 0.0).gains.level_tolerance_m
    assert 0.5 * tolerance < rises[True] < 2.0 * tolerance


def test_keeping_level_f1_leaves_a_steady_imbalance_alone():
    """Unequal taut cables, steady: the paper's F1 evens them, keeping level moves no UAV."""
    tension = np.array([[0.0, 0.0, 20.0], [0.0, 0.0, 35.0], [0.0, 0.0, 50.0], [0.0, 0.0, 65.0]])
    assert np.abs(feed(True, tension, 2.0).state.force1).max() < 1e-9
    assert np.abs(feed(False, tension, 0.0).state.force1).max() > 1.0  # newtons
