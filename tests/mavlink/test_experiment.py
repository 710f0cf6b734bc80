"""The paper's lab experiment (three UAVs, a 0.39 kg payload, two cylinders, one moving)
flown end to end over MAVLink: the simulated fleet and the bridge, lock-stepped in
simulated time (the classes ``tetherlift sitl`` and ``tetherlift fly`` run on the wall
clock), over a clean link and over one with 20 ms of latency and 5 % of messages lost each
way. Success is the simulated run's: the target reached, no contact of any kind, the
payload carried; and the final tension spread within twice the simulated run's. The truth
(contacts, tensions, the payload) is read from the fleet's simulator here, only to check."""

import numpy as np
import pytest

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.mavlink.bridge import Phase, Safety
from tetherlift.mavlink.sitl import LinkQuality
from tetherlift.measures import tension_spread
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.vehicles import GRAVITY_M_S2

from .test_bridge import RATE_HZ, _events, _pair

FINAL_S = 2.0  # s at the end of the flight over which the tension spread is averaged


@pytest.fixture(scope="module")
def experiment():
    scenario = load_scenario("paper-experiment-3uav")
    simulated = compute_metrics(fly(scenario).log, scenario, 0.0)
    assert simulated["outcome"] == "reached"
    return scenario, simulated


@pytest.mark.parametrize(
    "quality",
    [LinkQuality(), LinkQuality(latency_s=0.02, loss=0.05)],
    ids=["clean", "20ms-5pct-lost"],
)
def test_the_lab_experiment_flown_over_mavlink_reaches_its_target_untouched(experiment, quality):
    scenario, simulated = experiment
    fleet, link, bridge = _pair(scenario, safety=Safety(hold_s=0.5))
    fleet.quality = quality
    st, team = fleet.sim.live_state, fleet.sim.team
    pairs = np.triu_indices(team.n, 1)
    touch = (team.body_radius[:, None] + team.body_radius[None, :])[pairs]
    contacts, spreads = 0, []
    try:
        while bridge.phase != Phase.HOLDING:
            bridge.tick()
            fleet.advance(1.0 / RATE_HZ)
            assert fleet.time_s < scenario.duration + 10.0, _events(bridge)
            if bridge.phase != Phase.FLYING:
                continue
            gaps = np.linalg.norm(st.uav_pos[:, None] - st.uav_pos[None], axis=2)[pairs]
            contacts += bool(
                (st.uav_clearance < 0.0).any()
                or st.cable_hits.any()
                or st.payload_hits.any()
                or (gaps < touch).any()
            )
            if bridge.record.flying_s > scenario.duration - FINAL_S:
                spreads.append(tension_spread(np.linalg.norm(st.tension, axis=1)))
        assert _events(bridge)[-1] == "holding: the mission's time is up"
        assert contacts == 0
        centroid = st.uav_pos.mean(axis=0)
        assert np.linalg.norm(centroid - scenario.goal) < scenario.target_tolerance
        carried = st.tension[:, 2].sum() / (scenario.payload.mass * GRAVITY_M_S2)
        assert carried > 0.9  # the cables hold the payload up
        assert np.mean(spreads) <= 2.0 * simulated["tension_spread_final"]
        if quality.loss > 0.0:
            assert min(bridge.metrics()["messages_lost"]) > 0  # the link did lose messages
    finally:
        fleet.close()
        link.close()
