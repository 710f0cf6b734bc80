"""Bad input, property-based: any field of a valid scenario replaced by anything gives
exit 2 with one line naming a field, or a completed run (exit 0 or 3); never a traceback."""

import math

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tetherlift.cli.main import EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_OK, main
from tetherlift.scenarios.yamlfile import MAX_BYTES, MAX_VALUES, read_yaml

BASE = {
    "name": "fuzz",
    "duration": 0.3,
    "uav": {"mass": 4.0, "body_radius": 0.3},
    "uavs": [[3.0, 0.0, 5.0], [-1.5, 2.6, 5.0], [-1.5, -2.6, 5.0]],
    "payload": {"mass": 2.0},
    "cables": {"lengths": [5.0, 5.0, 5.0]},
    "obstacles": [{"center": [0.0, 8.0], "radius": 1.0, "velocity": [0.1, 0.0]}],
    "target": [0.0, 10.0, 5.0],
    "hold": 0.1,
    "planner": {"c": 0.5, "k1": 1.4},
    "controller": {"kind": "smc", "max_tilt_rad": 0.7},
    "sensors": {"kind": "ideal", "delay_steps": 2, "seed": 1},
    "log_every": 10,
    "wind": {"mean_m_s": [1.0, 0.0, 0.0], "gust_m_s": [0.5, 0.5, 0.2], "gust_time_s": 1.0},
    "faults": {"uav_lost": [{"uav": 2, "at_s": 0.2, "mode": "cable"}]},
}


def leaves(node, path=()):
    """Every (path, value) in the nested mapping, lists by index."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, (*path, k))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from leaves(v, (*path, k))
    yield path, node


PATHS = [p for p, _ in leaves(BASE) if p]
ODD = st.sampled_from(
    [
        True,
        False,
        None,
        "fast",
        "",
        "1.5",
        0,
        -1,
        1,
        2**40,
        -(2**63),
        1e300,
        -1e300,
        math.inf,
        -math.inf,
        math.nan,
        1e-300,
        [],
        [1, 2],
        {},
        {"a": 1},
        [[1, 2, 3]] * 3,
    ]
)


def mutated(path, value) -> dict:
    data = yaml.safe_load(yaml.safe_dump(BASE))
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


@settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.sampled_from(PATHS), ODD)
def test_any_field_replaced_by_anything_is_one_line_or_a_run(tmp_path, capsys, path, value):
    file = tmp_path / "s.yaml"
    file.write_text(yaml.safe_dump(mutated(path, value)))
    code = main(["run", str(file), "--no-figures", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code in (EXIT_OK, EXIT_BAD_INPUT, EXIT_DIVERGED)
    if code == EXIT_BAD_INPUT:
        assert len(err) == 1 and err[0].startswith("tetherlift: error: "), err
        assert ": " in err[0].removeprefix("tetherlift: error: "), err  # names a field
    assert not any("Traceback" in line for line in err)


def write(tmp_path, data: bytes):
    path = tmp_path / "s.yaml"
    path.write_bytes(data)
    return path


def run_bytes(tmp_path, capsys, data: bytes) -> str:
    path = write(tmp_path, data)
    assert main(["run", str(path), "--no-figures", "--out", str(tmp_path / "o")]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    return line


def test_files_that_are_not_utf8_yaml_are_named(tmp_path, capsys):
    text = yaml.safe_dump({**BASE, "description": "café"}, allow_unicode=True)
    assert "not UTF-8" in run_bytes(tmp_path, capsys, text.encode("latin-1"))
    assert "not UTF-8" in run_bytes(tmp_path, capsys, text.encode("utf-16"))
    assert "not UTF-8" in run_bytes(tmp_path, capsys, bytes(range(256)))
    assert "line 2: duplicate key 'name'" in run_bytes(tmp_path, capsys, b"name: a\nname: b\n")
    deep = b"x: " + b"[" * 20000 + b"]" * 20000
    assert "nested" in run_bytes(tmp_path, capsys, deep)
    bomb = b'a: &a ["x","x","x","x","x","x","x","x","x","x"]\n'
    for k in range(1, 9):
        bomb += (
            f"{chr(97 + k)}: &{chr(97 + k)} ".encode()
            + b"["
            + b",".join([f"*{chr(96 + k)}".encode()] * 10)
            + b"]\n"
        )
    assert "expands to more than" in run_bytes(tmp_path, capsys, bomb)


def test_a_boolean_is_not_a_number_and_two_uavs_at_one_point_is_a_uavs_error(tmp_path, capsys):
    data = mutated(("uav", "mass"), True)
    assert "uav.mass: Input should be a valid number" in run_bytes(
        tmp_path, capsys, yaml.safe_dump(data).encode()
    )
    data = mutated(("uavs", 1), [3.0, 0.0, 5.0])
    assert "uavs: uavs[0] and uavs[1] (UAVs 1 and 2) start 0 m apart" in run_bytes(
        tmp_path, capsys, yaml.safe_dump(data).encode()
    )
    data = mutated(("duration",), 1e6)
    data["log_every"] = 1
    assert "log_every: logging every 1 steps" in run_bytes(
        tmp_path, capsys, yaml.safe_dump(data).encode()
    )


def test_read_yaml_reads_a_valid_file(tmp_path):
    path = write(tmp_path, yaml.safe_dump(BASE).encode())
    assert read_yaml(path) == BASE


def test_large_files_are_refused_before_they_are_built(tmp_path, capsys):
    too_big = yaml.safe_dump(BASE).encode() + b"#" * (MAX_BYTES + 1)
    assert "MiB; a scenario or campaign file is at most 8 MiB" in run_bytes(
        tmp_path, capsys, too_big
    )
    # a list of 400,000 values, one a line (under the byte limit): the parse stops at the
    # first value over the limit, on its line, instead of building the rest
    long_list = b"name: big\nuavs:\n" + b"- 1\n" * 400_000
    line = run_bytes(tmp_path, capsys, long_list)
    assert f"line {MAX_VALUES}: more than {MAX_VALUES:,} values" in line  # 3 values on 2 lines


def test_every_error_is_listed_unknown_fields_first_with_the_value_echoed(tmp_path, capsys):
    data = {**BASE, "paylod": BASE["payload"], "duration": "long"}
    del data["payload"]
    data["planner"] = {"cc": 0.5}
    data["sensors"] = {"kind": "lab", "mocap_rate": 100}
    line = run_bytes(tmp_path, capsys, yaml.safe_dump(data).encode())
    parts = line.removeprefix("tetherlift: error: s.yaml: ").split("; ")
    assert {p for p in parts[:3]} == {  # the unknown fields first
        "paylod: unknown field (did you mean payload?)",
        "planner.cc: unknown field (did you mean c?)",
        "sensors.mocap_rate: unknown field (did you mean mocap_rate_hz?)",
    }
    assert "duration: Input should be a valid number (got 'long')" in line
    assert "payload: required field is missing" in line
    data = {**BASE, "xyz": 1}
    line = run_bytes(tmp_path, capsys, yaml.safe_dump(data).encode())
    assert "xyz: unknown field (known: attitude_model, cables, controller," in line


def test_a_cable_too_short_for_the_start_names_its_cable_and_uav(tmp_path, capsys):
    data = {**BASE, "payload": {"mass": 2.0, "position": [0.0, 0.0, -1.0]}}
    line = run_bytes(tmp_path, capsys, yaml.safe_dump(data).encode())
    assert "cables.lengths[1]: cable 2 is 5.0 m long but UAV 2 (uavs[1]) starts 6.7089 m" in line
