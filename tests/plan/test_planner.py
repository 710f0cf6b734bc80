"""The admittance planner in closed loop: F1 equalises the tensions (with this package's
sign, not the printed one), and the team reaches the target and stops."""

import numpy as np
import pytest

from tests.conftest import PAPER_UAVS, paper_simulator
from tetherlift.contracts import make_observation_arrays
from tetherlift.loop import ClosedLoop
from tetherlift.plan.gains import PlannerGains
from tetherlift.plan.planner import FormationPlanner
from tetherlift.vehicles import UavTeam


def j1_of(log):
    gamma = np.linalg.norm(log.tension, axis=2)
    return np.sum((gamma - gamma.mean(axis=1, keepdims=True)) ** 2, axis=1)


def hover_with_f1(sign: int, seconds: float):
    """The paper team hovering under F1 alone: the target is the start centroid, and the
    spacing band is wide open."""
    sim = paper_simulator("inextensible")
    gains = PlannerGains(
        tension_sharing_sign=sign, spacing_min_m=1.0, spacing_max_m=100.0, share_scale=1.0
    )
    loop = ClosedLoop(sim, planner=gains, target=PAPER_UAVS.mean(axis=0), plan_start_s=2.0)
    return loop.run(seconds)


def test_j1_falls_under_f1_with_this_packages_sign():
    log = hover_with_f1(+1, 20.0)
    j1 = j1_of(log)
    start = j1[np.argmax(log.planning)]
    assert start > 20.0  # the paper's start shares the load unequally
    assert j1[log.time > 15.0].mean() < 0.01 * start


def test_the_printed_sign_of_f1_does_not_equalise_the_tensions():
    log = hover_with_f1(-1, 8.0)
    j1 = j1_of(log)
    start = j1[np.argmax(log.planning)]
    assert j1[log.time > 6.0].mean() > 0.5 * start


@pytest.mark.parametrize("plan_every", [1, 10])
def test_without_obstacles_the_team_reaches_the_target_stops_and_shares_the_load(plan_every):
    """At the control rate and at a tenth of it (100 Hz planning)."""
    sim = paper_simulator("inextensible")
    target = PAPER_UAVS.mean(axis=0) + np.array([6.0, 18.0, 1.0])
    loop = ClosedLoop(sim, planner=PlannerGains(plan_every=plan_every), target=target)
    log = loop.run(45.0)
    centroid = log.uav_pos[-1].mean(axis=0)
    assert np.linalg.norm(centroid - target) < 0.05
    assert np.linalg.norm(log.uav_vel[-1], axis=1).max() < 0.01
    gamma = np.linalg.norm(log.tension[-1], axis=1)
    assert (gamma.max() - gamma.min()) / gamma.mean() < 0.01
    # the planner's reference is smooth enough to track
    assert np.linalg.norm(log.uav_pos - log.ref_pos, axis=2)[log.time > 5.0].max() < 0.3


def test_the_planner_reads_observations_only():
    planner = FormationPlanner(UavTeam.build(4, mass=4.0), PAPER_UAVS)
    with pytest.raises(TypeError, match="Observation"):
        planner.update(make_observation_arrays(4, 0), np.zeros((4, 3)), np.zeros((4, 3)))


def test_f1_is_the_sharing_law_with_its_cap_and_slack_creep():
    """The planner's first acceleration with F1, minus the same planner's without it
    (``share_scale = 0``), is k1 F1 of (7) as this package states it, computed here from the
    formula: kappa (Gamma_ave - Gamma_i) along the regularised cable direction, capped, the
    cap shrunk for the slack cable (UAV 3) to SLACK_CREEP."""
    from tetherlift.observation import Observation
    from tetherlift.plan.admittance import SLACK_CREEP

    team = UavTeam.build(4, mass=4.0)
    arrays = make_observation_arrays(4, 0)
    arrays.uav_pos[:] = PAPER_UAVS
    arrays.target[:] = [12.0, 70.0, 7.0]
    tension = np.array([[1.0, 0.5, 20.0], [0.0, -1.0, 10.0], [-2.0, 0.0, 30.0], [0, 0, 0.0]])
    observation = Observation.snapshot(arrays)
    free = 1e6  # m/s^2: no acceleration limit, so the difference is F1's alone
    with_f1 = FormationPlanner(team, PAPER_UAVS, PlannerGains(max_accel_m_s2=free))
    without = FormationPlanner(team, PAPER_UAVS, PlannerGains(max_accel_m_s2=free, share_scale=0.0))
    acc = with_f1.update(observation, tension, np.zeros((4, 3))).acc.copy()
    acc0 = without.update(observation, tension, np.zeros((4, 3))).acc
    pp = with_f1.params
    gamma = np.linalg.norm(tension, axis=1)
    mean = gamma.mean()
    lifted = tension + [0.0, 0.0, pp.slack_blend * mean]
    u = lifted / np.linalg.norm(lifted, axis=1, keepdims=True)
    kappa = pp.share_gain * (pp.k2 + pp.k1 * pp.k3) / (pp.k1 * pp.weight)
    cap = pp.max_share * np.clip(gamma / mean, SLACK_CREEP, 1.0)
    share = np.clip(kappa * (mean - gamma), -cap, cap)
    assert share[3] == pytest.approx(pp.max_share * SLACK_CREEP)  # the slack UAV creeps
    np.testing.assert_allclose(acc - acc0, pp.k1 * share[:, None] * u, rtol=1e-12, atol=1e-12)
    assert acc[3, 2] > acc0[3, 2]  # the slack cable's UAV climbs


