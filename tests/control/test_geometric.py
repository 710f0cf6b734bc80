"""The geometric SE(3) controller: its attitude error against an independent formula, and
the paper's mission flown with it."""

import numpy as np
from scipy.spatial.transform import Rotation

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.control.geometric import _desired_attitude, _vee_antisym
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.studies.compare import choice_scenario


def vee(m: np.ndarray) -> np.ndarray:
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def test_the_attitude_error_is_lees_e_r():
    rng = np.random.default_rng(3)
    for _ in range(20):
        r, rd = Rotation.random(2, random_state=rng).as_matrix()
        expected = 0.5 * vee(rd.T @ r - r.T @ rd)
        np.testing.assert_allclose(_vee_antisym(rd, r), expected, atol=1e-14)


def test_the_desired_attitude_points_the_thrust_along_the_force_and_keeps_the_heading():
    rd = np.zeros((3, 3))
    force = np.array([2.0, -1.0, 9.0])
    _desired_attitude(*force, 0.4, rd)
    np.testing.assert_allclose(rd.T @ rd, np.eye(3), atol=1e-14)
    assert np.linalg.det(rd) > 0.0
    np.testing.assert_allclose(rd[:, 2], force / np.linalg.norm(force), atol=1e-14)
    heading = np.array([np.cos(0.4), np.sin(0.4), 0.0])
    assert abs(rd[:, 1] @ heading) < 1e-14  # b2 is normal to the heading: b1 points along it
    assert rd[:, 0] @ heading > 0.9


def test_the_geometric_controller_flies_the_paper_mission():
    scenario = choice_scenario(load_scenario("paper-sim-4uav"), "tension-balance", "geometric")
    flight = fly(scenario)
    margins = flight.loop.controller.margins
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, margins=margins)
    assert flight.diverged is None and m["reached_target"] and m["collisions"] == 0
    assert m["tension_spread_final"] < 0.05
    assert m["tracking_rms_m"] < 0.1
    assert m["estimator_rms_N"] < 0.02 * m["payload_weight_N"]
    # the controller's own margins: the paper's observer, so (17); (19) is the SMC law's
    assert m["condition_17_margin"] == margins.observer_margin > 0.0
    assert m["condition_19_margin"] is None
