"""The potentials of J2 and the planner's gradient, against finite differences."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tetherlift.plan.cost import cost_gradient, level_term, payload_inside_term
from tetherlift.plan.footprint import footprint_term, swept_center
from tetherlift.plan.formation import start_ring
from tetherlift.plan.gains import PlannerGains, make_planner_params
from tetherlift.plan.potentials import RHO_FLOOR_M, repulsion, spacing_band, target_bowl
from tetherlift.vehicles import UavTeam

START = np.array([[5.0, 3.0, 5.0], [4.0, -4.0, 5.0], [-6.0, -6.0, 5.0], [-1.0, 7.0, 5.0]])
OBSTACLE_CENTER = np.array([[2.0, 9.0], [-3.0, -2.0], [8.0, 0.5]])
OBSTACLE_RADIUS = np.array([2.0, 1.0, 1.5])
TARGET = np.array([12.0, 70.0, 7.0])


# static: a moving cylinder's swept point is held in the footprint's gradient (see
# plan.footprint), which finite differences of the value would not hold
OBSTACLE_VELOCITY = np.zeros((3, 2))
OFFSET = np.array([0.4, -0.7])  # the payload's estimated xy offset from the centroid
TEAM = UavTeam.build(4, mass=4.0)


def params(footprint=True, **gains):
    """The packed gains of the footprint form (``footprint``) or the printed centroid form."""
    return make_planner_params(
        PlannerGains(team_footprint=footprint, **gains), TEAM, START, 1e-3
    ).params


def j2_and_gradient(pp, pos, parts=None):
    grad, parts = np.zeros_like(pos), np.zeros(3) if parts is None else parts
    j2 = cost_gradient(
        pp,
        pos,
        OBSTACLE_CENTER,
        OBSTACLE_VELOCITY,
        OBSTACLE_RADIUS,
        TARGET,
        OFFSET,
        grad,
        np.zeros(3),
        np.zeros(5),
        parts,
    )
    assert j2 == pytest.approx(parts.sum())
    return j2, grad


def footprint_value(pp, pos):
    """The footprint terms of J2 alone (moving cylinders as seen from the centroid)."""
    c = pos[:, :2].mean(axis=0)
    total = 0.0
    for k in range(len(OBSTACLE_RADIUS)):
        qx, qy = swept_center(OBSTACLE_CENTER, OBSTACLE_VELOCITY, k, pp.obstacle_horizon, *c)
        total += footprint_term(
            pp,
            pos,
            OFFSET,
            qx,
            qy,
            OBSTACLE_RADIUS[k],
            0.3,
            pp.c * 4,
            np.zeros((4, 3)),
            np.zeros(5),
        )
    return total


def numeric_gradient(f, pos, h=1e-6):
    out = np.zeros_like(pos)
    for i in range(pos.shape[0]):
        for a in range(3):
            up, down = pos.copy(), pos.copy()
            up[i, a] += h
            down[i, a] -= h
            out[i, a] = (f(up) - f(down)) / (2 * h)
    return out


@pytest.mark.parametrize("footprint", [True, False])
@settings(max_examples=40, deadline=None)
@given(offsets=st.lists(st.floats(-2.5, 2.5), min_size=12, max_size=12))
def test_cost_gradient_matches_finite_differences(footprint, offsets):
    """Every term is the exact gradient of its potential, except the footprint's, whose part
    that sums to zero over the team (its shape) is applied at 1/n of its weight (the centroid
    form has no such part)."""
    pp = params(footprint)
    pos = START + np.array(offsets).reshape(4, 3)
    _, grad = j2_and_gradient(pp, pos)
    total = numeric_gradient(lambda p: j2_and_gradient(pp, p)[0], pos)
    foot = numeric_gradient(lambda p: footprint_value(pp, p), pos)
    common = foot.mean(axis=0, keepdims=True)
    expected = total - foot + common + (foot - common) / 4.0
    scale = 1.0 + np.abs(total).max()
    np.testing.assert_allclose(grad, expected, rtol=1e-5, atol=1e-5 * scale)


@pytest.mark.parametrize("footprint", [True, False])
@settings(max_examples=40, deadline=None)
@given(scale=st.floats(0.2, 3.0), shift_x=st.floats(-20.0, 20.0), shift_y=st.floats(-20.0, 20.0))
def test_skipping_far_cylinders_changes_nothing(footprint, scale, shift_x, shift_y):
    """cost_gradient skips a cylinder out of reach of the whole team; its obstacle part still
    equals every term summed without the skip (each UAV's and the team's, whose range is
    longer in the centroid form)."""
    pp = params(footprint)
    pos = START * np.array([scale, scale, 1.0]) + np.array([shift_x, shift_y, 0.0])
    parts = np.zeros(3)
    j2_and_gradient(pp, pos, parts)
    own = 0.0
    for i in range(4):
        for k in range(len(OBSTACLE_RADIUS)):
            gap = np.linalg.norm(pos[i, :2] - OBSTACLE_CENTER[k]) - OBSTACLE_RADIUS[k] - 0.3
            own += (1.0 - pp.c) * repulsion(gap, pp.obstacle_range, pp.obstacle_gain)[0]
    assert parts[1] == pytest.approx(own + footprint_value(pp, pos), rel=1e-12, abs=1e-12)


def test_the_team_terms_range_reaches_as_far_past_the_formations_edge_in_both_forms():
    """The footprint's clearance counts the formation's extent, the centroid's does not: by
    default the centroid form's range adds the start formation's reach, so both see a
    cylinder at the same distance from the formation's edge. A range given is kept."""
    xy = START[:, :2] - START[:, :2].mean(axis=0)
    reach = np.linalg.norm(xy, axis=1).max()
    footprint, centroid = params(True), params(False)
    assert footprint.team_obstacle_range == footprint.obstacle_range
    assert centroid.obstacle_range == footprint.obstacle_range
    assert centroid.team_obstacle_range == pytest.approx(centroid.obstacle_range + reach)
    assert centroid.team_obstacle_gain > footprint.team_obstacle_gain  # same push at mid-range
    given_range = params(False, team_obstacle_range_m=2.0, obstacle_range_m=1.0)
    assert (given_range.team_obstacle_range, given_range.obstacle_range) == (2.0, 1.0)
    assert params(False, obstacle_range_m=1.0).team_obstacle_range == pytest.approx(1.0 + reach)


