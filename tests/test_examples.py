"""Every file of examples/ runs as a user would run it, and says what it promises."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXPECTED = {  # what each script prints when it works
    "scenario_from_scratch.py": "reached the target: True, collisions: 0",
    "simulator_alone.py": "the cables lift",
    "sweep.py": "c = 0.7: arrived",
    "gym_env.py": "200 random steps",
    "train_correction.py": "held-out return: planner alone",
}
ARGUMENTS = {  # the suite's budget: what a script would take minutes for, in seconds
    "train_correction.py": ["--generations", "1", "--popsize", "2", "--train", "1"]
    + ["--held-out", "1"],
}


def test_every_example_is_covered():
    scripts = {p.name for p in EXAMPLES.glob("*.py")} - {"line_planner.py"}  # a plug-in
    assert scripts == set(EXPECTED)


@pytest.mark.parametrize("script", sorted(EXPECTED))
def test_example_runs(script, tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *ARGUMENTS.get(script, []), str(tmp_path / "out")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert EXPECTED[script] in done.stdout


def test_the_training_example_flies_the_planner_alone_with_no_correction(tmp_path):
    """With no generation the policy is all zeros: its return is the planner's, exactly
    (the correction adds nothing when its numbers are zero)."""
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "train_correction.py"), "--generations", "0"]
        + ["--train", "1", "--held-out", "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout.splitlines()[0])
    assert figures["params_route_tension_damping"] == [0.0, 0.0, 0.0]
    assert figures["planner_alone_returns"] == figures["with_correction_returns"]
    assert figures["held_out_seeds"] == [1000, 1001]


def test_simulator_example_carries_the_payload(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "simulator_alone.py")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    numbers = re.search(r"lift ([\d.]+) N of the payload's ([\d.]+) N", done.stdout)
    lifted, weight = float(numbers[1]), float(numbers[2])
    assert abs(lifted - weight) < 0.01 * weight


def test_line_planner_scenario_runs_from_its_folder(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "tetherlift", "run", "line-planner.yaml", "--allow-code"]
        + ["--out", str(tmp_path)],
        cwd=EXAMPLES,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "metrics.json").is_file() and (tmp_path / "log_uavs.parquet").is_file()


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*-campaign.yaml")), ids=lambda p: p.name)
def test_every_campaign_file_loads_and_its_comment_names_where_it_writes(path):
    from tetherlift.studies.campaign import load_campaign

    spec = load_campaign(path)
    assert f"tetherlift campaign examples/{path.name}" in path.read_text()
    assert f"tetherlift report results/{spec.name}" in path.read_text()
