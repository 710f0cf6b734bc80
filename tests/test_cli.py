"""The command line: exit codes, one-line errors, benchmark output."""

import json

import numpy as np
import pytest

from tetherlift.cli.main import EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_OK, main
from tetherlift.plan.gains import FROUDE
from tetherlift.vehicles import GRAVITY_M_S2


def test_demo_flies_the_paper_team(capsys):
    assert main(["demo", "--duration", "8"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "closed-loop demo: 4 UAVs, 8.0 s" in out
    # the inferred payload mass line is the estimator's, not a copy of the truth
    line = next(x for x in out.splitlines() if "payload mass inferred" in x)
    inferred = float(line.split("estimates")[1].split("kg")[0])
    assert abs(inferred - 6.0) < 0.1


def test_bad_duration_is_one_message_and_exit_2(capsys):
    assert main(["demo", "--duration", "-1"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["tetherlift: error: --duration: must be > 0 and at most 3600 s, got -1.0"]


def test_bench_prints_one_json_object_per_size(capsys):
    assert main(["bench", "flight", "--sizes", "3", "5", "--steps", "300"]) == EXIT_OK
    rows = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [r["n_uavs"] for r in rows] == [3, 5]
    for r in rows:
        assert r["bench"] == "flight" and r["steps"] == 300
        assert r["max_position_error_m"] < 0.05  # the held team stays put
        assert r["all_taut"]


def test_run_writes_metrics_log_and_figures(tmp_path, capsys):
    import pyarrow.parquet as pq

    out = tmp_path / "exp"
    assert main(["run", "paper-experiment-3uav", "--out", str(out)]) == EXIT_OK
    metrics = json.loads((out / "metrics.json").read_text())
    for key in (
        "reached_target",
        "arrival_time_s",
        "duration_s",
        "min_uav_separation_m",
        "min_obstacle_clearance_m",
        "payload_in_hull_fraction",
        "tension_spread_initial",
        "tension_spread_final",
        "J1_initial",
        "J1_final",
        "tracking_rms_m",
        "estimator_rms_N",
        "max_tension_N",
        "slack_events",
        "collisions",
        "condition_17_margin",
        "condition_19_margin",
        "wall_time_s",
        "real_time_factor",
    ):
        assert key in metrics
    assert metrics["completed"] and metrics["reached_target"]
    table = pq.read_table(out / "log.parquet")
    assert table.num_rows == round(45.0 / 0.01)
    assert {"time", "payload_x", "J1_true", "J1_est", "payload_swing"} <= set(table.schema.names)
    uavs = pq.read_table(out / "log_uavs.parquet")
    assert uavs.num_rows == 3 * table.num_rows
    assert sorted(set(uavs["uav"].to_pylist())) == [1, 2, 3]
    for kind, count in metrics["collisions_by_kind"].items():
        assert count == 0 and not any(table[f"contacts_{kind}"].to_numpy())
    clearance = table["clearance_uav_obstacle"].to_numpy()
    assert clearance.min() == metrics["min_obstacle_clearance_m"]
    figures = ("fig6_formation", "fig7_polygon", "fig8_distances", "fig9_tensions")
    for name in (*figures, "fig10_cost", "fig11_power"):
        assert (out / f"{name}.png").stat().st_size > 10_000
    assert "payload inside the polygon" in capsys.readouterr().out


def test_run_refuses_a_bad_file_with_one_message(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nduration: 10\nuav: {mass: 4}\nuavs: [[0, 0, 5]]\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "tetherlift: error: bad.yaml: payload: required field is missing; "
        "cables: required field is missing"
    ]
    bad.write_text("name: [unclosed\n")
    assert main(["run", str(bad)]) == EXIT_BAD_INPUT
    assert "not valid YAML" in capsys.readouterr().err


def test_a_diverging_run_exits_3_and_keeps_its_partial_results(tmp_path, capsys, monkeypatch):
    from tetherlift.errors import SimulationDiverged
    from tetherlift.loop import ClosedLoop

    real_run = ClosedLoop.run
    calls = {"n": 0}

    def run_then_diverge(self, seconds, log_every=10):
        calls["n"] += 1
        log = real_run(self, seconds, log_every)
        if calls["n"] == 3:  # the third chunk "diverges" after computing its log
            err = SimulationDiverged(3000, 3.0, "payload position")
            err.partial_log = log
            raise err
        return log

    monkeypatch.setattr(ClosedLoop, "run", run_then_diverge)
    out = tmp_path / "div"
    assert main(["run", "paper-sim-4uav", "--out", str(out), "--no-figures"]) == EXIT_DIVERGED
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False and "payload position" in metrics["diverged"]
    assert metrics["duration_s"] == 3.0
    assert (out / "log.parquet").exists()
    assert "partial results written" in capsys.readouterr().err


def test_bench_loop_prints_json_lines(capsys):
    assert main(["bench", "loop", "--sizes", "4", "--steps", "200", "--parts"]) == EXIT_OK
    row = json.loads(capsys.readouterr().out)
    assert row["bench"] == "loop" and row["n_uavs"] == 4 and row["n_obstacles"] == 6
    from tetherlift.loop.stack import PARTS

    assert list(row["parts_us"]) == list(PARTS)  # every box timed alone
    assert all(us > 0.0 for us in row["parts_us"].values())
    at_rates = sum(row["parts_us"].values()) - row["parts_us"]["monitor"] * 0.9
    at_rates -= row["parts_us"]["log"] * 0.9  # the monitor and a log row every 10 steps
    assert row["parts_sum_us_per_step"] == pytest.approx(at_rates, rel=1e-3)
    assert row["loop_over_sim"] == pytest.approx(
        row["us_per_step"] / row["sim_us_per_step"], rel=1e-2
    )
    assert main(["bench", "sim", "--sizes", "4", "--parts"]) == EXIT_BAD_INPUT
    # the loop flies: the bench team (R = 4 m) cruises at its derived speed 0.18 sqrt(g R)
    assert row["centroid_speed_m_s"] == pytest.approx(
        FROUDE * np.sqrt(GRAVITY_M_S2 * 4.0), rel=0.05
    )


def test_bench_env_prints_its_figures(capsys):
    pytest.importorskip("gymnasium")
    assert main(["bench", "env", "--steps", "100", "--num-envs", "2"]) == EXIT_OK
    row = json.loads(capsys.readouterr().out)
    assert row["bench"] == "env" and row["n_uavs"] == 4 and row["steps"] == 100
    assert row["control_steps_per_env_step"] == 10
    assert row["num_envs"] == 2 and row["async_envs"] in (1, 2)
    ratio = row["vector_env_steps_per_s"] / row["async_env_steps_per_s"]
    assert row["vector_over_async"] == pytest.approx(ratio, rel=0.01)  # of the same run


def test_bench_campaign_prints_its_efficiency_against_one_worker(capsys):
    assert main(["bench", "campaign", "--missions", "2", "--jobs", "1"]) == EXIT_OK
    row = json.loads(capsys.readouterr().out)
    assert row["bench"] == "campaign" and row["missions"] == 2 and row["jobs"] == 1
    # one worker against the same missions flown in this process: the ratio of two rates
    ratio = row["uav_steps_per_s"] / row["one_worker_uav_steps_per_s"]
    assert row["efficiency"] == pytest.approx(ratio, rel=1e-2)
    assert main(["bench", "campaign", "--missions", "1", "--jobs", "2"]) == EXIT_BAD_INPUT


def test_animation_has_one_frame_per_requested_sample(tmp_path):
    from PIL import Image

    from tetherlift.analysis.animation import write_animation
    from tetherlift.scenarios.config import load_scenario
    from tetherlift.scenarios.mission import fly

    scenario = load_scenario("paper-sim-4uav")
    data = scenario.model_dump()
    data["duration"] = 2.0
    from tetherlift.scenarios.config import validate_scenario

    short = validate_scenario(data)
    flight = fly(short)
    path = write_animation(flight.log, short, tmp_path / "a.gif", max_frames=6)
    with Image.open(path) as gif:
        assert gif.n_frames == 6


def test_sweep_flies_every_grid_point_and_writes_a_table(tmp_path, capsys):
    import csv

    out = tmp_path / "sweep"
    args = ["sweep", "paper-sim-4uav", "--set", "duration=3", "--set", "planner.c=0.3,0.7"]
    assert main([*args, "--set", "payload.mass=2,6", "--out", str(out), "--jobs", "2"]) == EXIT_OK
    rows = json.loads((out / "sweep.json").read_text())
    assert [(r["planner.c"], r["payload.mass"]) for r in rows] == [
        (0.3, 2),
        (0.3, 6),
        (0.7, 2),
        (0.7, 6),
    ]
    assert all(r["completed"] and r["duration_s"] == 3.0 for r in rows)
    # the payload weights differ as set, and so do the flights: three times the payload
    # hangs on cables pulling well over twice as hard (planner.c cannot show within 3 s: no
    # cylinder is in reach yet, so it is checked above as a value of the grid, not as a
    # difference of floats)
    assert [r["payload_weight_N"] for r in rows[:2]] == [2 * 9.81, 6 * 9.81]
    for light, heavy in ((rows[0], rows[1]), (rows[2], rows[3])):
        assert heavy["max_tension_N"] > 2.0 * light["max_tension_N"]
    with (out / "sweep.csv").open() as f:
        assert len(list(csv.DictReader(f))) == 4
    assert "4 points" in capsys.readouterr().out


def test_sweep_names_a_bad_axis(tmp_path, capsys):
    for setting, message in (
        ("planner.c", "expected FIELD=VALUE"),
        ("cables.lengths.9=3", "cables.lengths.9: no such list entry"),
        ("payload.mass=-1", "payload.mass: Input should be greater than 0"),
        ("payload.colour=red", "payload.colour: unknown field"),
    ):
        code = main(["sweep", "paper-sim-4uav", "--set", setting, "--out", str(tmp_path)])
        assert code == EXIT_BAD_INPUT
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err


def test_sweep_sets_items_of_tuple_fields():
    from tetherlift.scenarios.config import load_scenario
    from tetherlift.studies.sweep import sweep_scenarios

    base = load_scenario("paper-sim-4uav")
    grid = sweep_scenarios(base, [("target.1", [30.0, 50.0]), ("obstacles.2.center.0", [1.5])])
    assert [s.target[1] for _, s in grid] == [30.0, 50.0]
    assert all(s.obstacles[2].center == (1.5, 35.0) for _, s in grid)
    assert all(s.target[0] == base.target[0] for _, s in grid)


def test_run_with_rerun_and_mcap_writes_both_and_they_read_back(tmp_path):
    pytest.importorskip("rerun")
    from mcap.reader import make_reader

    from tetherlift.analysis.replay import read_replay

    out = tmp_path / "d"
    assert main(["run", "paper-sim-4uav", "--rerun", "--mcap", "--out", str(out)]) == EXIT_OK
    assert "/world/uav4" in read_replay(out / "replay.rrd")
    with open(out / "log.mcap", "rb") as stream:
        topics = {c.topic for c in make_reader(stream).get_summary().channels.values()}
    assert topics == {"/scene", "/uavs", "/system"}
    assert main(["export", str(out), "--csv"]) == EXIT_OK
    assert (out / "log_uavs.csv").stat().st_size > 1000


def test_replay_and_export_name_what_is_missing(tmp_path, capsys):
    assert main(["replay", str(tmp_path)]) == EXIT_BAD_INPUT
    assert "no recording at" in capsys.readouterr().err
    assert main(["export", str(tmp_path), "--csv"]) == EXIT_BAD_INPUT
    assert "has no log.parquet" in capsys.readouterr().err
    assert main(["export", str(tmp_path)]) == EXIT_BAD_INPUT


def test_rerun_without_the_viz_extra_is_refused_before_flying(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "rerun", None)  # as if rerun-sdk were not installed
    out = tmp_path / "r"
    assert main(["run", "paper-sim-4uav", "--rerun", "--out", str(out)]) == EXIT_BAD_INPUT
    assert "pip install 'tetherlift[viz]'" in capsys.readouterr().err
    assert not (out / "metrics.json").exists()
