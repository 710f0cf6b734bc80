"""A client nobody here wrote: MAVSDK connects to a simulated vehicle, reads its telemetry,
starts offboard with attitude setpoints, arms, and sees the vehicle answer."""

import threading
import time

import pytest

pytest.importorskip("mavsdk")

from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action import Action
from mavsdk.plugins.offboard import Attitude, Offboard
from mavsdk.plugins.telemetry import FlightMode, Telemetry


def _wait(condition, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.05)
    return False


def test_mavsdk_flies_a_simulated_vehicle_in_offboard(fleet):
    fleet.advance(0.01)  # compiled before the clock starts
    stop = threading.Event()
    server = threading.Thread(target=fleet.serve, kwargs={"stop": stop.is_set}, daemon=True)
    server.start()
    port = fleet.vehicles[0].link.port.getsockname()[1]
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        mavsdk.add_any_connection(f"udpout://127.0.0.1:{port}")
        system = mavsdk.first_autopilot(timeout_s=10.0)
        assert system is not None
        telemetry = Telemetry(system)
        assert _wait(lambda: telemetry.attitude_euler().timestamp_us > 0, 5.0)
        assert abs(telemetry.attitude_euler().yaw_deg - 90.0) < 0.5  # level, facing east
        assert not telemetry.armed()
        offboard, action = Offboard(system), Action(system)
        offboard.set_attitude(Attitude(0.0, 0.0, 90.0, 0.45))
        offboard.start()
        action.arm()
        assert _wait(telemetry.armed, 2.0)
        assert _wait(lambda: telemetry.flight_mode() == FlightMode.OFFBOARD, 2.0)
        offboard.set_attitude(Attitude(10.0, 0.0, 90.0, 0.45))
        assert _wait(lambda: abs(telemetry.attitude_euler().roll_deg - 10.0) < 1.0, 5.0)
    finally:
        stop.set()
        server.join()
        mavsdk.destroy()
    events = [e.split(": ")[1] for e in fleet.vehicles[0].commander.events]
    assert events[:2] == ["offboard", "armed"]
