"""Motion capture: a delay of d steps shows the state of d steps ago, exactly."""

import numpy as np

from tests.conftest import ring
from tetherlift.sim import Cables, Payload, Simulator, UavTeam
from tetherlift.sim.sensors import MotionCapture, Sensor


def test_a_delay_of_d_steps_shows_the_true_state_of_d_steps_ago():
    sim = Simulator(
        UavTeam.build(3),
        Payload(1.5),
        Cables.build(np.full(3, 3.0)),
        uav_positions=ring(3, 1.5, 6.0),
        uav_velocities=np.tile([0.5, -0.2, 0.3], (3, 1)),  # moving: every step differs
    )
    delay = 7
    sensor = Sensor(sim, MotionCapture(delay_steps=delay))
    thrust = sim.team.weight + 1.5 * 9.81 / 3
    truths, seen = [], []
    for _ in range(40):
        state = sim.state
        truths.append((state.time, state.uav_pos.copy(), state.euler_rate.copy()))
        observation = sensor.observe()
        seen.append((observation.time, observation.uav_pos.copy(), observation.euler_rate))
        sim.step(thrust, np.array([[0.01, -0.02, 0.005]] * 3))
    for k in range(40):
        then = truths[max(0, k - delay)]  # the first measurement is repeated at the start
        assert seen[k][0] == then[0]
        np.testing.assert_array_equal(seen[k][1], then[1])
        np.testing.assert_array_equal(seen[k][2], then[2])
    assert not np.array_equal(seen[-1][1], truths[-1][1])  # the delay is visible
