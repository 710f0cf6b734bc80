"""The command line: exit codes, one-line errors, benchmark output."""

import json

from tetherlift.cli.main import EXIT_BAD_INPUT, EXIT_OK, main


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
    assert err == ["tetherlift: error: --duration: must be > 0, got -1.0"]


def test_bench_prints_one_json_object_per_size(capsys):
    assert main(["bench", "flight", "--sizes", "3", "5", "--steps", "300"]) == EXIT_OK
    rows = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [r["n_uavs"] for r in rows] == [3, 5]
    for r in rows:
        assert r["bench"] == "flight"
        assert r["us_per_step"] > 0.0
        assert r["max_position_error_m"] < 0.05
