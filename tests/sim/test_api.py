"""The simulator's inputs beyond thrust and torque: a force on the payload, kinematic UAVs,
inputs that change every step; and the mass ratios it accepts, solved accurately."""

import numpy as np
import pytest
from scipy.optimize import nnls

from tests.conftest import ring
from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam
from tetherlift.sim.params import MASS_RATIO_LIMIT


def _slack_team(**kw) -> Simulator:
    """Three UAVs 5 m up with 8 m cables over a 2 kg payload at z = 0: every cable slack."""
    return Simulator(
        UavTeam.build(3, mass=1.0),
        Payload(2.0),
        Cables.build([8.0, 8.0, 8.0]),
        uav_positions=ring(3, 1.0, 5.0),
        payload_position=[0.0, 0.0, 0.0],
        **kw,
    )


def test_a_force_on_the_payload_accelerates_it_as_newton_says():
    sim = _slack_team()
    weight = 2.0 * GRAVITY_M_S2
    state = sim.advance(500, sim.team.weight, payload_force=[0.0, 0.0, 2.0 * weight])
    t = state.time
    assert np.allclose(state.payload_pos, [0.0, 0.0, 0.5 * GRAVITY_M_S2 * t**2], atol=1e-12)
    assert np.allclose(state.payload_vel, [0.0, 0.0, GRAVITY_M_S2 * t], atol=1e-12)
    state = sim.advance(100, sim.team.weight)  # the push lasted for that call only
    assert state.payload_vel[2] < GRAVITY_M_S2 * t


def test_kinematic_uavs_hold_still_or_follow_their_acceleration_exactly():
    sim = _slack_team(kinematic=[True, False, False])
    start = sim.state.uav_pos
    state = sim.advance(300, sim.team.weight * 0.0)  # no thrust: the free ones fall
    assert np.array_equal(state.uav_pos[0], start[0])
    assert state.uav_pos[1, 2] < start[1, 2] - 0.3
    accel = np.zeros((3, 3))
    accel[0] = [0.5, 0.0, -0.2]
    t0, p0, v0 = state.time, state.uav_pos[0], state.uav_vel[0]
    state = sim.advance(400, sim.team.weight, uav_accel=accel)
    t = state.time - t0
    assert np.allclose(state.uav_pos[0], p0 + v0 * t + 0.5 * accel[0] * t**2, atol=1e-12)
    with pytest.raises(ConfigError, match="uav_accel: only kinematic UAVs"):
        _slack_team().step(np.zeros(3), uav_accel=np.ones((3, 3)))


def test_payload_hung_from_kinematic_uavs_settles_on_the_static_tensions():
    uavs = np.array([[2.0, 0.0, 6.0], [-1.0, 1.5, 6.5], [-1.0, -2.0, 5.5]])
    sim = Simulator(
        UavTeam.build(3, mass=1.0),
        Payload(3.0, drag=4.0),  # drag damps the swing
        Cables.build([6.0, 6.5, 6.2]),
        uav_positions=uavs,
        kinematic=[True, True, True],
    )
    for _ in range(20):
        state = sim.advance(1000, np.zeros(3))
    directions = (state.uav_pos - state.payload_pos).T
    directions /= np.linalg.norm(directions, axis=0)
    expected, residual = nnls(directions, [0.0, 0.0, 3.0 * GRAVITY_M_S2])
    assert residual < 1e-9
    assert np.allclose(np.linalg.norm(state.tension, axis=1), expected, rtol=1e-6)
    assert np.array_equal(state.uav_pos, uavs)


def test_per_step_inputs_run_compiled_as_the_same_steps_one_by_one():
    rng = np.random.default_rng(4)
    steps = 300
    thrust = 9.81 + rng.normal(0.0, 1.0, (steps, 3))
    torque = rng.normal(0.0, 1e-3, (steps, 3, 3))
    push = rng.normal(0.0, 5.0, (steps, 3))
    one_by_one, compiled = _slack_team(), _slack_team()
    for k in range(steps):
        one_by_one.step(thrust[k], torque[k], payload_force=push[k])
    end = compiled.advance(steps, thrust, torque, payload_force=push)
    for name in ("uav_pos", "uav_vel", "euler", "payload_pos", "payload_vel", "tension"):
        assert np.array_equal(getattr(end, name), getattr(one_by_one.state, name)), name
    with pytest.raises(ConfigError, match="thrust"):
        compiled.advance(10, thrust)  # 300 rows for 10 steps


@pytest.mark.parametrize("n, heavy", [(4, "uav"), (32, "uav"), (4, "payload")])
def test_the_accepted_mass_ratios_solve_the_tensions_to_1e_5(n, heavy):
    ratio = MASS_RATIO_LIMIT / n
    uav_kg, payload_kg = (ratio, 1.0) if heavy == "uav" else (1.0, ratio)
    radius = 0.5 * np.sqrt(n) + 2.0
    uavs = ring(n, radius, 5.0)
    lengths = np.linalg.norm(uavs, axis=1)
    sim = Simulator(
        UavTeam.build(n, mass=uav_kg, thrust_max=1e12),
        Payload(payload_kg),
        Cables.build(lengths),
        uav_positions=uavs,
        payload_position=[0.0, 0.0, 0.0],
    )
    q = uavs / lengths[:, None]
    tension = payload_kg * GRAVITY_M_S2 / (n * q[0, 2])  # by symmetry
    state = sim.advance(2000, sim.team.weight, None, tension * q)  # the UAVs held at rest
    assert np.allclose(np.linalg.norm(state.tension, axis=1), tension, rtol=1e-5)


def test_heavier_teams_are_refused_by_name():
    with pytest.raises(ConfigError, match=r"payload\.mass: .* times lighter than the heaviest UAV"):
        Simulator(
            UavTeam.build(4, mass=1.0),
            Payload(2.0 / MASS_RATIO_LIMIT),
            Cables.build([5.0] * 4),
            uav_positions=ring(4, 3.0, 4.0),
        )
    sim = _slack_team()
    with pytest.raises(ConfigError, match=r"payload\.mass"):
        sim.set_payload_mass(1e-8)
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["payload"]["mass"] = 1e-6
    with pytest.raises(ConfigError, match=r"^scenario: payload\.mass: "):
        validate_scenario(data)
