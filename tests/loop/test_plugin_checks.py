"""Plug-ins are code: named by a registered name or, only when allowed, by module:Class;
checked when built, before anything flies; the loop's cache keyed on all the code they use."""

import subprocess
import sys
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path

import pytest
import yaml

from tetherlift.errors import ConfigError
from tetherlift.loop.compiled import _source_digest, plugin_sources
from tetherlift.scenarios import kinds
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import build_loop

EXAMPLES = Path(__file__).parents[2] / "examples"
MARKER = "ran.txt"


def planted(folder: Path, module: str = "planted") -> Path:
    """A module that leaves a file when imported, and a scenario naming its class."""
    (folder / f"{module}.py").write_text(
        "from pathlib import Path\n"
        f"Path(__file__).with_name({MARKER!r}).write_text('imported')\n"
        "class Planner:\n    def __init__(self, context):\n        pass\n"
    )
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["planner"] = {"kind": f"{module}:Planner"}
    path = folder / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_scenario_file_imports_nothing_unless_code_is_allowed(tmp_path):
    path = planted(tmp_path)
    with pytest.raises(
        ConfigError, match=r"planner: 'planted:Planner' names Python code.*--allow-code"
    ):
        load_scenario(path)
    assert not (tmp_path / MARKER).exists()


def test_the_command_line_refuses_code_in_one_line(tmp_path):
    path = planted(tmp_path)
    done = subprocess.run(
        [sys.executable, "-m", "tetherlift", "run", str(path), "--out", str(tmp_path / "out")],
        cwd=tmp_path,  # python -m puts the current directory on the path: not used
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "--allow-code" in done.stderr
    assert not (tmp_path / MARKER).exists() and not (tmp_path / "out").exists()


def test_allowed_code_comes_from_the_files_folder_never_the_current_one(tmp_path, monkeypatch):
    here, elsewhere = tmp_path / "here", tmp_path / "elsewhere"
    here.mkdir()
    elsewhere.mkdir()
    planted(here, "beside_cwd")
    monkeypatch.chdir(here)
    monkeypatch.syspath_prepend("")  # as python -m and an interactive session have it
    data = yaml.safe_load((here / "scenario.yaml").read_text())
    (elsewhere / "scenario.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"cannot load 'beside_cwd:Planner'"):
        load_scenario(elsewhere / "scenario.yaml", allow_code=True)
    assert not (here / MARKER).exists()
    with pytest.raises(ConfigError, match=r"Planner is not a planner: it has no params"):
        build_loop(load_scenario(here / "scenario.yaml", allow_code=True))
    assert (here / MARKER).exists()  # allowed, beside its file: imported, then refused


@pytest.mark.parametrize("address", ["sys:exit", "builtins:print", "os:system"])
def test_allowed_code_must_be_a_class(address):
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["planner"] = {"kind": address}
    with pytest.raises(ConfigError, match=r"not a class"):
        validate_scenario(data, allow_code=True)


def test_an_unknown_name_lists_the_kinds():
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data["planner"] = {"kind": "tension-balanse"}
    with pytest.raises(ConfigError, match=r"unknown kind 'tension-balanse' \(known: tension-bal"):
        validate_scenario(data)


def test_the_shipped_kinds_are_registered_entry_points():
    for group, shipped in (
        (kinds.PLANNER_GROUP, kinds.PLANNER_KINDS),
        (kinds.CONTROLLER_GROUP, kinds.CONTROLLER_KINDS),
    ):
        points = {p.name: p.load() for p in entry_points(group=group)}
        assert {name: points.get(name) for name in shipped} == shipped


def test_an_installed_packages_registered_kind_needs_no_permission(monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))  # as if line_planner were installed
    point = EntryPoint("line", "line_planner:LinePlanner", kinds.PLANNER_GROUP)
    monkeypatch.setattr(kinds, "entry_points", lambda group: [point] if "planners" in group else [])
    kinds.registered_plugins.cache_clear()
    try:
        data = load_scenario("paper-sim-4uav").model_dump(mode="json")
        data["planner"] = {"kind": "line", "speed_m_s": 0.5}
        scenario = validate_scenario(data)
        assert scenario.planner.plugin_class().__name__ == "LinePlanner"
        assert build_loop(scenario).planner.params.speed == 0.5
    finally:
        kinds.registered_plugins.cache_clear()


class _Incomplete:
    """A planner without waypoints_flown."""

    def __init__(self, context):
        self.params, self.state, self.notices = (), (), []

    @staticmethod
    def step(params, state, signals):
        return 0

    def replan(self, observation):
        pass


class _WrongStep(_Incomplete):
    @staticmethod
    def step(params, state, obs, est, ref, report):  # the positional form of old
        return 0

    def waypoints_flown(self):
        return []


def test_a_planner_is_checked_before_it_flies():
    from tetherlift.loop import ClosedLoop
    from tetherlift.scenarios.mission import build_simulator

    sim = build_simulator(load_scenario("paper-sim-4uav"))
    with pytest.raises(
        ConfigError, match=r"^planner: _Incomplete is not a planner: it has no waypoints_flown"
    ):
        ClosedLoop(sim, planner=_Incomplete)
    with pytest.raises(
        ConfigError,
        match=r"planner: _WrongStep.step\(params, state, obs, est, ref, report\) cannot take the "
        r"arguments \(params, state, signals\)",
    ):
        ClosedLoop(sim, planner=_WrongStep)


def test_the_loop_cache_is_keyed_on_every_module_a_plug_in_imports(tmp_path, monkeypatch):
    package = tmp_path / "userpkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "helpers.py").write_text("def gain():\n    return 1.0\n")
    (package / "maths.py").write_text("from userpkg.helpers import gain\n")
    (package / "plug.py").write_text("from userpkg import maths\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import userpkg.plug  # noqa: F401

    found = {p.name for p in plugin_sources(["userpkg.plug"])}
    assert found == {"plug.py", "maths.py", "helpers.py", "__init__.py"}  # through maths
    before = _source_digest(["userpkg.plug"])
    (package / "helpers.py").write_text("def gain():\n    return 2.0\n")
    assert _source_digest(["userpkg.plug"]) != before
