"""ENU/FLU <-> NED/FRD, tested both ways and against what each frame means."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tetherlift.errors import ConfigError
from tetherlift.mavlink import frames
from tetherlift.rotations import quat_from_euler, rotation_from_quat

M = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU -> NED
B = np.diag([1.0, -1.0, -1.0])  # FLU -> FRD

angles = st.floats(-math.pi, math.pi, allow_nan=False)


def _rotation(q) -> np.ndarray:
    out = np.zeros((3, 3))
    rotation_from_quat(*q, out)
    return out


def test_a_point_east_and_up_is_north_east_and_down_the_other_way_round():
    assert np.array_equal(frames.world_vector([3.0, 2.0, 5.0]), [2.0, 3.0, -5.0])
    assert np.array_equal(frames.world_vector(frames.world_vector([3.0, 2.0, 5.0])), [3, 2, 5])
    assert np.array_equal(frames.body_vector([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])


def test_level_and_facing_east_is_a_heading_of_ninety_degrees_in_ned():
    q = frames.attitude([1.0, 0.0, 0.0, 0.0])
    assert np.allclose(q, [math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)])  # +90 deg about down
    assert frames.yaw(0.0) == pytest.approx(math.pi / 2)
    assert frames.yaw(math.pi / 2) == pytest.approx(0.0)  # facing north


@settings(deadline=None)  # the first call loads compiled code
@given(angles, st.floats(-1.4, 1.4), angles)
def test_an_attitude_maps_as_the_rotation_m_r_b_and_back(roll, pitch, yaw):
    q = np.array(quat_from_euler(roll, pitch, yaw))
    ned = frames.attitude(q)
    assert np.allclose(_rotation(ned), M @ _rotation(q) @ B, atol=1e-12)
    back = frames.attitude(ned)
    assert abs(np.dot(back, q)) == pytest.approx(1.0, abs=1e-12)  # q and -q: one attitude
    # the thrust axis: body up (FLU z) in ENU is body down (FRD -z) in NED, mapped
    assert np.allclose(_rotation(ned) @ [0, 0, -1.0], M @ _rotation(q) @ [0, 0, 1.0])


@settings(deadline=None)
@given(angles)
def test_a_heading_maps_both_ways(yaw):
    assert math.isclose(math.cos(frames.yaw(frames.yaw(yaw)) - yaw), 1.0, abs_tol=1e-12)
    q = np.array(quat_from_euler(0.0, 0.0, yaw))
    w, _, _, z = frames.attitude(q)
    assert math.isclose(math.cos(2.0 * math.atan2(z, w) - frames.yaw(yaw)), 1.0, abs_tol=1e-9)


def test_the_thrust_map_is_calibrated_from_the_hover():
    thrust_map = frames.ThrustMap.from_hover(weight_n=39.24, hover_thrust=0.4)
    assert thrust_map.full_thrust_n == pytest.approx(98.1)
    assert thrust_map.normalised(39.24) == pytest.approx(0.4)
    assert thrust_map.newtons(thrust_map.normalised(50.0)) == pytest.approx(50.0)
    assert thrust_map.normalised(500.0) == 1.0 and thrust_map.newtons(-0.1) == 0.0
    with pytest.raises(ConfigError, match="hover_thrust"):
        frames.ThrustMap.from_hover(10.0, 1.2)
    with pytest.raises(ConfigError, match="attitude"):
        frames.attitude([0.0, 0.0, 0.0, 0.0])
