"""The decentralized planner: its communication graph, its consensus, and a flight."""

import numpy as np
import pytest

from tests.conftest import PAPER_UAVS
from tetherlift.analysis.metrics import compute_metrics
from tetherlift.plan.decentralized import (
    DecentralizedPlanner,
    _communicate,
    communication_graph,
    stable_gain,
)
from tetherlift.plugins import PlannerContext
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.vehicles import UavTeam

START = np.array(PAPER_UAVS, dtype=float)


def planner(**options) -> DecentralizedPlanner:
    context = PlannerContext(UavTeam.build(4, mass=4.0), START, 1e-3, np.zeros((0, 3)))
    return DecentralizedPlanner(context, **options)


def test_the_ring_links_each_uav_to_its_two_angular_neighbours():
    links = communication_graph(START, "ring", 2)
    assert np.array_equal(links, links.T) and not links.diagonal().any()
    assert links.sum(axis=1).tolist() == [2, 2, 2, 2]
    # the paper's four UAVs in angular order about their centroid: 0, 3, 2, 1 (clockwise)
    angles = np.arctan2(*(START[:, :2] - START[:, :2].mean(axis=0))[:, ::-1].T)
    order = np.argsort(angles)
    for a, b in zip(order, np.roll(order, -1), strict=True):
        assert links[a, b]


@pytest.mark.parametrize(("delay_s", "drop_rate"), [(0.0, 0.0), (0.1, 0.3), (0.2, 0.5)])
def test_dynamic_consensus_keeps_the_sum_and_agrees_on_the_average(delay_s, drop_rate):
    p = planner(delay_s=delay_s, drop_rate=drop_rate, consensus="dynamic")
    ds = p.state
    gamma = np.array([10.0, 20.0, 30.0, 40.0])
    ds.average[:] = gamma
    ds.gamma_prev[:] = gamma
    for round_ in range(3000):
        _communicate(p.params, ds, round_, gamma)
        assert ds.average.sum() == pytest.approx(100.0, abs=1e-9)
    np.testing.assert_allclose(ds.average, 25.0, atol=1e-6)


def test_gossip_brings_every_uav_every_tension_through_delays_and_losses():
    p = planner(delay_s=0.1, drop_rate=0.5)
    ds = p.state
    gamma = np.array([10.0, 20.0, 30.0, 40.0])
    for round_ in range(1, 200):
        for i in range(4):
            ds.stamp[i, i] = round_
            ds.view_gamma[i, i] = gamma[i] + round_  # what UAV i measures now
        _communicate(p.params, ds, round_, gamma)
    delay = p.params.delay_rounds
    assert delay == 5
    known = ds.view_gamma - (gamma[None, :] + ds.stamp)
    np.testing.assert_allclose(known, 0.0)  # every entry as sent in its round
    assert (ds.stamp >= 199 - 4 * delay).all()  # and no older than a few hops


def test_the_default_consensus_gain_is_stable_for_the_delay():
    """x(t+1) = x(t) - eps L x(t - d) on the ring's Laplacian: all modes decay."""
    L = np.array([[2, -1, 0, -1], [-1, 2, -1, 0], [0, -1, 2, -1], [-1, 0, -1, 2]], float)
    for d in (0, 1, 5):
        eps = stable_gain(2, d)
        x = [np.array([1.0, -2.0, 3.0, -2.0])] * (d + 1)
        for _ in range(3000):
            x.append(x[-1] - eps * L @ x[-1 - d])
        assert np.abs(x[-1]).max() < 1e-6


def test_decentralized_flies_the_paper_mission_and_shares_the_tensions():
    base = load_scenario("paper-sim-4uav").model_dump(mode="json", exclude_unset=True)
    base["planner"] = {"kind": "decentralized", "drop_rate": 0.3, **base["planner"]}
    scenario = validate_scenario(base)
    flight = fly(scenario)
    metrics = compute_metrics(flight.log, scenario, flight.wall_time_s)
    assert metrics["reached_target"] and metrics["collisions"] == 0
    assert metrics["tension_spread_final"] < 0.05
    average = flight.loop.planner.state.average
    np.testing.assert_allclose(average, average.mean(), rtol=1e-3)  # they agree