def test_every_term_of_j2_is_exercised_by_the_gradient_check():
    """Each part of J2 (spacing, obstacles per UAV and for the footprint, target) is active
    at the squeezed start, so the finite-difference check above sees each."""
    pp = params()
    squeezed = START * np.array([0.4, 0.4, 1.0])
    parts = np.zeros(3)
    j2_and_gradient(pp, squeezed, parts)
    assert np.all(parts > 0.0)  # spacing, obstacles and target
    assert footprint_value(pp, squeezed) > 0.0
    individual = parts[1] - footprint_value(pp, squeezed)
    assert individual > 0.0


def test_the_start_ring_runs_counter_clockwise_and_measures_its_inradius():
    # START's UAVs by angle about their centroid (-0.5, 0): 0 (35 deg), 3 (99 deg),
    # 2 (-133 deg, i.e. 227), 1 (-52 deg, i.e. 308)
    ring_next, _inradius = start_ring(START)
    assert ring_next.tolist() == [3, 0, 1, 2]
    square = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [-1.0, -1.0, 0.0], [1.0, -1.0, 0.0]])
    assert start_ring(square)[1] == pytest.approx(1.0)
    line = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert start_ring(line)[1] == 0.0


def payload_inside_value(pp, pos, offset):
    return payload_inside_term(pp, pos, offset, np.zeros_like(pos))


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-2.0, 2.0), min_size=12, max_size=12),
    st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0)),
)
def test_the_payload_inside_spring_has_the_gradient_of_its_value(offsets, payload_offset):
    """The payload point is the desired centroid plus the offset, so the gradient is exact;
    the offsets put it near, on and over the edges."""
    pp = params()
    pos = START + np.array(offsets).reshape(4, 3)
    off = np.array(payload_offset)
    grad = np.zeros_like(pos)
    value = payload_inside_term(pp, pos, off, grad)
    numeric = numeric_gradient(lambda p: payload_inside_value(pp, p, off), pos)
    np.testing.assert_allclose(grad, numeric, rtol=1e-5, atol=1e-6 * (1.0 + np.abs(numeric).max()))
    assert value >= 0.0


