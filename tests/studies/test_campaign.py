"""Campaigns: deterministic missions, each written at once, resumable after kill -9."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pyarrow.parquet as pq
import pytest
import yaml

from tetherlift.errors import ConfigError
from tetherlift.studies.campaign import (
    CampaignSpec,
    campaign_missions,
    finished,
    load_campaign,
    run_campaign,
)

SPEC = {"name": "small", "seed": 3, "missions": 10, "classes": ["lab"]}


def test_the_same_seed_gives_the_same_missions_and_another_seed_others():
    a = campaign_missions(CampaignSpec(**SPEC))
    b = campaign_missions(CampaignSpec(**SPEC))
    c = campaign_missions(CampaignSpec(**{**SPEC, "seed": 4}))
    assert [m[2] for m in a] == [m[2] for m in b]
    assert [m[2] for m in a] != [m[2] for m in c]
    assert [m[0] for m in a] == [f"{k:06d}" for k in range(10)]


def test_a_base_with_draws_and_a_grid_crosses_them():
    spec = CampaignSpec(
        name="g",
        base="paper-sim-4uav",
        missions=3,
        draws={"payload.mass": (4.0, 8.0)},
        grid={"planner.c": [0.3, 0.7]},
    )
    missions = campaign_missions(spec)
    assert len(missions) == 6
    masses = [m[2].payload.mass for m in missions]
    assert all(4.0 <= x <= 8.0 for x in masses) and masses[0] == masses[1] != masses[2]
    assert [m[2].planner.c for m in missions[:2]] == [0.3, 0.7]


def test_payloads_cycle_after_the_faults_and_a_grid_flies_each_with_both_planners():
    spec = CampaignSpec(
        name="r",
        missions=4,
        classes=["lab"],
        layouts=["clear"],
        payloads=["point", "rigid"],
        grid={"planner.keep_level": [False, True]},
    )
    missions = campaign_missions(spec)
    assert [m[2].payload.model for m in missions] == ["point"] * 2 + ["rigid"] * 2 + [
        "point"
    ] * 2 + ["rigid"] * 2
    assert [m[1]["payload"] for m in missions[::2]] == ["point", "rigid", "point", "rigid"]
    assert [m[2].planner.keep_level for m in missions] == [False, True] * 4
    assert "payload" not in campaign_missions(CampaignSpec(**SPEC))[0][1]  # as before


def test_the_report_gives_rigid_payloads_success_within_the_tilt_limit(tmp_path):
    """Per value of the grid's axis, the rigid missions that succeeded with the payload
    within TILT_LIMIT_DEG all flight; point-mass missions are left out of that table."""
    import pyarrow as pa

    from tetherlift.studies.report import TILT_LIMIT_DEG, campaign_report

    def row(k, keep, tilt, outcome="reached"):
        return {
            "mission": f"{k:06d}",
            "set.payload": "point" if tilt is None else "rigid",
            "set.planner.keep_level": keep,
            "completed": True,
            "outcome": outcome,
            "payload_tilt_max_deg": tilt,
        }

    limit = TILT_LIMIT_DEG
    rows = [row(0, False, limit + 5), row(1, True, limit - 1), row(2, False, limit - 2)]
    rows += [row(3, True, limit), row(4, True, limit - 3, "failed"), row(5, False, None)]
    pa.parquet.write_table(pa.Table.from_pylist(rows), tmp_path / "campaign.parquet")
    text = campaign_report(tmp_path)
    success, level = text.split("## Rigid payloads")
    assert "| all | | 5/6 |" in success and "| planner.keep_level | True | 2/3 |" in success
    assert "| payload | rigid | 4/5 |" in success
    assert "| all | | 3/5 |" in level  # missions 1, 2 and 3
    assert "| planner.keep_level | False | 1/2 |" in level
    assert "| planner.keep_level | True | 2/3 |" in level


def test_a_wrong_campaign_file_names_the_field(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"name": "x", "missions": -1}))
    with pytest.raises(ConfigError, match=r"c.yaml: missions: Input should be greater"):
        load_campaign(path)
    path.write_text(yaml.safe_dump({"name": "x", "draws": {"payload.mass": [1, 2]}}))
    with pytest.raises(ConfigError, match=r"missions: give a number of random missions"):
        load_campaign(path)
    path.write_text(yaml.safe_dump({"name": "x", "mission": 5}))  # a typo
    with pytest.raises(
        ConfigError, match=r"c.yaml: mission: unknown field \(did you mean missions"
    ):
        load_campaign(path)
    # its name names the output folder: never a path out of results/
    path.write_text(yaml.safe_dump({"name": "../../escape", "missions": 2}))
    with pytest.raises(ConfigError, match=r"c.yaml: name: a name, not a path"):
        load_campaign(path)


def test_kill_minus_9_keeps_finished_missions_and_the_rerun_finishes_the_same_table(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(SPEC))
    whole = tmp_path / "whole"
    run_campaign(CampaignSpec(**SPEC), whole, jobs=1, progress=False)
    killed = tmp_path / "killed"
    command = [sys.executable, "-m", "tetherlift", "campaign", str(path), "--out", str(killed)]
    command += ["--jobs", "2", "--no-progress"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while len(finished(killed)) < 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    children = psutil.Process(process.pid).children(recursive=True)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    kept = finished(killed)
    assert 3 <= len(kept) < 10  # killed midway, every finished mission kept
    time.sleep(8.0)  # the workers give up 5 s after losing their scheduler
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]
    summary = run_campaign(load_campaign(path), killed, jobs=2, progress=False)
    assert summary["flown_now"] == 10 - len(kept)
    assert pq.read_table(killed / "campaign.parquet").equals(
        pq.read_table(whole / "campaign.parquet")
    )


def test_the_report_counts_successes_with_wilson_intervals_and_replays_the_worst(tmp_path):
    from scipy.stats import binomtest

    from tetherlift.scenarios.config import load_scenario
    from tetherlift.studies.engine import fly_point
    from tetherlift.studies.report import campaign_report

    spec = CampaignSpec(**{**SPEC, "missions": 6})
    run_campaign(spec, tmp_path, jobs=1, progress=False)
    rows = pq.read_table(tmp_path / "campaign.parquet").to_pylist()
    ok = sum(r["completed"] and r["reached_target"] and r["collisions"] == 0 for r in rows)
    ci = binomtest(ok, 6).proportion_ci(method="wilson")
    text = campaign_report(tmp_path)
    assert f"| all | | {ok}/6 | {ok / 6:.1%} | {ci.low:.1%} - {ci.high:.1%} |" in text
    assert "| class | lab |" in text
    replays = [
        line.split("`tetherlift run ")[1].rstrip("`")
        for line in text.splitlines()
        if "`tetherlift run " in line
    ]
    assert len(replays) == min(6 - ok, 5)
    for path in replays:  # the command replays the very mission
        label = path.split("/")[-2]
        row = next(r for r in rows if r["mission"] == label)
        again = fly_point(load_scenario(path))
        assert again["collisions"] == row["collisions"]
        assert again["tension_spread_final"] == row["tension_spread_final"]


DATA = Path(__file__).parent / "data"
SHORT = {"name": "short", "base": "paper-sim-4uav", "missions": 4, "draws": {"duration": [1, 2]}}


def test_damaged_or_deleted_mission_files_are_flown_again_to_the_same_table(tmp_path):
    spec = CampaignSpec(**SHORT)
    run_campaign(spec, tmp_path, jobs=1, progress=False)
    whole = pq.read_table(tmp_path / "campaign.parquet")
    metrics = tmp_path / "missions" / "000001" / "metrics.json"
    metrics.write_text(metrics.read_text()[:40])  # truncated
    (tmp_path / "table" / "000002.parquet").unlink()  # deleted
    (tmp_path / "table" / "000003.parquet").write_bytes(b"PAR1 not a table")  # garbage
    summary = run_campaign(spec, tmp_path, jobs=1, progress=False)
    assert summary["flown_now"] == summary["redone_now"] == 3
    assert pq.read_table(tmp_path / "campaign.parquet").equals(whole)
    assert run_campaign(spec, tmp_path, jobs=1, progress=False)["flown_now"] == 0


def test_a_folder_of_another_campaign_is_refused_in_one_line(tmp_path):
    run_campaign(CampaignSpec(**{**SHORT, "missions": 1}), tmp_path, jobs=1, progress=False)
    other = CampaignSpec(**{**SHORT, "missions": 1, "seed": 5})  # same name, another seed
    with pytest.raises(ConfigError, match=r"holds the missions of another campaign \('short'"):
        run_campaign(other, tmp_path, jobs=1, progress=False)


def test_a_mission_that_raises_or_kills_its_worker_is_recorded_and_the_rest_fly(
    tmp_path, monkeypatch
):
    from tetherlift.scenarios.config import load_scenario

    base = load_scenario("paper-sim-4uav").model_dump(mode="json")
    base.update(duration=1.0, planner={"kind": "poison:Poison"})
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    monkeypatch.setenv("TETHERLIFT_ALLOW_CODE", "1")  # the workers inherit both
    monkeypatch.setenv("PYTHONPATH", str(DATA))
    monkeypatch.syspath_prepend(str(DATA))
    spec = CampaignSpec(
        name="poisoned",
        base=str(tmp_path / "base.yaml"),
        grid={"planner.action": ["hold", "raise", "die", "hold"]},
    )
    out = tmp_path / "out"
    summary = run_campaign(spec, out, jobs=2, progress=False)
    assert summary["flown_now"] == 4  # a 1 s hold reaches nothing: all four "fail"
    rows = {r["mission"]: r for r in pq.read_table(out / "campaign.parquet").to_pylist()}
    assert [r["error"] is None for r in rows.values()] == [True, False, False, True]
    assert (
        rows["000000-0001"]["error"]
        == "ConfigError: planner: poison:Poison could not be built: poisoned mission"
    )
    assert rows["000000-0002"]["error"].startswith("its worker died: KilledWorker")
    assert rows["000000-0000"]["completed"] and rows["000000-0003"]["completed"]
