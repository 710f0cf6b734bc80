"""A slow first compilation is announced, with its expected time and its progress."""

import logging
import time

from tetherlift.jit import FIRST_GUESS_S, compile_notice


def test_a_slow_call_is_announced_with_the_last_time_then_progress_then_its_time(tmp_path, caplog):
    record = tmp_path / "compile_seconds"
    caplog.set_level(logging.INFO, logger="tetherlift.compile")
    with compile_notice("the loop", record, quiet_s=0.05, every_s=0.1):
        time.sleep(0.45)
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0] == (
        "compiling the loop once (numba; later runs load it from the cache): "
        f"about {FIRST_GUESS_S:.0f} s"  # nothing measured yet: the first guess
    )
    assert sum("still compiling" in line for line in lines) >= 2
    assert lines[-1].startswith("compiled the loop in")
    assert 0.4 < float(record.read_text()) < 5.0  # what the next notice says
    caplog.clear()
    record.write_text("42.0\n")
    with compile_notice("the loop", record, quiet_s=0.05, every_s=10.0):
        time.sleep(0.2)
    assert "about 42 s" in caplog.records[0].getMessage()


def test_a_quick_call_says_nothing(tmp_path, caplog):
    caplog.set_level(logging.INFO, logger="tetherlift.compile")
    with compile_notice("the loop", tmp_path / "compile_seconds", quiet_s=1.0):
        pass
    assert caplog.records == [] and not (tmp_path / "compile_seconds").exists()
