"""Take-off from the floor: the payload rests on it until the cables go taut and lift it."""

import numpy as np
import pytest

from tetherlift.sim import GRAVITY_M_S2, Cables, Ground, Payload, PayloadContact, Simulator, UavTeam


def test_payload_resting_on_the_floor_is_lifted_once_cables_go_taut():
    n = 3
    a = 2 * np.pi * np.arange(n) / n
    uavs = np.c_[0.6 * np.cos(a), 0.6 * np.sin(a), np.zeros(n)]
    lengths = np.array([0.95, 1.04, 0.61])
    sim = Simulator(
        UavTeam.build(n, mass=1.0),
        Payload(0.39),
        Cables.build(lengths),
        uav_positions=uavs,
        payload_position=[0.0, 0.0, 0.0],
        ground=Ground(0.0, 0.6),
    )
    m = sim.team.mass
    zero_thrust = np.zeros(n)
    s = sim.advance(200, zero_thrust)
    assert np.all(s.uav_on_ground)
    assert s.payload_contact == PayloadContact.STICKING
    assert s.payload_pos[2] == 0.0
    # climb at 0.5 m/s with a vertical-velocity loop on thrust
    climb = 0.5
    z_first_taut = None
    for _k in range(6000):
        v_err = climb - s.uav_vel[:, 2]
        thrust = m * GRAVITY_M_S2 + s.tension[:, 2] + 8.0 * m * v_err
        s = sim.step(thrust)
        if z_first_taut is None and s.taut.sum() >= 1:
            z_first_taut = s.uav_pos[:, 2].copy()
        if s.payload_pos[2] > 1e-6:
            assert s.taut.any()  # only the cables can lift it
    assert z_first_taut is not None
    assert s.payload_contact == PayloadContact.AIRBORNE
    assert s.payload_pos[2] > 1.0
    assert not s.uav_on_ground.any()
    np.testing.assert_allclose(s.payload_vel[2], climb, atol=0.05)


def test_a_payload_sliding_on_the_floor_slows_at_mu_g():
    """Slack cables, the payload thrown along the floor at 1 m/s: Coulomb friction takes
    mu g off its speed every second until it stops, then it sticks."""
    mu, v0 = 0.6, 1.0
    uavs = np.array([[0.5, 0.0, 0.5], [-0.3, 0.4, 0.5], [-0.3, -0.4, 0.5]])
    sim = Simulator(
        UavTeam.build(3, mass=1.0),
        Payload(0.4),
        Cables.build([2.0, 2.0, 2.0]),  # longer than any distance: slack
        uav_positions=uavs,
        payload_position=[0.0, 0.0, 0.0],
        payload_velocity=[v0, 0.0, 0.0],
        ground=Ground(0.0, mu),
    )
    hover = sim.team.weight
    for k in (50, 100):
        state = sim.advance(50, hover)
        assert not state.taut.any()
        expected = v0 - mu * GRAVITY_M_S2 * k * sim.dt
        assert state.payload_vel[0] == pytest.approx(expected, abs=2e-3)
    state = sim.advance(200, hover)
    stop_x = v0**2 / (2.0 * mu * GRAVITY_M_S2)
    assert state.payload_vel[0] == pytest.approx(0.0, abs=1e-9)
    assert state.payload_pos[0] == pytest.approx(stop_x, abs=2e-3)
    assert state.payload_contact == PayloadContact.STICKING
