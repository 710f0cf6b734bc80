"""Invariants of the inextensible model: cable length, energy, linear momentum."""

import numpy as np
import pytest

from tests.conftest import Holder, ring
from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam


def test_taut_cable_length_drift_below_a_micrometre_over_60s_of_swing():
    """A payload swinging on two taut cables about the line through their UAVs (the third
    cable long and slack): the taut cables must keep their length for a minute."""
    uavs = np.array([[-1.5, 0.0, 6.0], [1.5, 0.0, 6.0], [0.0, 3.0, 6.5]])
    lengths = np.array([3.0, 3.0, 9.0])
    payload = np.array([0.0, 0.0, 6.0 - np.sqrt(9.0 - 1.5**2)])
    sim = Simulator(
        UavTeam.build(3),
        Payload(2.0),
        Cables.build(lengths),
        uav_positions=uavs,
        payload_position=payload,
        payload_velocity=[0.0, 1.2, 0.0],
    )
    worst = [0.0]
    swing = [0.0]

    def check(_, s):
        r = np.linalg.norm(s.uav_pos - s.payload_pos, axis=1)
        assert np.all(s.taut[:2]) and not s.taut[2]
        worst[0] = max(worst[0], float(np.max(np.abs(r[:2] - lengths[:2]))))
        swing[0] = max(swing[0], abs(float(s.payload_pos[1])))

    Holder(sim, uavs).run(60.0, check)
    assert swing[0] > 0.5  # it really swung
    assert worst[0] < 1e-6


def energy(sim, s, force):
    """Kinetic + gravity + the potential -f . p of the constant harness forces f."""
    m = sim.team.mass
    kinetic = 0.5 * np.sum(m * np.sum(s.uav_vel**2, axis=1)) + 0.5 * sim.payload.mass * (
        s.payload_vel @ s.payload_vel
    )
    gravity = GRAVITY_M_S2 * (np.sum(m * s.uav_pos[:, 2]) + sim.payload.mass * s.payload_pos[2])
    return kinetic + gravity - np.sum(force * s.uav_pos)


@pytest.mark.parametrize("n", [3, 4])
def test_energy_of_the_passive_taut_system_is_conserved(n):
    """No thrust, no damping, no ground: constant forces (conservative) carry each UAV's weight
    and its cable's share of the payload, plus a small sideways push on UAV 0 that sets the
    system swinging; all cables stay taut and the total energy is conserved."""
    uavs = ring(n, 2.0, 5.0)
    lengths = np.linalg.norm(uavs, axis=1)
    mL = 8.0
    sim = Simulator(
        UavTeam.build(n),
        Payload(mL),
        Cables.build(lengths),
        uav_positions=uavs,
        payload_position=[0.0, 0.0, 0.0],
    )
    q = uavs / lengths[:, None]
    tension = mL * GRAVITY_M_S2 / q[:, 2].sum()  # equal tensions that hold the payload
    force = sim.team.mass[:, None] * GRAVITY_M_S2 * np.array([0, 0, 1.0]) + tension * q
    force[0, 1] += 3.0
    e0 = energy(sim, sim.state, force)
    zero = np.zeros(n)
    drift = 0.0
    kinetic_max = 0.0
    for _ in range(100):
        s = sim.advance(100, zero, None, force)
        drift = max(drift, abs(energy(sim, s, force) - e0))
        kinetic_max = max(kinetic_max, 0.5 * mL * s.payload_vel @ s.payload_vel)
        assert np.all(s.taut)
    assert s.slack_to_taut == 0
    assert kinetic_max > 0.1  # it really moved
    assert drift < 1e-7 * kinetic_max


def test_linear_momentum_is_conserved_through_slack_to_taut_impacts():
    """Free fall (no thrust, no force): UAVs thrown outward snap their slack cables taut.
    Momentum changes only by gravity's impulse, through every impact."""
    n = 5
    uavs = ring(n, 1.0, 3.0)
    sim = Simulator(
        UavTeam.build(n, mass=np.linspace(1.0, 3.0, n)),
        Payload(2.5),
        Cables.build(np.full(n, 3.0)),
        uav_positions=uavs,
        payload_position=[0.0, 0.0, 1.0],
        uav_velocities=3.0 * np.c_[uavs[:, :2], np.zeros(n)],
        payload_velocity=[0.0, 0.0, -1.0],
    )
    masses = np.r_[sim.team.mass, sim.payload.mass]

    def momentum(s):
        return masses[:-1] @ s.uav_vel + masses[-1] * s.payload_vel

    p0 = momentum(sim.state)
    zero = np.zeros(n)
    t = 0.0
    for _ in range(1500):
        s = sim.step(zero)
        t += sim.dt
        expected = p0 + masses.sum() * t * np.array([0.0, 0.0, -GRAVITY_M_S2])
        np.testing.assert_allclose(momentum(s), expected, atol=1e-9 * np.abs(expected).max())
    assert s.slack_to_taut >= n
    r = np.linalg.norm(s.uav_pos - s.payload_pos, axis=1)
    assert np.all(r <= 3.0 + 1e-9)
