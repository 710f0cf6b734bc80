"""Plug-ins: a user's planner named in YAML flies the same loop compiled and in Python; the
kinds' fields are typed; the contexts carry nothing of the payload or the cables."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from tetherlift.errors import ConfigError
from tetherlift.plugins import ControllerContext, PlannerContext
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import build_loop

EXAMPLES = Path(__file__).parents[2] / "examples"


def example(**changes) -> dict:
    data = yaml.safe_load((EXAMPLES / "line-planner.yaml").read_text())
    data.update(changes)
    return data


def test_a_user_planner_flies_compiled_and_in_python_with_identical_logs():
    # the scenario names line_planner:LinePlanner, beside the file
    scenario = validate_scenario(example(duration=2.0), allow_code=True, folder=EXAMPLES)
    compiled = build_loop(scenario)
    python = build_loop(scenario, compiled=False)
    assert compiled.compiled and not python.compiled
    log_c, log_p = compiled.run(2.0), python.run(2.0)
    for field in dataclasses.fields(RunLog):
        np.testing.assert_array_equal(getattr(log_c, field.name), getattr(log_p, field.name))
    moved = log_c.ref_pos[-1] - log_c.ref_pos[0]
    assert np.all(moved[:, 1] > 0.5)  # it flew the team towards the target (+y)
    np.testing.assert_allclose(moved, np.broadcast_to(moved[0], moved.shape), atol=1e-9)


def test_the_user_planners_fields_are_validated_by_its_config():
    data = example()
    data["planner"] = {"kind": "line_planner:LinePlanner", "speed_m_s": -1.0}
    with pytest.raises(ConfigError, match=r"planner\.speed_m_s: Input should be greater"):
        validate_scenario(data, allow_code=True, folder=EXAMPLES)
    data["planner"] = {"kind": "line_planner:LinePlanner", "sped_m_s": 1.0}
    with pytest.raises(ConfigError, match=r"sped_m_s"):
        validate_scenario(data, allow_code=True, folder=EXAMPLES)
    data["planner"] = {"kind": "no_such_module:Planner"}
    with pytest.raises(ConfigError, match=r"planner: cannot load 'no_such_module:Planner'"):
        validate_scenario(data, allow_code=True)


def test_a_wrong_type_in_a_kind_names_the_field():
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["planner"] = {"c": "fast"}
    with pytest.raises(ConfigError, match=r"^scenario: planner\.c: Input should be a valid number"):
        validate_scenario(data)
    data["planner"] = {"kind": "fixed-formation", "c": 0.5}
    with pytest.raises(ConfigError, match=r"planner\.c: unknown field"):
        validate_scenario(data)
    data["planner"] = {"kind": "position-only", "share_scale": 1.0}  # no F1 to scale
    with pytest.raises(ConfigError, match=r"planner\.share_scale: unknown field"):
        validate_scenario(data)
    data["planner"] = {}
    data["controller"] = {"kind": "smc", "position_c": [2.0, 2.0, "x"]}
    with pytest.raises(ConfigError, match=r"controller\.position_c\[2\]: Input should be"):
        validate_scenario(data)
    data.pop("controller")
    data["control"] = {}
    with pytest.raises(ConfigError, match=r"control: renamed to controller"):
        validate_scenario(data)


def test_the_contexts_carry_nothing_of_the_payload_or_the_cables():
    for context in (PlannerContext, ControllerContext):
        names = {f.name for f in dataclasses.fields(context)}
        assert not {n for n in names if "payload" in n or "cable" in n or "length" in n}
    assert {f.name for f in dataclasses.fields(PlannerContext)} == {
        "team",
        "start",
        "dt",
        "waypoints",
        "crew",
    }


def test_position_only_is_the_same_planner_without_tension_sharing():
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["planner"] = {"kind": "position-only"}
    gains = validate_scenario(data).planner.gains()
    loop = build_loop(validate_scenario(data))
    assert gains.share_scale == 0.0 and loop.planner.params.share_scale == 0.0
    assert loop.planner.params.share_gain == 0.0  # kappa = 0: F1 is zero
