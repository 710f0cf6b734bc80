"""Scenario files reach what the simulator has: elastic cable parameters, the SO(3) attitude
model, payload drag, per-UAV airframes (a mixed team), cylinders on waypoints; and a list key
left empty means an empty list."""

import numpy as np
import pytest
import yaml

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import build_loop, build_simulator, fly
from tetherlift.sim.params import AttitudeModel


def _paper(**changes) -> dict:
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data.update(changes)
    return data


def test_elastic_cables_take_their_stiffness_and_damping():
    data = _paper(
        cables={
            "lengths": [7.68, 7.55, 9.84, 8.66],
            "model": "elastic",
            "stiffness_n_m": [1e4, 2e4, 3e4, 4e4],
            "damping_n_s_m": 20.0,
        }
    )
    sim = build_simulator(validate_scenario(data))
    assert np.array_equal(sim.cables.stiffness, [1e4, 2e4, 3e4, 4e4])
    assert np.array_equal(sim.cables.damping, [20.0] * 4)
    data["cables"]["model"] = "inextensible"
    with pytest.raises(
        ConfigError, match=r"^scenario: cables\.stiffness_n_m: only elastic cables have it"
    ):
        validate_scenario(data)
    data["cables"].update(model="elastic", stiffness_n_m=[1e4])
    with pytest.raises(ConfigError, match="stiffness_n_m: 1 values for 4 cables"):
        validate_scenario(data)


def test_attitude_model_and_payload_drag_reach_the_simulator():
    data = _paper(attitude_model="so3")
    data["payload"]["drag_n_s_m"] = 0.7
    sim = build_simulator(validate_scenario(data))
    assert sim.attitude_model == AttitudeModel.SO3 and sim.payload.drag == 0.7
    with pytest.raises(ConfigError, match="attitude_model"):
        validate_scenario(_paper(attitude_model="quaternion"))
    moved = _paper(wind={"mean_m_s": [1.0, 0.0, 0.0], "payload_drag_n_s_m": 0.5})
    with pytest.raises(ConfigError, match=r"moved to payload\.drag_n_s_m"):
        validate_scenario(moved)


def test_a_mixed_team_flies_each_airframe_as_given():
    data = load_scenario("paper-experiment-3uav").model_dump(mode="json")
    common = data["uav"]
    data["uav"] = [
        {**common, "mass": 1.1},
        {**common, "mass": 1.4},
        {**common, "mass": 0.9, "body_radius": 0.12},
    ]
    scenario = validate_scenario(data)
    loop = build_loop(scenario)
    assert np.array_equal(loop.sim.team.mass, [1.1, 1.4, 0.9])
    assert np.array_equal(loop.sim.team.body_radius, [0.15, 0.15, 0.12])
    assert np.allclose(loop.sim.team.thrust_max / loop.sim.team.weight, common["thrust_to_weight"])
    flight = fly(scenario, loop)
    assert flight.diverged is None
    hover = flight.log.thrust[-50:].mean(axis=0)  # each carries its own weight at the end
    assert hover[1] > hover[0] > hover[2]
    data["uav"] = data["uav"][:2]
    with pytest.raises(ConfigError, match="uav: 2 airframes for 3 UAVs"):
        validate_scenario(data)
    data["uav"] = [{**common, "mass": True}] * 3
    with pytest.raises(ConfigError, match=r"^scenario: uav\[0\]\.mass: Input should be a valid"):
        validate_scenario(data)


def test_a_cylinder_on_waypoints_is_where_its_waypoints_say():
    data = _paper(
        obstacles=[
            {
                "radius": 1.0,
                "waypoints": [[30.0, 0.0], [30.0, 10.0]],
                "times": [1.0, 3.0],
                "velocity": [1.0, 0.0],
            }
        ]
    )
    sim = build_simulator(validate_scenario(data))
    thrust = sim.hover_thrust()
    for t, centre in ((0.5, (30.0, 0.0)), (2.0, (30.0, 5.0)), (4.0, (31.0, 10.0))):
        state = sim.advance(round(t / sim.dt) - sim.state.step, thrust)
        assert np.allclose(state.obstacle_center[0], centre, atol=1e-9)
    bad = _paper(
        obstacles=[{"radius": 1.0, "waypoints": [[0.0, 0.0], [1.0, 0.0]], "times": [2.0, 1.0]}]
    )
    with pytest.raises(ConfigError, match=r"^scenario: obstacles\[0\]\.times: must increase"):
        validate_scenario(bad)
    with pytest.raises(ConfigError, match="center: give either center or waypoints"):
        validate_scenario(_paper(obstacles=[{"radius": 1.0}]))


def test_a_list_key_left_empty_means_none(tmp_path):
    data = _paper()
    del data["obstacles"], data["faults"]
    path = tmp_path / "empty.yaml"
    path.write_text(yaml.safe_dump(data) + "obstacles:\nfaults:\n  uav_lost:\n")
    scenario = load_scenario(str(path))
    assert scenario.obstacles == [] and scenario.faults.uav_lost == []
