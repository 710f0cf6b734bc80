"""What both ends of the MAVLink links share: pymavlink itself (an optional extra, spoken as
MAVLink 2, as PX4 does), the vehicles' ports, and ticks paced to the wall clock."""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable

from tetherlift.errors import ConfigError


def load_pymavlink(command: str):
    """``(mavutil, common)``: pymavlink's connection module and its MAVLink 2 ``common``
    dialect; a ConfigError naming ``command`` when the extra is not installed."""
    os.environ.setdefault("MAVLINK20", "1")  # pymavlink's switch to MAVLink 2
    try:
        from pymavlink import mavutil
        from pymavlink.dialects.v20 import common
    except ImportError as err:
        raise ConfigError(
            f"{command}: needs pymavlink (pip install 'tetherlift[vehicles]')"
        ) from err
    return mavutil, common


def check_ports(base_port: int, n: int) -> None:
    """A ConfigError unless vehicles 1..n fit at ``base_port``, ``base_port + 1``, ..."""
    if not 1 <= base_port <= 65535 - n:
        raise ConfigError(f"base_port: must leave room for {n} ports, got {base_port}")


def free_base_port(count: int, host: str = "127.0.0.1") -> int:
    """A base port with ``count`` consecutive UDP ports free on ``host`` now (for vehicles
    and a team on one machine; another program may still take one before they bind)."""
    for _ in range(50):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.bind((host, 0))
            base = probe.getsockname()[1]
        if base + count > 65535:
            continue
        claimed = []
        try:
            for port in range(base, base + count):
                claimed.append(socket.socket(socket.AF_INET, socket.SOCK_DGRAM))
                claimed[-1].bind((host, port))
            return base
        except OSError:
            continue
        finally:
            for s in claimed:
                s.close()
    raise ConfigError(f"no {count} consecutive free UDP ports on {host}")


def run_paced(tick: Callable[[], None], period_s: float, going: Callable[[], bool]) -> None:
    """Call ``tick`` every ``period_s`` of wall clock while ``going()`` (checked before each
    tick); a late tick is not made up by sleeping less later, only by not sleeping."""
    start = time.perf_counter()
    k = 0
    while going():
        tick()
        k += 1
        delay = start + k * period_s - time.perf_counter()
        if delay > 0.0:
            time.sleep(delay)
