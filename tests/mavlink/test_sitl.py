"""The simulated fleet speaks MAVLink as a PX4 vehicle in offboard does (lock-stepped)."""

import math
import time

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mav

from tetherlift.errors import ConfigError
from tetherlift.mavlink import frames
from tetherlift.mavlink.px4 import AutoMode, Flight, MainMode, decode_custom_mode
from tetherlift.mavlink.sitl import LAND_SPEED_M_S, LinkQuality, SimulatedFleet
from tetherlift.rotations import quat_from_euler
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import build_simulator

from .conftest import GroundStation, free_ports, sitl_process

SETPOINT_S = 0.02  # 50 Hz


def _stream(fleet, station, seconds, q, thrust):
    for _ in range(round(seconds / SETPOINT_S)):
        station.link.mav.set_attitude_target_send(0, 1, 1, 0b111, q, 0, 0, 0, thrust)
        station.advance(fleet, SETPOINT_S)


def _acks(station) -> dict[int, int]:
    """The results of the commands acknowledged since the last look, by command."""
    acks = station.read("COMMAND_ACK")
    results = {m.command: m.result for m in acks}
    assert len(results) == len(acks)  # one answer per command
    return results


def _level_ned():
    """The start attitude of paper-sim-4uav's UAVs (level, facing east) in NED."""
    return frames.attitude(quat_from_euler(0.0, 0.0, 0.0))


def test_heartbeat_says_px4_disarmed_and_arming_needs_a_setpoint_stream(fleet, station):
    station.advance(fleet, 1.1)
    beats = station.read("HEARTBEAT")
    assert len(beats) == 2  # 1 Hz, the first at once
    assert beats[-1].autopilot == mav.MAV_AUTOPILOT_PX4
    assert beats[-1].type == mav.MAV_TYPE_QUADROTOR
    assert not beats[-1].base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    station.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    station.link.mav.command_int_send(  # DO_SET_MODE as COMMAND_INT, as some clients send it
        1, 1, 0, mav.MAV_CMD_DO_SET_MODE, 0, 0, 1, MainMode.OFFBOARD, 0, 0, 0, 0, 0
    )
    station.advance(fleet, SETPOINT_S)
    assert _acks(station) == {
        mav.MAV_CMD_COMPONENT_ARM_DISARM: mav.MAV_RESULT_DENIED,
        mav.MAV_CMD_DO_SET_MODE: mav.MAV_RESULT_DENIED,
    }
    # a disarmed vehicle stands still where it is
    position = station.read("LOCAL_POSITION_NED")[-1]
    assert math.hypot(position.vx, position.vz) == 0.0


def test_offboard_attitude_setpoints_fly_the_vehicle_and_a_lost_stream_holds_then_lands(
    fleet, station
):
    q = _level_ned()
    _stream(fleet, station, 0.2, q, 0.3)
    station.command(mav.MAV_CMD_DO_SET_MODE, 1, MainMode.OFFBOARD)
    _stream(fleet, station, 0.04, q, 0.3)
    station.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    _stream(fleet, station, 0.04, q, 0.3)
    assert _acks(station) == {
        mav.MAV_CMD_DO_SET_MODE: mav.MAV_RESULT_ACCEPTED,
        mav.MAV_CMD_COMPONENT_ARM_DISARM: mav.MAV_RESULT_ACCEPTED,
    }
    start = station.read("LOCAL_POSITION_NED")[-1]
    _stream(fleet, station, 1.0, q, 0.9)  # far more than its weight and its cable's share
    climbed = station.read("LOCAL_POSITION_NED")[-1]
    assert start.z - climbed.z > 1.0  # NED: up is -z
    beat = station.read("HEARTBEAT")[-1]
    assert beat.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    assert decode_custom_mode(beat.custom_mode) == (MainMode.OFFBOARD, 0)
    # a roll setpoint of 0.2 rad (the right side down), tracked and reported in NED
    rolled = frames.attitude(quat_from_euler(0.2, 0.0, 0.0))
    _stream(fleet, station, 1.0, rolled, 0.45)
    attitude = station.read("ATTITUDE")[-1]
    assert abs(attitude.roll - 0.2) < 0.02 and abs(attitude.yaw - math.pi / 2) < 0.02
    # the stream stops: hold after 0.5 s, land after the hold (1 s in this fleet)
    station.advance(fleet, 0.44)
    station.read("HEARTBEAT")
    station.advance(fleet, 0.1 + 1.0)  # a heartbeat is due in this second
    beat = station.read("HEARTBEAT")[-1]
    assert decode_custom_mode(beat.custom_mode) == (MainMode.AUTO, AutoMode.LOITER)
    station.advance(fleet, 1.0)
    beat = station.read("HEARTBEAT")[-1]
    assert decode_custom_mode(beat.custom_mode) == (MainMode.AUTO, AutoMode.LAND)
    events = fleet.vehicles[0].commander.events
    assert [e.split(": ")[1] for e in events] == [
        "offboard",
        "armed",
        "setpoints lost, hold",
        "land",
    ]


