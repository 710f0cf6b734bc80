"""A simulated fleet on free loopback ports, and a pymavlink ground station for it."""

import os
import subprocess
import sys
from contextlib import contextmanager

import pytest

os.environ.setdefault("MAVLINK20", "1")  # as the fleet speaks
pytest.importorskip("pymavlink")

from pymavlink import mavutil

from tetherlift.mavlink.sitl import SimulatedFleet
from tetherlift.mavlink.wire import free_base_port
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import build_simulator


def free_ports(count: int) -> int:
    """A base port with ``count`` consecutive UDP ports free on loopback."""
    return free_base_port(count)


class GroundStation:
    """A pymavlink link to one vehicle that keeps every message it reads, by type."""

    def __init__(self, port: int):
        self.link = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=255, dialect="common"
        )
        self.box: dict[str, list] = {}

    def pump(self) -> None:
        """Keep what arrived (a socket left unread drops datagrams once its buffer fills)."""
        while (msg := self.link.recv_msg()) is not None:
            self.box.setdefault(msg.get_type(), []).append(msg)

    def read(self, kind: str) -> list:
        """The messages of ``kind`` that arrived since the last read of it."""
        self.pump()
        return self.box.pop(kind, [])

    def advance(self, fleet, seconds: float, chunk_s: float = 0.02) -> None:
        """Run the fleet ``seconds`` in lock-step, keeping what arrives as it goes."""
        for _ in range(max(1, round(seconds / chunk_s))):
            fleet.advance(chunk_s)
            self.pump()

    def command(self, command: int, *params: float) -> None:
        values = [*params, *([0.0] * (7 - len(params)))]
        self.link.mav.command_long_send(1, 1, command, 0, *values)


@pytest.fixture
def fleet():
    sim = build_simulator(load_scenario("paper-sim-4uav"))
    fleet = SimulatedFleet(sim, base_port=free_ports(sim.n), hold_s=1.0)
    yield fleet
    fleet.close()


@pytest.fixture
def station(fleet):
    port = fleet.vehicles[0].link.port.getsockname()[1]
    station = GroundStation(port)
    station.link.mav.heartbeat_send(6, 8, 0, 0, 0)  # a GCS says hello first
    yield station
    station.link.close()


@contextmanager
def sitl_process(base_port: int, duration_s: float = 600.0, *options: str):
    """``tetherlift sitl paper-sim-4uav`` (with ``options``) serving on ``base_port`` in
    another process (its first line read: it serves), ended with SIGTERM when the test is
    done (its ``duration_s`` only a bound: a cold first run of ``tetherlift fly`` may compile
    for a minute before it arms)."""
    command = [sys.executable, "-m", "tetherlift", "sitl", "paper-sim-4uav"]
    command += ["--base-port", str(base_port), "--duration", str(duration_s), *options]
    server = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        assert "4 vehicles on udp" in server.stdout.readline()
        yield server
    finally:
        server.terminate()
        server.wait(timeout=10)
        server.stdout.close()
