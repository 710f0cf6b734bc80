"""The two attitude models agree near hover; elastic cables approach inextensible ones."""

import itertools

import numpy as np
import pytest

from tests.conftest import ring
from tetherlift.sim import Cables, Payload, Simulator, UavTeam
from tetherlift.sim.attitude import _rhs


def test_so3_rhs_matches_plain_euler_equation():
    rng = np.random.default_rng(0)
    inertia = np.array([0.08, 0.09, 0.14])
    y = np.r_[rng.normal(size=4), rng.normal(size=3)]
    y[:4] /= np.linalg.norm(y[:4])
    tau = rng.normal(size=3)
    out = np.zeros(7)
    _rhs(1, y, inertia, tau, out)
    w = y[4:]
    np.testing.assert_allclose(out[4:], (tau - np.cross(w, inertia * w)) / inertia, rtol=1e-13)
    qw, qv = y[0], y[1:4]
    np.testing.assert_allclose(out[0], -0.5 * qv @ w, rtol=1e-13)
    np.testing.assert_allclose(out[1:4], 0.5 * (qw * w + np.cross(qv, w)), rtol=1e-13)


def fly(model, torque_fn, seconds=1.0):
    uavs = ring(3, 1.5, 6.0)
    sim = Simulator(
        UavTeam.build(3),
        Payload(1.5),
        Cables.build(np.full(3, 3.0)),
        uav_positions=uavs,
        attitude_model=model,
    )
    thrust = sim.team.weight + 1.5 * 9.81 / 3
    out = []
    for k in range(round(seconds / sim.dt)):
        s = sim.step(thrust, torque_fn(k * sim.dt))
        out.append((s.euler.copy(), s.uav_pos.copy()))
    return out


def test_attitude_models_agree_near_hover():
    def torque(t):  # small, smooth torques: a few degrees of tilt
        return 0.004 * np.array([[np.sin(3 * t), np.cos(2 * t), 0.5 * np.sin(t)]] * 3)

    euler_model = fly("euler", torque)
    so3_model = fly("so3", torque)
    angles = np.array([e for e, _ in euler_model])
    diff = np.abs(angles - np.array([e for e, _ in so3_model])).max()
    assert np.abs(angles).max() > 0.01  # the UAVs really tilted
    assert diff < 0.02 * np.abs(angles).max()  # second-order agreement
    pos_diff = np.abs(np.array([p for _, p in euler_model]) - np.array([p for _, p in so3_model]))
    assert pos_diff.max() < 1e-3


@pytest.mark.parametrize("attitude", ["euler", "so3"])
def test_level_hover_is_an_equilibrium_of_both_models(attitude):
    out = fly(attitude, lambda t: np.zeros((3, 3)), seconds=0.2)
    assert np.abs(out[-1][0]).max() == 0.0


def test_elastic_cables_approach_inextensible_ones_as_stiffness_grows():
    uavs = ring(3, 1.5, 6.0)

    def run(model, k=0.0):
        sim = Simulator(
            UavTeam.build(3),
            Payload(2.0),
            Cables.build(np.full(3, 3.0), model=model, stiffness=k, damping=0.05 * np.sqrt(k)),
            uav_positions=uavs,
        )
        # taut start, then the team climbs and sways: no impacts, only cable compliance
        force = np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, -0.5, 0.0]])
        s = sim.advance(1500, sim.team.weight + 2.0 * 9.81 / 3 + 2.0, None, force)
        return s.payload_pos, s.tension_magnitude

    ref_pos, _ref_t = run("inextensible")
    errors = []
    for k in (1e3, 1e4, 1e5, 1e6):
        pos, _ = run("elastic", k)
        errors.append(np.linalg.norm(pos - ref_pos))
    assert all(b < a for a, b in itertools.pairwise(errors))
    assert errors[-1] < 0.05 * errors[0]
    assert errors[-1] < 5e-3


def test_euler_rhs_is_the_papers_1d_to_1f():
    """ddroll = dpitch dyaw (Iy - Iz)/Ix + tau_x/Ix and cyclic, the Euler rates themselves
    as the first three derivatives."""
    rng = np.random.default_rng(1)
    ix, iy, iz = inertia = np.array([0.08, 0.11, 0.14])
    y = np.r_[rng.normal(size=6) * 0.5, 0.0]
    tau = rng.normal(size=3)
    out = np.zeros(7)
    _rhs(0, y, inertia, tau, out)
    dr, dp, dy = y[3:6]
    np.testing.assert_allclose(out[:3], [dr, dp, dy], rtol=1e-15)
    expected = [
        dp * dy * (iy - iz) / ix + tau[0] / ix,
        dy * dr * (iz - ix) / iy + tau[1] / iy,
        dr * dp * (ix - iy) / iz + tau[2] / iz,
    ]
    np.testing.assert_allclose(out[3:6], expected, rtol=1e-13)
