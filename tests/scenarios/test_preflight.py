"""Pre-flight warnings name what will make a valid mission fail, before it flies; the
built-in and generated missions, which fly, get none."""

import pytest

from tetherlift.scenarios.config import builtin_names, load_scenario, validate_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_loop, build_simulator
from tetherlift.scenarios.preflight import preflight_notices


def _notices(**changes) -> list[str]:
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data.update(changes)
    scenario = validate_scenario(data)
    return preflight_notices(scenario, build_simulator(scenario))


def test_a_target_inside_a_cylinder_or_crossed_by_one_is_named():
    inside = _notices(obstacles=[{"center": [12.0, 70.5], "radius": 1.0}])
    assert len(inside) == 1 and "is inside obstacles[0]: the team cannot reach it" in inside[0]
    crossing = _notices(obstacles=[{"center": [0.0, 70.0], "radius": 1.0, "velocity": [1.0, 0]}])
    assert "is inside obstacles[0] from 11.1 to 12.9 s" in crossing[0]
    close = _notices(obstacles=[{"center": [12.0, 72.0], "radius": 1.0}])
    assert "is 1 m from obstacles[0] at the end" in close[0]


def test_a_payload_in_mid_air_and_a_payload_too_heavy_are_named():
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    falling = _notices(payload={**data["payload"], "position": [0.0, 0.0, 2.0]})
    assert any("starts in free fall" in n for n in falling)
    heavy = _notices(payload={**data["payload"], "mass": 40.0})
    assert any("of the team's spare thrust" in n for n in heavy)


@pytest.mark.parametrize("name", builtin_names())
def test_missions_that_fly_get_no_warning(name):
    scenario = load_scenario(name)
    assert preflight_notices(scenario, build_simulator(scenario)) == []


def test_the_warnings_reach_the_runs_notices():
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["obstacles"] = [{"center": [12.0, 70.5], "radius": 1.0}]
    assert any("cannot reach it" in n for n in build_loop(validate_scenario(data)).notices)
    assert preflight_notices(random_scenario(7), build_simulator(random_scenario(7))) == []


def test_run_prints_the_warning_and_metrics_keep_it(tmp_path, capsys):
    import json

    import yaml

    from tetherlift.cli.main import EXIT_OK, main

    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data.update(duration=3.0, obstacles=[{"center": [12.0, 70.5], "radius": 1.0}])
    path = tmp_path / "inside.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["run", str(path), "--no-figures", "--out", str(tmp_path / "out")]) == EXIT_OK
    assert "note: target: [12.0, 70.0, 7.0] is inside obstacles[0]" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert any("cannot reach it" in n for n in metrics["notices"])
