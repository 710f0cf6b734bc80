"""The sensors: a delay of d steps shows the state of d steps ago, exactly; lab frames at
their rate and latency, the IMU with its noise, outliers in bursts."""

import numpy as np
import pytest

from tests.conftest import ring
from tetherlift.loop.sensing import Sensor
from tetherlift.sim import Cables, Payload, Simulator, UavTeam
from tetherlift.sim.sensors import LabSensors, MotionCapture


def _moving_team() -> Simulator:
    return Simulator(
        UavTeam.build(3),
        Payload(1.5),
        Cables.build(np.full(3, 3.0)),
        uav_positions=ring(3, 1.5, 6.0),
        uav_velocities=np.tile([0.5, -0.2, 0.3], (3, 1)),  # moving: every step differs
    )


def test_a_delay_of_d_steps_shows_the_true_state_of_d_steps_ago():
    sim = _moving_team()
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


def test_lab_frames_come_at_their_rate_show_the_state_of_their_latency_ago_and_the_imu_its_noise():
    sim = _moving_team()
    quiet = {
        name: 0.0
        for name in (
            "position_noise_m",
            "attitude_noise_rad",
            "gyro_bias_walk",
            "accel_bias_walk",
            "gyro_bias_rad_s",
            "accel_bias_m_s2",
        )
    }
    sensors = LabSensors(mocap_rate_hz=100.0, mocap_latency_s=0.007, seed=1, **quiet)
    sensor = Sensor(sim, sensors)
    thrust = sim.team.weight + 1.5 * 9.81 / 3
    truths, frames, gyro, accel, rates, specific = [], [], [], [], [], []
    previous_vel = sim.state.uav_vel.copy()
    for k in range(400):
        state = sim.state
        truths.append(state.uav_pos.copy())
        sensor.observe()
        r = sensor.readings
        if r.frame_new[0]:
            frames.append((k, r.frame_time[0], r.frame_pos.copy()))
        gyro.append(r.gyro.copy())
        accel.append(r.accel.copy())
        rates.append(state.body_rate.copy())
        if k:
            a = (state.uav_vel - previous_vel) / sim.dt + np.array([0.0, 0.0, 9.81])
            specific.append(np.einsum("nji,nj->ni", state.rotation, a))  # R^T (a - g)
        previous_vel = state.uav_vel.copy()
        sim.step(thrust, np.array([[0.01, -0.02, 0.005]] * 3))
    # a frame at step 0 (the stream runs before the flight), then every 10 steps, 7 late
    assert [k for k, _, _ in frames] == [0] + list(range(7, 400, 10))
    for k, taken, pos in frames[1:]:
        assert taken == pytest.approx((k - 7) * sim.dt)
        np.testing.assert_array_equal(pos, truths[k - 7])
    # the IMU: no bias, white noise of the stated density per sample
    gyro_error = np.array(gyro) - np.array(rates)
    accel_error = np.array(accel[1:]) - np.array(specific)
    per_sample = 1.0 / np.sqrt(sim.dt)
    assert gyro_error.std() == pytest.approx(sensors.gyro_noise_density * per_sample, rel=0.05)
    assert accel_error.std() == pytest.approx(sensors.accel_noise_density * per_sample, rel=0.05)
    assert abs(gyro_error.mean()) < 3e-4 and abs(accel_error.mean()) < 4e-3


def test_lab_outliers_come_in_bursts_of_the_stated_mean_length_and_size():
    sim = Simulator(
        UavTeam.build(3),
        Payload(1.5),
        Cables.build(np.full(3, 3.0)),
        uav_positions=ring(3, 1.5, 6.0),
    )
    sensors = LabSensors(outlier_rate=0.05, outlier_m=0.3, outlier_frames=4.0, position_noise_m=0.0)
    sensor = Sensor(sim, sensors)
    off = []
    for _ in range(40_000):
        sensor.observe()
        r = sensor.readings
        if r.frame_new[0]:
            off.append(np.linalg.norm(r.frame_pos[0] - sim.state.uav_pos[0]) > 0.1)
        sim.step(sim.team.weight + 1.5 * 9.81 / 3)
    off = np.array(off[1:])
    starts = np.flatnonzero(off[1:] & ~off[:-1])
    bursts = len(starts)
    assert bursts > 200
    assert off.sum() / bursts == pytest.approx(4.0, rel=0.15)  # frames per burst
