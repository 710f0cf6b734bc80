"""A lost UAV flies clear in a straight line at the clearance's speed, unless its cable is
still tied: once its cable tension estimate reaches ``tied_n`` on the way, it stops where it
is and holds (it would lift its side of the payload). A team setting down glides its target
to a stop, braking gently, before it brings it down."""

import numpy as np
import pytest

from tetherlift.contracts import make_estimate_arrays
from tetherlift.control.reference import hold_reference
from tetherlift.loop.crew import brake_for, lower_target, make_clearance, make_descent, steer_clear
from tetherlift.vehicles import GRAVITY_M_S2

DT = 1e-3


def test_a_lost_uav_climbs_clear_unless_its_cable_pulls_on_the_way():
    start = np.array([[0.0, 0.0, 5.0], [2.0, 0.0, 5.0]])
    ref = hold_reference(start)
    cable = make_estimate_arrays(2)
    clearance = make_clearance(2, 4.0, DT, tied_n=np.array([3.0, 3.0]))
    clearance.going[:] = True
    clearance.point_m[:] = start + (0.0, 0.0, 2.0)
    for k in range(1000):  # 1 s: 4 m/s covers the 2 m climb
        if k * DT >= 0.25:  # UAV 1's cable tightens 1 m up: it was tied after all
            cable.tension[1] = (0.0, 0.0, 3.5)
        steer_clear(clearance, ref, cable)
    np.testing.assert_allclose(ref.pos[0], start[0] + (0.0, 0.0, 2.0))  # clear, holding
    assert np.all(ref.vel[0] == 0.0)
    stopped_m = ref.pos[1, 2] - start[1, 2]
    assert abs(stopped_m - 4.0 * 0.25) <= 4.0 * DT  # stopped where it felt the pull
    np.testing.assert_allclose(clearance.point_m[1], ref.pos[1])
    assert np.all(ref.vel[1] == 0.0)


def test_the_set_down_target_glides_on_braking_then_comes_down_to_its_height():
    # the crew at 0.9 m/s when a UAV stops flying, the payload 16 m below: the target glides
    # on, braking at the rate that leaves a 16 m pendulum swinging at the set-down speed,
    # holds its height until it has stopped, then comes down at that speed to its height
    speed, depth = 0.25, 16.0
    brake = brake_for(speed, depth, GRAVITY_M_S2)
    assert brake == pytest.approx(speed / np.sqrt(depth / GRAVITY_M_S2))
    descent = make_descent(speed, DT)
    descent.going[0], descent.height_m[0], descent.brake_m_s2[0] = True, 1.0, brake
    velocity = np.array([0.6, -0.6 * np.sqrt(1.25)])  # 0.9 m/s
    descent.glide_m_s[:] = velocity
    target = np.array([0.0, 0.0, 10.0])
    glide_s = np.linalg.norm(velocity) / brake
    track = []
    for _ in range(round((glide_s + 40.0) / DT)):
        lower_target(descent, target)
        track.append(target.copy())
    track = np.array(track)
    t = DT * np.arange(1, len(track) + 1)
    gliding = t < glide_s - DT
    assert np.all(track[gliding, 2] == 10.0)  # held while it glides
    stop_m = np.linalg.norm(velocity) ** 2 / (2.0 * brake)  # v^2 / 2a ahead, along v
    direction = velocity / np.linalg.norm(velocity)
    np.testing.assert_allclose(track[-1, :2], stop_m * direction, atol=0.9 * DT)
    step_speed = np.linalg.norm(np.diff(track[:, :2], axis=0), axis=1) / DT
    assert np.all(np.diff(step_speed) <= 1e-12)  # never speeds up
    down = t > glide_s + DT
    assert np.diff(track[down, 2]).min() == pytest.approx(-speed * DT)
    assert track[-1, 2] == 1.0  # down to its height, and stays
    descent.going[0] = False  # not setting down: the target is left alone
    before = target.copy()
    lower_target(descent, target)
    np.testing.assert_array_equal(target, before)
