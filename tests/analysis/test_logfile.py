"""The run's files read back by their own libraries: the tidy Parquet tables (pyarrow), their
CSV export, the MCAP file (mcap) and the Rerun recording (rerun), each against the log."""

import json
import math

import jsonschema
import numpy as np
import pyarrow.csv as pacsv
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from tetherlift.analysis.logfile import (
    MANTISSA_BITS,
    TABLES,
    export_csv,
    read_log,
    rounded_float32,
    unit,
    write_log,
)
from tetherlift.analysis.mcap_log import write_mcap
from tetherlift.analysis.scene import scene_rows
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.studies.sweep import apply_settings

RELATIVE = 2.0 ** -(MANTISSA_BITS + 1) + 2.0**-24  # rounding to the kept bits, then to float32


@pytest.fixture(scope="module")
def flown():
    scenario = apply_settings(load_scenario("paper-sim-4uav"), ["duration=12"])
    return scenario, fly(scenario).log


@pytest.fixture(scope="module")
def run_dir(flown, tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    write_log(out, *reversed(flown))
    return out


def _close(stored, exact) -> bool:
    stored, exact = np.asarray(stored, dtype=float), np.asarray(exact, dtype=float)
    return bool(np.all(np.abs(stored - exact) <= RELATIVE * np.abs(exact) + 1e-30))


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e6, 1e6, allow_nan=False) | st.sampled_from([math.nan, math.inf, -math.inf]))
def test_rounding_keeps_the_stated_relative_precision(value):
    stored = rounded_float32(np.array([value]))[0]
    if math.isfinite(value):
        assert abs(float(stored) - value) <= RELATIVE * abs(value) + 1e-38
    else:
        assert (math.isnan(value) and math.isnan(stored)) or stored == value


def test_tidy_tables_hold_the_log_with_units_and_uavs_numbered_from_1(flown, run_dir):
    scenario, log = flown
    tables = read_log(run_dir)
    samples, n = log.uav_pos.shape[:2]
    system, uavs, obstacles = (tables[t] for t in TABLES)
    assert system.num_rows == samples
    assert uavs.num_rows == samples * n
    assert obstacles.num_rows == samples * len(scenario.obstacles)
    for table in tables.values():
        meta = table.schema.metadata
        assert meta[b"tetherlift.index_base"] == b"1"
        assert validate_scenario(yaml.safe_load(meta[b"tetherlift.scenario"])) == scenario
        for field in table.schema:
            assert field.metadata[b"unit"] and field.metadata[b"description"]
    assert unit(uavs, "x") == "m" and unit(uavs, "tension_est_z") == "N"
    assert unit(system, "J1_est") == "N^2" and unit(system, "J2") == "m^2/s"
    uav = uavs["uav"].to_numpy()
    for i in range(n):
        rows = uav == i + 1
        assert np.array_equal(uavs["time"].to_numpy()[rows], log.time)
        assert np.array_equal(uavs["sample"].to_numpy()[rows], np.arange(samples))
        for c, axis in enumerate("xyz"):
            assert _close(uavs[axis].to_numpy()[rows], log.uav_pos[:, i, c])
            assert _close(uavs[f"tension_est_{axis}"].to_numpy()[rows], log.tension_est[:, i, c])
        assert _close(uavs["pitch_ref"].to_numpy()[rows], log.euler_d[:, i, 1])
        assert np.array_equal(uavs["taut"].to_numpy()[rows], log.taut[:, i])
    number = obstacles["obstacle"].to_numpy()
    assert _close(obstacles["y"].to_numpy()[number == 3], log.obstacle_center[:, 2, 1])
    assert np.array_equal(system["payload_z"].to_numpy(), log.payload_pos[:, 2])  # float64


def test_csv_export_names_each_unit_and_holds_the_same_numbers(run_dir):
    export_csv(run_dir)
    tables = read_log(run_dir)
    for name in TABLES:
        csv = pacsv.read_csv(run_dir / f"{name}.csv")
        assert csv.num_rows == tables[name].num_rows
        assert "time [s]" in csv.schema.names
    csv = pacsv.read_csv(run_dir / "log_uavs.csv")
    y = csv["y [m]"].to_numpy().astype(np.float32)  # the text is the float32's shortest form
    assert np.array_equal(y, tables["log_uavs"]["y"].to_numpy())
    assert np.array_equal(csv["uav [1]"].to_numpy(), tables["log_uavs"]["uav"].to_numpy())


