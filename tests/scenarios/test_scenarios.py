"""Scenario files: validation errors name the field; the built-ins meet the paper's claims;
random feasible layouts the planner was not tuned for."""

import pytest

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import builtin_names, load_scenario, validate_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_loop, fly
from tetherlift.vehicles import GRAVITY_M_S2

BUILTINS = ["paper-experiment-3uav", "paper-sim-4uav", "paper-sim-8uav"]


def minimal():
    return {
        "name": "t",
        "duration": 5.0,
        "uav": {"mass": 4.0},
        "uavs": [[3, 0, 5], [-1.5, 2.6, 5], [-1.5, -2.6, 5]],
        "payload": {"mass": 2.0},
        "cables": {"lengths": [5.0, 5.0, 5.0]},
        "target": [0, 10, 5],
    }


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.pop("target"), "target: required field is missing"),
        (lambda d: d["uav"].update(mass=-1.0), "uav.mass: Input should be greater than 0"),
        (
            lambda d: d.update(obstacles=[{"center": [0, 5], "radius": float("nan")}]),
            "obstacles[0].radius",
        ),
        (lambda d: d["cables"].update(lengths=[5.0, 5.0]), "cables.lengths: 2 cables for 3 UAVs"),
        (lambda d: d.update(colour="red"), "colour: unknown field"),
        (lambda d: d.update(uavs=[[0, 0, 5], [1, 0, 5]]), "uavs: need at least 3 UAVs"),
    ],
)
def test_bad_fields_are_named_with_the_reason(change, message):
    data = minimal()
    change(data)
    with pytest.raises(ConfigError, match=None) as err:
        validate_scenario(data, "bad.yaml")
    assert str(err.value).startswith("bad.yaml: ")
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_bad_gains_are_named_when_the_loop_is_built():
    data = minimal()
    data["planner"] = {"c": 1.5}
    with pytest.raises(ConfigError, match=r"planner\.c: must be in \(0, 1\)"):
        build_loop(validate_scenario(data))
    data["planner"] = {"speed": 1.0}
    with pytest.raises(ConfigError, match=r"planner\.speed: unknown field"):
        build_loop(validate_scenario(data))


def test_unknown_scenario_names_the_built_ins():
    with pytest.raises(ConfigError, match="paper-sim-4uav"):
        load_scenario("no-such-scenario")


def test_the_three_built_ins_ship():
    assert builtin_names() == BUILTINS


@pytest.mark.parametrize("name", BUILTINS)
def test_built_in_scenarios_meet_the_papers_claims(name):
    scenario = load_scenario(name)
    flight = fly(scenario)
    assert flight.diverged is None
    m = compute_metrics(flight.log, scenario, flight.wall_time_s)
    assert m["reached_target"]
    assert m["collisions"] == 0 and m["min_obstacle_clearance_m"] > 0.0
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] < 0.05
    assert m["J1_final"] <= 0.1 * m["J1_initial"]
    assert m["estimator_rms_N"] < 0.02 * scenario.payload.mass * GRAVITY_M_S2


def test_the_paper_layout_forces_the_formation_to_shrink_and_dodge_a_moving_obstacle():
    scenario = load_scenario("paper-sim-4uav")
    flight = fly(scenario)
    from tetherlift.analysis.geometry import pair_distances
    from tetherlift.analysis.metrics import obstacle_clearance

    d, _ = pair_distances(flight.log.uav_pos)
    assert d.max(axis=1).min() < 0.85 * d[0].max()  # the widest pair closes in the gap
    clearance = obstacle_clearance(flight.log, scenario)
    moving = [k for k, o in enumerate(scenario.obstacles) if o.velocity != (0.0, 0.0)]
    assert len(moving) >= 2
    assert min(clearance[:, :, k].min() for k in moving) < 2.0  # they come within range


def test_random_scenarios_are_reproducible_and_feasible():
    a, b = random_scenario(4), random_scenario(4)
    assert a == b
    assert random_scenario(5) != a
    for seed in range(10):
        s = random_scenario(seed)
        assert 3 <= len(s.uavs) <= 8
        assert s.payload.mass * GRAVITY_M_S2 < 0.6 * 3.0 * len(s.uavs) * s.uav.mass * GRAVITY_M_S2


@pytest.mark.parametrize("seed", range(10))
def test_the_planner_reaches_the_target_on_random_layouts_it_was_not_tuned_for(seed):
    """Seeded layouts (3-8 UAVs, masses, rings, cables, targets, cylinders), default gains."""
    scenario = random_scenario(seed)
    flight = fly(scenario)
    assert flight.diverged is None
    m = compute_metrics(flight.log, scenario, flight.wall_time_s)
    assert m["reached_target"]
    assert m["collisions"] == 0
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] < 0.05


def test_the_paper_mission_holds_up_under_motion_capture_noise_and_delay():
    """1 mm, 5 mm/s, 1 mrad, 5 mrad/s white noise and a 5 ms delay (measured: spread 0.037,
    estimator RMS 0.64 N; 0.16 and 1.36 N without the planner's tension filter)."""
    data = load_scenario("paper-sim-4uav").model_dump()
    data["sensors"] = {
        "position_noise_m": 0.001,
        "velocity_noise_m_s": 0.005,
        "attitude_noise_rad": 0.001,
        "rate_noise_rad_s": 0.005,
        "delay_steps": 5,
        "seed": 3,
    }
    scenario = validate_scenario(data)
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s)
    assert m["reached_target"] and m["collisions"] == 0
    assert m["payload_in_hull_fraction"] >= 0.99
    assert m["tension_spread_final"] < 0.05
    assert m["J1_final"] <= 0.1 * m["J1_initial"]
    assert m["estimator_rms_N"] < 0.02 * scenario.payload.mass * GRAVITY_M_S2
