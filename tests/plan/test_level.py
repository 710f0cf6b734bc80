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


def creep(keep_level: bool, seconds: float = 30.0):
    """The paper team's planner fed the same tensions for ``seconds`` (cable 1 slack, the
    others carrying 50 N), its UAVs at their desired positions: the desired heights of
    UAV 1 and of the others' mean, m, at the end, from the start's."""
    from tetherlift.observation import Observation

    team = UavTeam.build(4, mass=4.0)
    planner = FormationPlanner(team, PAPER_UAVS, PlannerGains(keep_level=keep_level))
    arrays = make_observation_arrays(4, 0)
    arrays.uav_pos[:] = PAPER_UAVS
    arrays.target[:] = PAPER_UAVS.mean(axis=0)
    tension = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 50.0], [0.0, 0.0, 50.0], [0.0, 0.0, 50.0]])
    for _ in range(round(seconds / 1e-3)):
        ref = planner.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
        arrays.uav_pos[:] = ref.pos
    rise = ref.pos[:, 2] - PAPER_UAVS[:, 2]
    return rise[0], rise[1:].mean(), planner.gains


def test_a_slack_cable_creeps_taut_but_keeping_level_stops_it_past_its_band():
    """A cable that stays slack (it never tightens here) keeps its UAV climbing under the
    paper's F1; keeping level, the spring holds it within two tolerances of the others."""
    paper_rise, paper_others, _ = creep(False)
    rise, others, gains = creep(True)
    assert paper_rise - paper_others > 3.0  # metres, and still climbing
    assert 0.5 * gains.level_tolerance_m < rise - others < 2.0 * gains.level_tolerance_m


def test_keeping_level_f1_leaves_a_steady_imbalance_alone():
    """The three carrying cables' steady imbalance (none here) and the slack one's creep
    aside, keeping level does not even the shares: unequal taut cables move no UAV."""
    from tetherlift.observation import Observation

    team = UavTeam.build(4, mass=4.0)
    planner = FormationPlanner(team, PAPER_UAVS, PlannerGains(keep_level=True))
    arrays = make_observation_arrays(4, 0)
    arrays.uav_pos[:] = PAPER_UAVS
    arrays.target[:] = PAPER_UAVS.mean(axis=0)
    tension = np.array([[0.0, 0.0, 20.0], [0.0, 0.0, 35.0], [0.0, 0.0, 50.0], [0.0, 0.0, 65.0]])
    for _ in range(2000):
        planner.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
    assert np.abs(planner.state.force1).max() < 1e-9
    paper = FormationPlanner(team, PAPER_UAVS, PlannerGains())
    paper.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
    assert np.abs(paper.state.force1).max() > 1.0  # newtons: the paper's F1 evens them