def test_a_python_loop_of_the_public_parts_reproduces_the_compiled_loop():
    """Sensor -> FormationPlanner -> FlightStack -> air separation -> Simulator.step, one
    Python call each per step (how a user swaps in their own controller), gives the compiled
    loop's trajectory."""
    from tetherlift.contracts import AirSignals, make_estimate_arrays
    from tetherlift.control import FlightStack
    from tetherlift.estimation.air_separation import AirSeparation, separate_air
    from tetherlift.loop.sensing import Sensor

    target = (12.0, 70.0, 7.0)
    steps = 400
    compiled = ClosedLoop(paper_simulator(), planner=PlannerGains(), target=target)
    log = compiled.run(steps * 1e-3, log_every=1)

    sim = paper_simulator()
    sensor = Sensor(sim, target=target)
    stack = FlightStack(sim.team)
    planner = FormationPlanner(sim.team, sim.state.uav_pos)
    air_params, air_state = AirSeparation().build(sim.team, sim.dt)
    cable = make_estimate_arrays(sim.n)  # the cables' share of the stack's estimates
    for _ in range(steps):
        observation = sensor.observe()
        ref = planner.update(observation, cable.tension, cable.tension_rate)
        thrust, torque = stack.update(observation, ref)
        separate_air(air_params, air_state, AirSignals(ref, stack.estimates, cable))
        sensor.record_commands(thrust, torque)
        state = sim.step(thrust, torque)
    np.testing.assert_allclose(state.uav_pos, log.uav_pos[-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(ref.pos, log.ref_pos[-1], rtol=0, atol=1e-9)


def test_compiling_the_loop_does_not_advance_it():
    sim = paper_simulator()
    loop = ClosedLoop(sim, planner=PlannerGains(), target=(12.0, 70.0, 7.0))
    before = sim.state
    loop.compile()
    assert len(loop.stack.runner.run_steps.signatures) == 1  # compiled (or loaded) for these
    after = sim.state
    assert after.time == before.time == 0.0 and after.step == 0
    np.testing.assert_array_equal(after.uav_pos, before.uav_pos)
    assert not loop.planner.state.started[0]


def test_a_slack_cable_creeps_taut_at_a_quarter_of_the_share_cap():
    """F1's cap shrinks with a UAV's share of the mean tension, to SLACK_CREEP of it for a
    slack cable: at the full cap an inextensible cable snaps taut at speed and chatters."""
    from tetherlift.observation import Observation
    from tetherlift.plan.admittance import SLACK_CREEP

    planner = FormationPlanner(UavTeam.build(4, mass=4.0), PAPER_UAVS)
    arrays = make_observation_arrays(4, 0)
    arrays.uav_pos[:] = PAPER_UAVS
    arrays.target[:] = PAPER_UAVS.mean(axis=0)
    # cable 1 slack, cable 2 at 60 % of the mean (30 N): both below the mean, both capped
    tension = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 18.0], [0.0, 0.0, 51.0], [0.0, 0.0, 51.0]])
    planner.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
    f1 = np.linalg.norm(planner.state.force1, axis=1)
    cap = planner.params.max_share
    assert f1[0] == pytest.approx(SLACK_CREEP * cap)
    assert f1[1] == pytest.approx(0.6 * cap)


def test_a_moving_cylinder_is_planned_around_where_it_will_be():
    """One step of the planner, the same scene but for the cylinder's velocity: coming
    towards the team it pushes the formation's first acceleration, still it does not (out of
    reach now, in reach within the obstacle horizon)."""
    from tetherlift.observation import Observation

    team = UavTeam.build(4, mass=4.0)
    accelerations = []
    for velocity in (None, (0.0, 0.0), (0.0, -2.0)):  # no cylinder, static, coming
        arrays = make_observation_arrays(4, 0 if velocity is None else 1)
        arrays.uav_pos[:] = PAPER_UAVS
        arrays.target[:] = [0.0, 70.0, 5.0]
        if velocity is not None:
            arrays.obstacle_center[0] = [0.0, 14.0]
            arrays.obstacle_radius[0] = 1.0
            arrays.obstacle_velocity[0] = velocity
        planner = FormationPlanner(team, PAPER_UAVS, PlannerGains())
        tension = np.tile([0.0, 0.0, 15.0], (4, 1))
        ref = planner.update(Observation.snapshot(arrays), tension, np.zeros((4, 3)))
        accelerations.append(ref.acc.copy())
    clear, static, moving = accelerations
    np.testing.assert_array_equal(static, clear)  # out of reach where it is
    assert np.abs(moving - static).max() > 1e-3  # in reach where it will be


def test_the_cost_slots_are_the_logs_columns_in_order():
    from tetherlift.contracts import PLANNER_COST_TERMS, CostTerm

    assert [t.name.lower() for t in CostTerm] == [t.lower() for t in PLANNER_COST_TERMS]
    assert [int(t) for t in CostTerm] == list(range(len(PLANNER_COST_TERMS)))
