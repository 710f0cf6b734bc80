"""The position law (18), the desired attitude (14) and their analytic rates, in isolation."""

import numpy as np
import pytest

from tetherlift.contracts import make_observation_arrays
from tetherlift.control import ControlGains
from tetherlift.control.position import position_law
from tetherlift.control.reference import ReferenceArrays
from tetherlift.control.stack import make_control_state, make_params
from tetherlift.rotations import thrust_direction_from_euler
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

MASS = 4.0
G = np.array([0.0, 0.0, -GRAVITY_M_S2])


def euler_of_direction(d, yaw):
    """ZYX angles whose body z axis is the unit vector d at heading yaw (eq. 14)."""
    sy, cy = np.sin(yaw), np.cos(yaw)
    roll = np.arcsin(d[0] * sy - d[1] * cy)
    pitch = np.arcsin((d[0] * cy + d[1] * sy) / np.cos(roll))
    return np.array([roll, pitch, yaw])


def scene(t):
    """A smooth UAV motion, reference, tension estimate and a consistent last command.

    The UAV's acceleration equals the law's own model-based estimate (last thrust along the
    measured body axis, minus T^, plus gravity) and Td^ is the exact rate of T^: under these
    assumptions F' and the desired attitude rates are exact, so they must match finite
    differences.
    """
    w = 0.7
    p = np.array([np.sin(w * t), 0.5 * np.cos(w * t), 0.2 * t])
    v = np.array([w * np.cos(w * t), -0.5 * w * np.sin(w * t), 0.2])
    a = np.array([-(w**2) * np.sin(w * t), -0.5 * w**2 * np.cos(w * t), 0.0])
    pd = np.array([1.0 + 0.3 * t**2, -0.2 * t, 0.1 * t**3])
    vd = np.array([0.6 * t, -0.2, 0.3 * t**2])
    ad = np.array([0.6, 0.0, 0.6 * t])
    jd = np.array([0.0, 0.0, 0.6])
    tension = np.array([3.0 + np.sin(t), -2.0 + 0.5 * t, 15.0 + np.cos(2 * t)])
    tension_rate = np.array([np.cos(t), 0.5, -2 * np.sin(2 * t)])
    yaw = 0.3 + 0.1 * t
    force = MASS * (a - G) + tension  # what the last thrust must have been
    euler = euler_of_direction(force / np.linalg.norm(force), yaw)
    return p, v, euler, np.linalg.norm(force), tension, tension_rate, (pd, vd, ad, jd), yaw


def evaluate(t, params):
    p, v, euler, thrust, tension, tension_rate, (pd, vd, ad, jd), _yaw = scene(t)
    obs = make_observation_arrays(1, 0)
    obs.uav_pos[0], obs.uav_vel[0], obs.euler[0] = p, v, euler
    obs.euler_rate[0, 2] = 0.1
    ref = ReferenceArrays(pd[None], vd[None], ad[None], jd[None], np.zeros(1))
    cs = make_control_state(1)
    cs.thrust_cmd[0] = thrust
    cs.tension_est[0], cs.tension_rate_est[0] = tension, tension_rate
    position_law(0, params, obs, ref, cs)
    return cs, (p, v, tension, pd, vd, ad)


@pytest.fixture
def params():
    return make_params(UavTeam.build(3, mass=MASS), ControlGains(max_tilt_rad=1.2), 1e-3)


def test_force_is_the_sliding_mode_law(params):
    cs, (p, v, tension, pd, vd, ad) = evaluate(0.4, params)
    C, R = np.array([2.0, 2.0, 2.0]), np.array([1.0, 0.8, 0.8])
    e, ed = pd - p, vd - v
    expected = MASS * (ad + C * ed + R * (C * e + ed)) - MASS * G + tension
    assert cs.thrust_vector[0] == pytest.approx(expected, rel=1e-12)
    # the desired attitude points the body z axis along F (with the measured yaw)
    d = thrust_direction_from_euler(cs.euler_d[0, 0], cs.euler_d[0, 1], 0.3 + 0.1 * 0.4)
    assert np.array(d) == pytest.approx(expected / np.linalg.norm(expected), abs=1e-12)


@pytest.mark.parametrize("t", [0.0, 0.7, 1.9])
def test_analytic_rates_match_finite_differences(params, t):
    h = 1e-5
    cs, _ = evaluate(t, params)
    plus, _ = evaluate(t + h, params)
    minus, _ = evaluate(t - h, params)
    force_rate = (plus.thrust_vector[0] - minus.thrust_vector[0]) / (2 * h)
    assert cs.thrust_vector_rate[0] == pytest.approx(force_rate, rel=1e-6, abs=1e-6)
    angle_rate = (plus.euler_d[0, :2] - minus.euler_d[0, :2]) / (2 * h)
    assert cs.euler_rate_d[0, :2] == pytest.approx(angle_rate, rel=1e-5, abs=1e-7)


def test_saturation_keeps_the_law_defined():
    """A huge sideways demand: the tilt stays at the limit, angles finite, thrust clipped."""
    tight = make_params(UavTeam.build(3, mass=MASS), ControlGains(max_tilt_rad=0.5), 1e-3)
    obs = make_observation_arrays(1, 0)
    ref = ReferenceArrays(
        np.array([[500.0, 0.0, -800.0]]),
        np.zeros((1, 3)),
        np.zeros((1, 3)),
        np.zeros((1, 3)),
        np.zeros(1),
    )
    cs = make_control_state(1)
    position_law(0, tight, obs, ref, cs)
    f = cs.thrust_vector[0]
    assert f[2] > 0.0
    assert np.arctan2(np.hypot(f[0], f[1]), f[2]) == pytest.approx(0.5)
    assert np.all(np.isfinite(cs.euler_d[0]))
    assert cs.saturated[0, 1]
    assert cs.thrust_cmd[0] <= tight.thrust_max[0]
