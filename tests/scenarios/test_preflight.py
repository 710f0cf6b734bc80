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
    assert any("of the team's spare thrust" in n and "little margin" in n for n in heavy)
    # four 4 kg UAVs have 471 N of thrust over their weight: 48 kg weighs more than that
    too_heavy = _notices(payload={**data["payload"], "mass": 48.5})
    assert any("cannot hold it up, and it pulls the team down" in n for n in too_heavy)
    on_ground = _notices(payload={**data["payload"], "mass": 48.5}, ground={"height": -0.1})
    assert any("cannot lift it off the ground" in n for n in on_ground)
    assert not any("cannot" in n for n in _notices(payload={**data["payload"], "mass": 47.5}))


def test_a_uav_a_cable_or_the_payload_starting_inside_a_cylinder_is_named():
    # UAV 1 starts at (5, 3, 5) m, its body 0.3 m: a cylinder of 1 m there holds it 1.3 m deep
    on_uav = _notices(obstacles=[{"center": [5.0, 3.0], "radius": 1.0}])
    assert "uavs[0]: UAV 1 starts inside obstacles[0] (its body 1.3 m into it)" in on_uav[0]
    assert "cables: cable 1 starts through obstacles[0]" in on_uav[1]
    # halfway along cable 2, from UAV 2 at (4, -4) m to the payload near the origin
    on_cable = _notices(obstacles=[{"center": [2.0, -2.0], "radius": 0.5}])
    assert len(on_cable) == 1 and on_cable[0].startswith("cables: cable 2 starts through")
    on_payload = _notices(obstacles=[{"center": [0.0, 0.0], "radius": 0.2}])
    assert any(n.startswith("payload.position: the payload starts inside") for n in on_payload)
    clear = _notices(obstacles=[{"center": [5.0, 3.0 + 1.0 + 0.3 + 0.01], "radius": 1.0}])
    assert not any("starts" in n for n in clear)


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
