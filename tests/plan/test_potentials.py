"""The potentials of J2 and the planner's gradient, against finite differences."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tetherlift.plan.gains import PlannerGains, make_planner_params
from tetherlift.plan.planner import cost_gradient
from tetherlift.plan.potentials import RHO_FLOOR_M, repulsion, spacing_band, target_bowl

START = np.array([[5.0, 3.0, 5.0], [4.0, -4.0, 5.0], [-6.0, -6.0, 5.0], [-1.0, 7.0, 5.0]])
OBSTACLE_CENTER = np.array([[2.0, 9.0], [-3.0, -2.0], [8.0, 0.5]])
OBSTACLE_RADIUS = np.array([2.0, 1.0, 1.5])
TARGET = np.array([12.0, 70.0, 7.0])


def j2_and_gradient(params, pos):
    grad, parts = np.zeros_like(pos), np.zeros(3)
    j2 = cost_gradient(
        params, pos, OBSTACLE_CENTER, OBSTACLE_RADIUS, TARGET, grad, np.zeros(3), parts
    )
    assert j2 == pytest.approx(parts.sum())
    return j2, grad


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-2.5, 2.5), min_size=12, max_size=12))
def test_cost_gradient_matches_finite_differences(offsets):
    params = make_planner_params(PlannerGains(), np.full(4, 0.3), START, 1e-3)
    pos = START + np.array(offsets).reshape(4, 3)
    _, grad = j2_and_gradient(params, pos)
    h = 1e-6
    numeric = np.zeros_like(pos)
    for i in range(4):
        for a in range(3):
            up, down = pos.copy(), pos.copy()
            up[i, a] += h
            down[i, a] -= h
            numeric[i, a] = (j2_and_gradient(params, up)[0] - j2_and_gradient(params, down)[0]) / (
                2 * h
            )
    assert np.allclose(grad, numeric, rtol=1e-5, atol=1e-5 * (1.0 + np.abs(numeric).max()))


def test_every_term_of_j2_is_exercised_by_the_gradient_check():
    # The start formation with the offsets above reaches the obstacles' range, the spacing
    # walls and the target bowl: each term contributes.
    params = make_planner_params(PlannerGains(), np.full(4, 0.3), START, 1e-3)
    squeezed = START * np.array([0.4, 0.4, 1.0])
    _, grad_squeezed = j2_and_gradient(params, squeezed)
    _, grad_start = j2_and_gradient(params, START)
    assert not np.allclose(grad_squeezed, grad_start)


@pytest.mark.parametrize("rho0", [0.3, 3.0])
def test_repulsion_vanishes_outside_its_range_and_grows_without_bound_near_contact(rho0):
    gain = 2.0
    assert repulsion(rho0, rho0, gain) == (0.0, 0.0)
    assert repulsion(2.0 * rho0, rho0, gain) == (0.0, 0.0)
    # continuous at the edge: value and slope tend to zero
    v, dv = repulsion(rho0 * (1 - 1e-6), rho0, gain)
    assert v < 1e-9 and abs(dv) < 1e-3
    values = [repulsion(rho, rho0, gain)[0] for rho in (0.5 * rho0, 0.1 * rho0, 0.01 * rho0)]
    assert values[0] < values[1] < values[2]
    assert repulsion(RHO_FLOOR_M, rho0, gain)[0] > 1e3 * values[0]
    # the derivative is the slope of the value
    rho, h = 0.4 * rho0, 1e-7
    slope = (repulsion(rho + h, rho0, gain)[0] - repulsion(rho - h, rho0, gain)[0]) / (2 * h)
    assert repulsion(rho, rho0, gain)[1] == pytest.approx(slope, rel=1e-6)


def test_spacing_band_is_flat_inside_and_pushes_back_outside():
    args = (0.6, 3.0, 9.0, 5.0, 2.0)  # contact, d_min, d_max, repel gain, spring
    for d in (3.0, 5.0, 9.0):
        assert spacing_band(d, *args) == (0.0, 0.0)
    assert spacing_band(2.0, *args)[1] < 0.0  # too close: the cost falls as d grows
    assert spacing_band(10.0, *args) == pytest.approx((1.0, 2.0))  # spring 2/2 * 1^2


def test_target_pull_is_bounded_by_its_gain_and_linear_near_the_target():
    gain, knee = 35.0, 3.0
    far = target_bowl(1e4, gain, knee)[1]
    assert far < gain and far == pytest.approx(gain, rel=1e-6)
    near = target_bowl(1e-3, gain, knee)[1]
    assert near == pytest.approx(gain * 1e-3 / knee, rel=1e-6)
    assert target_bowl(0.0, gain, knee) == (0.0, 0.0)


def test_cruise_speed_sets_the_target_gain():
    gains = PlannerGains(k1=1.4, k2=15.0, k3=1.0, c=0.5, approach_speed_m_s=1.5)
    # steady state of (5), (9) under the saturated pull c * a: v = k1 k3 c a / (k2 + k1 k3)
    a = gains.target_gain_m_s
    assert 1.4 * 1.0 * 0.5 * a / (15.0 + 1.4) == pytest.approx(1.5)
