"""The lab transport's timing against the paper's (Section VI: 29.5 s)."""

import pytest

from tetherlift.cli.main import EXIT_OK, main
from tetherlift.scenarios.config import load_scenario
from tetherlift.studies.experiment_timing import (
    MISSION,
    PAPER_TRANSPORT_S,
    TOLERANCE_S,
    paper_timing,
    transport_timing,
    with_cruise,
)


def test_the_stages_make_up_the_transport_and_a_slower_cruise_takes_longer():
    base = load_scenario(MISSION)
    fast = transport_timing(base)
    slow = transport_timing(with_cruise(base, 0.5 * fast["approach_speed_m_s"]))
    for row in (fast, slow):
        assert row["outcome"] == "reached"
        stages = row["approach_s"] + row["among_obstacles_s"] + row["final_s"]
        assert stages == pytest.approx(row["transport_s"], abs=1e-9)
        assert row["mean_speed_m_s"] == pytest.approx(row["path_m"] / row["transport_s"])
        assert row["path_m"] >= row["distance_m"] - 0.1  # the tolerance is 0.1 m
        assert row["among_obstacles_s"] > 0.0  # the ground robot and the post are in range
    assert slow["approach_speed_m_s"] == pytest.approx(0.5 * fast["approach_speed_m_s"])
    assert 1.5 * fast["transport_s"] < slow["transport_s"] < 3.0 * fast["transport_s"]


def test_the_timed_variant_flies_the_papers_transport_time(capsys):
    default, timed = paper_timing()
    assert abs(timed["transport_s"] - PAPER_TRANSPORT_S) <= TOLERANCE_S
    assert timed["approach_speed_m_s"] < default["approach_speed_m_s"]
    assert default["transport_s"] < 0.5 * PAPER_TRANSPORT_S  # why the study exists
    assert main(["experiment"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "| paper's timing | " in out
    command = out.split("the paper's timing: ")[1].splitlines()[0]
    assert command.startswith(f"tetherlift run {MISSION} --set planner.approach_speed_m_s=")
    assert f"={timed['approach_speed_m_s']:.4f} " in command
