"""``tetherlift compare``, ``tetherlift schema`` and the swing metric."""

import csv
import json

import jsonschema
import numpy as np
import pytest
import yaml

from tetherlift.analysis.metrics import payload_swing_deg
from tetherlift.cli.main import EXIT_OK, main
from tetherlift.cli.schema import scenario_schema
from tetherlift.runlog import RunLog, make_log
from tetherlift.scenarios.config import BUILTIN_DIR, builtin_names


def test_compare_writes_the_table_and_tension_balance_shares_best(tmp_path, capsys):
    """On the paper's 4-UAV mission the paper's planner ends with the tensions shared; the
    rigid formation and J2 alone leave them as the unequal cables make them."""
    out = tmp_path / "cmp"
    planners = "tension-balance,fixed-formation,position-only,decentralized"
    argv = ["compare", "paper-sim-4uav", "--planners", planners, "--out", str(out)]
    assert main([*argv, "--jobs", "2"]) == EXIT_OK
    assert "| paper-sim-4uav | tension-balance | smc | yes |" in capsys.readouterr().out
    rows = {r["planner"]: r for r in csv.DictReader((out / "compare.csv").open())}
    assert set(rows) == set(planners.split(","))
    spread = {k: float(r["tension_spread_final"]) for k, r in rows.items()}
    assert spread["tension-balance"] < 0.05
    assert spread["tension-balance"] < 0.1 * min(spread["fixed-formation"], spread["position-only"])
    table = (out / "compare.md").read_text()
    assert table.count("\n") == 2 + len(rows) + 1 + 2 + len(rows)  # the rows, the summary
    assert "| tension-balance | smc | 1/1 |" in table
    assert (out / "compare.png").stat().st_size > 10_000


def test_every_builtin_scenario_validates_against_the_published_schema(capsys):
    assert main(["schema"]) == EXIT_OK
    schema = json.loads(capsys.readouterr().out)
    assert schema == json.loads(json.dumps(scenario_schema()))
    for name in builtin_names():
        jsonschema.validate(yaml.safe_load((BUILTIN_DIR / f"{name}.yaml").read_text()), schema)
    bad = yaml.safe_load((BUILTIN_DIR / "paper-sim-4uav.yaml").read_text())
    bad["planner"]["c"] = "fast"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)
    bad["planner"] = {"kind": "fixed-formation", "replan_period_s": 2.0}
    jsonschema.validate(bad, schema)
    bad["planner"]["c"] = 0.5  # not a field of that kind
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


def test_the_swing_angle_is_that_of_the_payload_below_the_formation():
    arrays = make_log(3, 4, 0)
    arrays.count[0] = 3
    corners = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    arrays.uav_pos[:, :, :2] = corners
    arrays.uav_pos[:, :, 2] = 5.0
    arrays.payload_pos[0] = (0.0, 0.0, 2.0)  # straight below
    arrays.payload_pos[1] = (3.0, 0.0, 2.0)  # as far out as below: 45 deg
    arrays.payload_pos[2] = (0.0, -3.0 * np.sqrt(3.0), 2.0)  # 60 deg
    swing = payload_swing_deg(RunLog.from_arrays(arrays))
    np.testing.assert_allclose(swing, [0.0, 45.0, 60.0], atol=1e-12)
