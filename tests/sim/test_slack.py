"""Cables never push: a cable whose UAV moves toward the payload goes slack with zero tension."""

import numpy as np

from tests.conftest import Holder, ring
from tetherlift.sim import Cables, Payload, Simulator, UavTeam


def test_cable_goes_slack_with_exactly_zero_tension_and_none_is_ever_negative():
    uavs = ring(3, 1.5, 6.0)
    lengths = np.full(3, 3.0)
    sim = Simulator(
        UavTeam.build(3), Payload(2.0, drag=2.0), Cables.build(lengths), uav_positions=uavs
    )
    holder = Holder(sim, uavs)
    s = holder.run(2.0)
    assert np.all(s.taut)
    # UAV 0 moves 0.8 m along its cable toward the payload over 1.6 s
    toward = s.payload_pos - uavs[0]
    toward /= np.linalg.norm(toward)
    seen_slack = []

    def check(k, state):
        # tension vectors point from the payload to the UAV: never a push
        d = state.uav_pos - state.payload_pos
        assert np.all(np.sum(state.tension * d, axis=1) >= 0.0)
        if not state.taut[0]:
            assert np.all(state.tension[0] == 0.0)
            seen_slack.append(k)
        holder.target[0] = uavs[0] + min(0.8, 0.5 * (k + 1) * sim.dt) * toward

    holder.run(8.0, check)
    s = sim.state
    assert seen_slack, "cable 0 never went slack"
    assert not s.taut[0]
    assert np.all(s.tension[0] == 0.0)
    assert np.linalg.norm(s.uav_pos[0] - s.payload_pos) < lengths[0] - 0.1
    assert np.all(s.taut[1:])
