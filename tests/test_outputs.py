"""Output folders: one writer at a time, stale locks taken over, files replaced whole and
never written through a symbolic link."""

import json
import os
import subprocess
import sys

import pytest

from tetherlift.cli.main import main
from tetherlift.errors import ConfigError
from tetherlift.outputs import LOCK_NAME, OutputLock, atomic_path

RUN = ["run", "paper-sim-4uav", "--set", "duration=0.5", "--no-figures"]


def test_a_second_writer_is_refused_with_the_owners_pid(tmp_path, capsys):
    with OutputLock(tmp_path):
        assert main([*RUN, "--out", str(tmp_path)]) == 2
        line = capsys.readouterr().err.strip()
        assert f"is in use by PID {os.getpid()}" in line and "\n" not in line
        with pytest.raises(ConfigError, match="is in use"):
            OutputLock(tmp_path).acquire()
    assert not (tmp_path / "metrics.json").exists()
    assert not (tmp_path / LOCK_NAME).exists()  # released


def test_a_lock_whose_owner_died_is_taken_over(tmp_path, capsys):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    (tmp_path / LOCK_NAME).write_text(json.dumps({"pid": int(dead.stdout)}))
    assert main([*RUN, "--out", str(tmp_path)]) == 0
    assert (tmp_path / "metrics.json").is_file()


def test_a_symlinked_result_is_replaced_not_written_through(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").symlink_to(target)
    assert main([*RUN, "--out", str(out)]) == 0
    assert target.read_text() == "keep me"
    assert not (out / "metrics.json").is_symlink()
    assert json.loads((out / "metrics.json").read_text())["scenario"] == "paper-sim-4uav"


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "table.parquet"
    path.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(path) as temporary:
        assert temporary.parent == tmp_path and temporary.suffix == ".parquet"
        temporary.write_text("half")
        raise RuntimeError("disk full")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["table.parquet"]
    with atomic_path(path) as a, atomic_path(path) as b:
        assert a != b  # two writers never share a temporary name
        a.write_text("a")
        b.write_text("b")
    assert path.read_text() == "a"  # the last to finish wins, whole