def test_the_payload_inside_spring_is_silent_at_the_centre_and_pulls_an_edge_out():
    pp = params()
    assert payload_inside_value(pp, START, np.zeros(2)) == 0.0
    # the payload out over the edge from UAV 0 (5, 3) to UAV 3 (-1, 7): a descent step moves
    # those two away from it, so the edge passes beyond the payload
    edge_mid = 0.5 * (START[0, :2] + START[3, :2]) - START[:, :2].mean(axis=0)
    grad = np.zeros_like(START)
    assert payload_inside_term(pp, START, 1.1 * edge_mid, grad) > 0.0
    outward = edge_mid / np.linalg.norm(edge_mid)
    assert -grad[0, :2] @ outward > 0.0 and -grad[3, :2] @ outward > 0.0
    step = START - 1e-3 * grad
    assert payload_inside_value(pp, step, 1.1 * edge_mid) < payload_inside_value(
        pp, START, 1.1 * edge_mid
    )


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
    args = (0.6, 3.0, 9.0, 5.0, 5.0, 2.0, 0.0)  # contact, d_min, d_max, rest, gains (no shape)
    for d in (3.0, 5.0, 9.0):
        assert spacing_band(d, d, *args) == (0.0, 0.0, 0.0)
    assert spacing_band(2.0, 2.0, *args)[1] < 0.0  # too close: the cost falls as d grows
    assert spacing_band(10.0, 10.0, *args) == pytest.approx((1.0, 0.0, 2.0))  # 2/2 * 1^2
    # the spring acts on the horizontal distance: a UAV may climb above its neighbour
    assert spacing_band(12.0, 9.0, *args) == (0.0, 0.0, 0.0)
    # the weak shape spring pulls back towards the start distance (rest = 5 m)
    shaped = (0.6, 3.0, 9.0, 5.0, 5.0, 2.0, 0.1)
    assert spacing_band(4.0, 4.0, *shaped)[2] == pytest.approx(-0.1)
    assert spacing_band(6.0, 6.0, *shaped)[2] == pytest.approx(0.1)


def spacing_by_pair(pp, pos):
    """J2's spacing part summed pair by pair in Python, both orders of each (as in (3)), each
    pair's band (its wall and springs) from its own parameters."""
    total = 0.0
    for i in range(len(pos)):
        for j in range(len(pos)):
            if i == j:
                continue
            d = np.linalg.norm(pos[i] - pos[j])
            flat = np.linalg.norm(pos[i, :2] - pos[j, :2])
            contact = pp.body_radius[i] + pp.body_radius[j]
            band = (pp.spacing_min[i, j], pp.spacing_max[i, j], pp.spacing_rest[i, j])
            gains = (pp.spacing_gain[i, j], pp.spacing_spring, pp.spacing_shape)
            total += spacing_band(d, flat, contact, *band, *gains)[0]
    return total


@settings(max_examples=40, deadline=None)
@given(
    squeeze=st.floats(0.05, 2.0), offsets=st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12)
)
def test_the_spacing_part_sums_every_pairs_wall_and_springs(squeeze, offsets):
    """cost_gradient adds up each ordered pair's wall (squeezed: some inside their band's
    lower edge) and springs (stretched: beyond its upper edge), and its gradient is that of
    the sum."""
    pp = params()
    pos = START * np.array([squeeze, squeeze, 1.0]) + np.array(offsets).reshape(4, 3)
    parts = np.zeros(3)
    j2_and_gradient(pp, pos, parts)
    assert parts[0] == pytest.approx(spacing_by_pair(pp, pos), rel=1e-9)
    squeezed = START * np.array([0.3, 0.3, 1.0])
    _, grad = j2_and_gradient(pp, squeezed)
    total = numeric_gradient(lambda p: j2_and_gradient(pp, p)[0], squeezed)
    foot = numeric_gradient(lambda p: footprint_value(pp, p), squeezed)
    common = foot.mean(axis=0, keepdims=True)
    expected = total - foot + common + (foot - common) / 4.0
    np.testing.assert_allclose(grad, expected, rtol=1e-5, atol=1e-5 * (1.0 + np.abs(total).max()))


