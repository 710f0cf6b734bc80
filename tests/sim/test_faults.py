"""Faults and disturbances on the truth side: a cut cable, stopped rotors, wind and gusts,
lost and wrong motion-capture frames."""

import numpy as np
import pytest

from tests.conftest import ring
from tetherlift.loop.sensing import Sensor
from tetherlift.sim import GRAVITY_M_S2, Cables, Faults, Payload, Simulator, UavTeam, Wind
from tetherlift.sim.sensors import MotionCapture


def held(faults=None, wind=None, payload_drag=0.0):
    sim = Simulator(
        UavTeam.build(4, mass=2.0),
        Payload(1.0, payload_drag),
        Cables.build(np.full(4, 3.0)),
        uav_positions=ring(4, 1.5, 6.0),
        faults=faults,
        wind=wind,
    )
    thrust = sim.team.weight + 1.0 * GRAVITY_M_S2 / 4
    return sim, thrust


def test_a_cut_cable_carries_nothing_from_its_time_on_and_the_others_take_the_load():
    sim, thrust = held(Faults.build(4, cable_cut=[(1, 0.2)]))
    before = sim.advance(150, thrust)
    assert before.taut.all() and not before.cable_cut.any()
    after = sim.advance(300, thrust)
    assert after.cable_cut.tolist() == [False, True, False, False]
    assert np.linalg.norm(after.tension[1]) == 0.0 and not after.taut[1]
    assert after.tension[[0, 2, 3], 2].sum() > 0.5 * 1.0 * GRAVITY_M_S2


def test_stopped_rotors_apply_no_thrust_and_the_uav_drops():
    sim, thrust = held(Faults.build(4, uav_lost=[(2, 0.1)]))
    state = sim.advance(100, thrust)
    z0 = state.uav_pos[2, 2]
    state = sim.advance(200, thrust)
    assert state.thrust_applied[2] == 0.0 and np.all(state.thrust_applied[[0, 1, 3]] > 0.0)
    assert state.uav_pos[2, 2] < z0 - 0.05  # it falls (held up by nothing but its cable)


def test_a_payload_in_steady_wind_drifts_at_the_wind_speed():
    """No cables taut (UAVs hover far above): a free payload of drag c settles at the wind's
    velocity, v -> w with time constant m / c."""
    sim = Simulator(
        UavTeam.build(3, mass=2.0),
        Payload(0.5, 2.0),
        Cables.build(np.full(3, 30.0)),
        uav_positions=ring(3, 1.5, 6.0),
        payload_position=[0.0, 0.0, 0.0],
        wind=Wind(mean_m_s=(3.0, -1.0, 0.0), uav_drag_n_s_m=0.0),
    )
    sim.advance(3000, sim.team.weight)  # 12 time constants
    v = sim.state.payload_vel
    assert v[0] == pytest.approx(3.0, abs=1e-3) and v[1] == pytest.approx(-1.0, abs=1e-3)


def test_gusts_have_the_stated_spread_and_correlation_time():
    sim, thrust = held(wind=Wind(gust_m_s=(1.0, 0.5, 0.0), gust_time_s=0.5, seed=4))
    winds = []
    for _ in range(4000):
        winds.append(sim.advance(50, thrust).wind.copy())  # every 50 ms for 200 s
    w = np.array(winds)
    assert w[:, 0].std() == pytest.approx(1.0, rel=0.1)
    assert w[:, 1].std() == pytest.approx(0.5, rel=0.1)
    assert np.all(w[:, 2] == 0.0)
    lag = 10  # 0.5 s: one correlation time, autocorrelation exp(-1)
    x = w[:, 0] - w[:, 0].mean()
    rho = np.dot(x[:-lag], x[lag:]) / np.dot(x, x)
    assert rho == pytest.approx(np.exp(-1.0), abs=0.08)


def test_the_same_gust_seed_blows_the_same_gusts_whatever_else_draws_numbers():
    def gusts(seed, noisy_neighbour):
        sim, thrust = held(wind=Wind(gust_m_s=(1.0, 1.0, 0.5), gust_time_s=0.5, seed=seed))
        other, other_thrust = held(wind=Wind(gust_m_s=(1.0, 1.0, 0.5), gust_time_s=0.5))
        noise = Sensor(other, MotionCapture(position_noise_m=0.01, dropout_rate=0.1, seed=9))
        winds = []
        for _ in range(50):
            winds.append(sim.advance(5, thrust).wind.copy())
            if noisy_neighbour:  # another simulator and sensor drawing in between
                other.advance(5, other_thrust)
                noise.observe()
        return np.array(winds)

    assert np.array_equal(gusts(3, False), gusts(3, True))
    assert not np.allclose(gusts(3, False), gusts(4, False))


def test_lost_frames_repeat_the_last_view_and_outliers_jump_by_their_size():
    sim, thrust = held()
    sensor = Sensor(sim, MotionCapture(dropout_rate=0.5, seed=2))
    sim.advance(10, thrust)
    seen, truths = [], []
    for _ in range(200):
        sim.step(thrust)
        truths.append(sim.state.uav_pos.copy())
        seen.append(sensor.observe().uav_pos.copy())
    seen, truths = np.array(seen), np.array(truths)
    fresh = np.all(seen == truths, axis=2)
    assert 0.35 < fresh[1:].mean() < 0.65  # about half the frames arrive
    stale = ~fresh[1:]
    repeated = np.all(seen[1:] == seen[:-1], axis=2)
    assert np.all(repeated[stale])  # a lost frame repeats the last one seen
    jumpy = Sensor(sim, MotionCapture(outlier_rate=0.3, outlier_m=0.7, seed=3))
    errors = []
    for _ in range(200):
        sim.step(thrust)
        errors.append(np.linalg.norm(jumpy.observe().uav_pos - sim.state.uav_pos, axis=1))
    errors = np.concatenate(errors)
    wrong = errors > 1e-9
    assert 0.2 < wrong.mean() < 0.4
    np.testing.assert_allclose(errors[wrong], 0.7, rtol=1e-9)


def test_a_cut_cable_stays_cut_when_the_payload_mass_changes():
    sim, thrust = held(Faults.build(4, cable_cut=[(1, 0.1)]))
    sim.advance(200, thrust)
    sim.set_payload_mass(1.5)
    state = sim.advance(200, thrust)
    assert state.cable_cut[1] and np.linalg.norm(state.tension[1]) == 0.0