def test_a_200_uav_90_s_log_fits_in_50_mb(tmp_path):
    # Bytes per UAV-sample measured on a cruising team at the rate a 200-UAV team logs by
    # default (every 25 steps); the whole-mission figure is in the README (bench log).
    big = random_scenario(1, team_class="field", uav_count=200)
    assert big.log_steps == 25
    scenario = apply_settings(load_scenario("paper-sim-4uav"), ["duration=40", "log_every=25"])
    log = fly(scenario).log
    write_log(tmp_path, log, scenario)
    per_uav_sample = (tmp_path / "log_uavs.parquet").stat().st_size / log.uav_pos[:, :, 0].size
    per_sample = (tmp_path / "log.parquet").stat().st_size / len(log.time)
    samples = 90.0 / (big.dt * big.log_steps)
    assert samples * (200 * per_uav_sample + per_sample) < 50e6


def test_mcap_file_reads_back_with_the_log_in_it(flown, tmp_path):
    from mcap.reader import make_reader

    scenario, log = flown
    write_mcap(tmp_path / "log.mcap", log, scenario)
    with open(tmp_path / "log.mcap", "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        schemas = {s.name for s in summary.schemas.values()}
        assert {"foxglove.SceneUpdate", "tetherlift.Uavs", "tetherlift.System"} <= schemas
        messages, checked = {}, set()
        for schema, channel, message in reader.iter_messages():
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            messages.setdefault(channel.topic, []).append(message)
            if channel.topic not in checked:  # each channel's messages follow its schema
                jsonschema.validate(json.loads(message.data), json.loads(schema.data))
                checked.add(channel.topic)
    assert len(messages["/system"]) == len(log.time)
    assert len(messages["/scene"]) == len(scene_rows(log.time))
    k = len(log.time) // 2
    uavs = json.loads(messages["/uavs"][k].data)
    assert messages["/uavs"][k].log_time == round(log.time[k] * 1e9)
    assert [u["uav"] for u in uavs["uavs"]] == [1, 2, 3, 4]
    third = uavs["uavs"][2]["position_m"]
    assert np.allclose([third["x"], third["y"], third["z"]], log.uav_pos[k, 2], rtol=0, atol=0)
    frame = json.loads(messages["/scene"][-1].data)
    ids = {e["id"] for e in frame["entities"]}
    assert {"uav1", "uav4", "cable1", "payload", "obstacle1", "target"} <= ids


def test_rerun_recording_has_every_entity_and_the_logged_positions(flown, tmp_path):
    pytest.importorskip("rerun")
    from tetherlift.analysis.replay import read_replay, write_replay

    scenario, log = flown
    write_replay(tmp_path / "replay.rrd", log, scenario)
    chunks = read_replay(tmp_path / "replay.rrd")
    expected = {f"/world/uav{i}" for i in range(1, 5)} | {
        "/world/cables",
        "/world/payload",
        "/world/payload_trail",
        "/world/obstacles",
        "/world/target",
        "/plots/tension/cable1",
        "/plots/tension_est/cable4",
        "/plots/spread",
        "/plots/J1",
        "/plots/J2",
        "/plots/swing_deg",
    }
    assert expected <= set(chunks)
    moving = [b for b in chunks["/world/uav3"] if "Transform3D:translation" in b.schema.names]
    seconds = np.concatenate([b.column("time").to_numpy().astype(np.int64) for b in moving]) / 1e9
    xyz = np.concatenate(
        [np.array(b.column("Transform3D:translation").to_pylist())[:, 0] for b in moving]
    )
    rows = scene_rows(log.time)
    assert np.allclose(seconds, log.time[rows])
    assert np.allclose(xyz, log.uav_pos[rows, 2], rtol=1e-6, atol=1e-5)  # stored as float32


def test_the_default_log_rate_fits_any_team_the_generator_makes():
    swarm = random_scenario(1, team_class="field", uav_count=4096)  # 1,747 s of 4,096 UAVs
    samples = swarm.duration / (swarm.dt * swarm.log_steps)
    assert swarm.log_every is None and samples * 4096 * 320 <= 4 * 2**30