def test_target_pull_is_bounded_by_its_gain_and_linear_near_the_target():
    gain, knee = 35.0, 3.0
    far = target_bowl(1e4, gain, knee)[1]
    assert far < gain and far == pytest.approx(gain, rel=1e-6)
    near = target_bowl(1e-3, gain, knee)[1]
    assert near == pytest.approx(gain * 1e-3 / knee, rel=1e-6)
    assert target_bowl(0.0, gain, knee) == (0.0, 0.0)


def test_far_from_the_target_the_planner_cruises_at_the_approach_speed():
    """The admittance model (5) with F1 at zero (no tensions) and the target 1 km away: the
    desired centroid settles at the cruise speed the gains were asked for."""
    from tetherlift.contracts import make_observation_arrays
    from tetherlift.observation import Observation
    from tetherlift.plan.planner import FormationPlanner

    planner = FormationPlanner(TEAM, START, PlannerGains(approach_speed_m_s=1.5))
    arrays = make_observation_arrays(4, 0)
    arrays.target[:] = [0.0, 1000.0, 5.0]
    zero = np.zeros((4, 3))
    for _ in range(20_000):  # 20 s
        arrays.uav_pos[:] = planner.state.pos  # perfect tracking
        ref = planner.update(Observation.snapshot(arrays), zero, zero)
    speed = np.linalg.norm(ref.vel.mean(axis=0))
    assert speed == pytest.approx(1.5, rel=1e-3)


def level_value(pp, pos):
    return level_term(pp, pos, np.zeros_like(pos))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4), st.floats(-5.0, 5.0))
def test_the_level_spring_has_the_gradient_of_its_value(heights, climb):
    """Height changes inside, on and beyond the free band; the whole team climbing
    (``climb``) changes nothing."""
    start = START.copy()
    start[:, 2] += [0.0, 1.0, -0.5, 0.3]  # offsets of their own to hold
    pp = make_planner_params(PlannerGains(keep_level=True), TEAM, start, 1e-3).params
    pos = start.copy()
    pos[:, 2] += np.array(heights) + climb
    grad = np.zeros_like(pos)
    value = level_term(pp, pos, grad)
    numeric = numeric_gradient(lambda p: level_value(pp, p), pos)
    np.testing.assert_allclose(grad, numeric, rtol=1e-5, atol=1e-6 * (1.0 + np.abs(numeric).max()))
    assert np.all(grad[:, :2] == 0.0) and abs(grad[:, 2].sum()) < 1e-9 * (1 + value)
    lifted = pos.copy()
    lifted[:, 2] += 2.0
    assert level_value(pp, lifted) == pytest.approx(value, rel=1e-12, abs=1e-12)


def test_the_level_spring_leaves_its_band_free_and_is_off_by_default():
    start = START.copy()
    start[:, 2] += [0.0, 1.0, -0.5, 0.3]
    pp = make_planner_params(PlannerGains(keep_level=True), TEAM, start, 1e-3).params
    band = pp.level_tolerance
    assert band > 0.0 and pp.level_spring > 0.0
    inside = start.copy()
    inside[:, 2] += 0.9 * band * np.array([1.0, -1.0, 0.0, 0.0])  # mean height unchanged
    assert level_value(pp, inside) == 0.0
    beyond = start.copy()
    beyond[:, 2] += 3.0 * band * np.array([1.0, -1.0, 0.0, 0.0])
    grad = np.zeros_like(beyond)
    assert level_term(pp, beyond, grad) > 0.0
    assert grad[0, 2] > 0.0 > grad[1, 2]  # a descent step brings both back
    paper = make_planner_params(PlannerGains(), TEAM, start, 1e-3).params
    assert paper.level_spring == 0.0 and level_value(paper, beyond) == 0.0