def test_position_setpoints_in_ned_are_flown_by_the_vehicles_own_position_loop(fleet, station):
    st = fleet.sim.live_state
    goal_enu = st.uav_pos[0] + np.array([0.0, 0.0, 1.0])  # a metre up
    north, east, down = frames.world_vector(goal_enu)

    def send():
        station.link.mav.set_position_target_local_ned_send(
            0,
            1,
            1,
            mav.MAV_FRAME_LOCAL_NED,
            0b110111111000,
            north,
            east,
            down,
            0,
            0,
            0,
            0,
            0,
            0,
            frames.yaw(0.0),
            0,
        )

    for _ in range(10):
        send()
        station.advance(fleet, SETPOINT_S)
    station.command(mav.MAV_CMD_DO_SET_MODE, 1, MainMode.OFFBOARD)
    station.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    for _ in range(round(6.0 / SETPOINT_S)):
        send()
        station.advance(fleet, SETPOINT_S)
    assert np.linalg.norm(st.uav_pos[0] - goal_enu) < 0.1
    # ODOMETRY, as PX4 sends it: the pose of LOCAL_POSITION_NED, the velocity in FRD
    odometry = station.read("ODOMETRY")[-1]
    local = station.read("LOCAL_POSITION_NED")[-1]
    assert (odometry.x, odometry.y, odometry.z) == pytest.approx((local.x, local.y, local.z))
    assert odometry.frame_id == mav.MAV_FRAME_LOCAL_NED
    assert odometry.child_frame_id == mav.MAV_FRAME_BODY_FRD
    speed = np.linalg.norm([local.vx, local.vy, local.vz])
    assert np.linalg.norm([odometry.vx, odometry.vy, odometry.vz]) == pytest.approx(speed, abs=1e-6)


def test_a_lossy_link_loses_its_share_and_delays_the_rest_within_its_jitter():
    quality = LinkQuality(latency_s=0.01, jitter_s=0.005, loss=0.3)
    rng = np.random.default_rng(1)
    arrivals = [quality.delivery(1.0, rng) for _ in range(4000)]
    lost = sum(a is None for a in arrivals) / len(arrivals)
    assert abs(lost - 0.3) < 0.03
    delays = np.array([a - 1.0 for a in arrivals if a is not None])
    assert delays.min() >= 0.01 and delays.max() < 0.015
    with pytest.raises(ConfigError, match="loss"):
        LinkQuality(loss=1.0)


def test_a_fleet_refuses_ports_it_cannot_have():
    sim = build_simulator(load_scenario("paper-sim-4uav"))
    with pytest.raises(ConfigError, match="base_port"):
        SimulatedFleet(sim, base_port=65534)


def test_a_port_in_use_is_one_line_naming_the_vehicle(fleet):
    port = fleet.vehicles[0].link.port.getsockname()[1]
    sim = build_simulator(load_scenario("paper-sim-4uav"))
    with pytest.raises(ConfigError, match=rf"base_port: vehicle 1 cannot listen on .*:{port}"):
        SimulatedFleet(sim, base_port=port)


def test_the_sitl_command_serves_the_fleet_and_prints_each_vehicles_events():
    base = free_ports(4)
    with sitl_process(base, duration_s=30.0) as server:
        station = GroundStation(base + 1)  # vehicle 2
        deadline = time.monotonic() + 10.0
        while not station.read("HEARTBEAT") and time.monotonic() < deadline:
            station.link.mav.heartbeat_send(6, 8, 0, 0, 0)
            time.sleep(0.2)
        station.link.mav.command_long_send(2, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, *[0] * 6)
        assert "vehicle 2: " in server.stdout.readline()
        server.terminate()  # SIGTERM: the fleet stops, the command returns 0
        assert server.wait(timeout=10) == 0


def test_land_descends_at_the_landing_speed_whatever_arrives_meanwhile(fleet, station):
    q = frames.attitude(quat_from_euler(0.0, 0.0, 0.0))
    _stream(fleet, station, 0.2, q, 0.3)
    station.command(mav.MAV_CMD_DO_SET_MODE, 1, MainMode.OFFBOARD)
    station.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    _stream(fleet, station, 0.5, q, 0.35)
    station.command(mav.MAV_CMD_NAV_LAND)
    station.advance(fleet, SETPOINT_S)
    ref = fleet.setpoints.ref
    before = ref.pos[0, 2]
    _stream(fleet, station, 1.0, q, 0.35)  # setpoints still arriving: they do not count
    assert fleet.vehicles[0].commander.flight == Flight.LAND
    assert before - ref.pos[0, 2] == pytest.approx(1.0 * LAND_SPEED_M_S, rel=0.02)
