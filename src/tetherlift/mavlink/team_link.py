"""The team's side of the MAVLink links: what the vehicles say, in tetherlift's frames.

:class:`TeamLink` opens one pymavlink link per vehicle (UDP, as a ground station: system
255), keeps the newest telemetry of each (LOCAL_POSITION_NED, ATTITUDE_QUATERNION,
ATTITUDE_TARGET, HEARTBEAT, SYS_STATUS) and writes it into the team's
:class:`~tetherlift.contracts.ObservationArrays` in ENU and FLU, with each vehicle's health:
when it was last heard, whether it is armed and in which mode, how many of its messages
were lost on the way (gaps in MAVLink's sequence numbers). It sends the team's commands:
attitude setpoints with normalised thrust, position setpoints with velocity and
acceleration feed-forward, motion capture forwarded as external vision, arming, PX4 modes,
landing.

Nothing here knows the payload or the cables: the team reads only what its vehicles send.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from tetherlift.contracts import ObservationArrays
from tetherlift.mavlink import frames
from tetherlift.mavlink.px4 import AutoMode, MainMode, decode_custom_mode
from tetherlift.mavlink.wire import check_ports, load_pymavlink
from tetherlift.rotations import euler_and_rates_from_quat, quat_from_euler

GCS_SYSTEM = 255  # the team's own MAVLink system id (a ground station's)
ARMED_FLAG = 128  # MAV_MODE_FLAG_SAFETY_ARMED
SENSORS_NEEDED = 0b111  # SYS_STATUS: gyro, accelerometer, magnetometer present and healthy
ATTITUDE_MASK = 0b111  # SET_ATTITUDE_TARGET: body rates ignored, attitude and thrust used
POSITION_MASK = 0b100000000000  # SET_POSITION_TARGET_LOCAL_NED: yaw rate ignored, the rest used


@dataclass
class VehicleState:
    """The newest of what one vehicle said (tetherlift's frames), and its link's health."""

    heard_s: float = -np.inf  # wall clock of the last message, s
    pose_s: float = -np.inf  # of the last position and attitude, s
    pos: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m, ENU
    vel: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m/s, ENU
    quat: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))  # FLU->ENU
    body_rate: np.ndarray = field(default_factory=lambda: np.zeros(3))  # rad/s, FLU
    armed: bool = False
    mode: tuple[int, int] = (0, 0)  # PX4 (main, sub)
    healthy: bool = False  # SYS_STATUS says its sensors are present and healthy
    received: int = 0
    lost: int = 0  # messages missing from MAVLink's sequence
    last_seq: int | None = None
    acks: dict[int, int] = field(default_factory=dict)  # command -> its last result
    has_position: bool = False
    has_attitude: bool = False
    # ATTITUDE_TARGET: what the vehicle's own loops ask for (FLU->ENU) and its thrust (0-1)
    attitude_target: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    thrust_setpoint: float = 0.0
    has_target: bool = False


class TeamLink:
    """Links to n vehicles, vehicle i (from 1) at ``host:base_port + i - 1``, system i."""

    def __init__(
        self, n: int, base_port: int = 14540, host: str = "127.0.0.1", clock=time.monotonic
    ) -> None:
        mavutil, self._mav = load_pymavlink("fly")
        check_ports(base_port, n)
        self.clock = clock
        self.links = [
            mavutil.mavlink_connection(
                f"udpout:{host}:{base_port + i}", source_system=GCS_SYSTEM, dialect="common"
            )
            for i in range(n)
        ]
        self.vehicles = [VehicleState() for _ in range(n)]

    @property
    def n(self) -> int:
        return len(self.links)

    def close(self) -> None:
        for link in self.links:
            link.close()

    # -- in ----------------------------------------------------------------------------------

    def poll(self) -> None:
        """Read every message that arrived."""
        now = self.clock()
        for link, vehicle in zip(self.links, self.vehicles, strict=True):
            while (msg := link.recv_msg()) is not None:
                self._take(vehicle, msg, now)

    def _take(self, vehicle: VehicleState, msg, now: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        seq = msg.get_seq()
        if vehicle.last_seq is not None:
            vehicle.lost += (seq - vehicle.last_seq - 1) % 256
        vehicle.last_seq = seq
        vehicle.received += 1
        vehicle.heard_s = now
        if kind == "HEARTBEAT":
            vehicle.armed = bool(msg.base_mode & ARMED_FLAG)
            vehicle.mode = decode_custom_mode(msg.custom_mode)
        elif kind == "SYS_STATUS":
            needed = SENSORS_NEEDED
            vehicle.healthy = (msg.onboard_control_sensors_health & needed) == needed
        elif kind == "LOCAL_POSITION_NED":
            vehicle.pos = frames.world_vector([msg.x, msg.y, msg.z])
            vehicle.vel = frames.world_vector([msg.vx, msg.vy, msg.vz])
            vehicle.has_position = True
            vehicle.pose_s = now
        elif kind == "ATTITUDE_QUATERNION":
            vehicle.quat = frames.attitude([msg.q1, msg.q2, msg.q3, msg.q4])
            vehicle.body_rate = frames.body_vector([msg.rollspeed, msg.pitchspeed, msg.yawspeed])
            vehicle.has_attitude = True
            vehicle.pose_s = now
        elif kind == "ATTITUDE_TARGET":
            vehicle.attitude_target = frames.attitude(msg.q)
            vehicle.thrust_setpoint = float(msg.thrust)
            vehicle.has_target = True
        elif kind == "COMMAND_ACK":
            vehicle.acks[msg.command] = msg.result

    def observe(self, obs: ObservationArrays, time_s: float) -> None:
        """Write every vehicle's newest state into ``obs`` (ENU, FLU; Euler ZYX) at
        ``time_s``."""
        obs.time[0] = time_s
        for i, vehicle in enumerate(self.vehicles):
            obs.uav_pos[i] = vehicle.pos
            obs.uav_vel[i] = vehicle.vel
            angles = euler_and_rates_from_quat(*vehicle.quat, *vehicle.body_rate)
            roll, pitch, yaw, dr, dp, dy = angles
            obs.euler[i] = (roll, pitch, yaw)
            obs.euler_rate[i] = (dr, dp, dy)
            obs.body_rate[i] = vehicle.body_rate

    def silent(self, timeout_s: float, now: float | None = None) -> list[int]:
        """The vehicles (numbered from 1) not heard for ``timeout_s`` by ``now`` (default the
        clock now; a tick passes the time it polled at, so that its own computing is not
        taken for the vehicles' silence)."""
        now = self.clock() if now is None else now
        return [i + 1 for i, v in enumerate(self.vehicles) if now - v.heard_s > timeout_s]

    # -- out ---------------------------------------------------------------------------------

    def hello(self) -> None:
        """A ground station's heartbeat to every vehicle (so that it answers)."""
        m = self._mav
        for link in self.links:
            link.mav.heartbeat_send(m.MAV_TYPE_GCS, m.MAV_AUTOPILOT_INVALID, 0, 0, 0)

    def request_pose_rate(self, rate_hz: float, thrust: bool = False) -> None:
        """Ask every vehicle for its position and attitude (LOCAL_POSITION_NED,
        ATTITUDE_QUATERNION), and with ``thrust`` for what its own loops ask for
        (ATTITUDE_TARGET), at ``rate_hz`` (SET_MESSAGE_INTERVAL)."""
        m = self._mav
        pose = [m.MAVLINK_MSG_ID_LOCAL_POSITION_NED, m.MAVLINK_MSG_ID_ATTITUDE_QUATERNION]
        if thrust:
            pose.append(m.MAVLINK_MSG_ID_ATTITUDE_TARGET)
        for i in range(self.n):
            for message_id in pose:
                self.command(i, m.MAV_CMD_SET_MESSAGE_INTERVAL, message_id, 1e6 / rate_hz)

    def attitude(self, i: int, euler, normalised_thrust: float) -> None:
        """Vehicle i's (from 0) attitude setpoint: Euler angles (ENU, FLU; rad) and thrust."""
        q = frames.attitude(quat_from_euler(*euler))
        self.links[i].mav.set_attitude_target_send(
            0, i + 1, 1, ATTITUDE_MASK, q, 0.0, 0.0, 0.0, float(normalised_thrust)
        )

    def position(self, i: int, pos, vel, acc, yaw_rad: float) -> None:
        """Vehicle i's (from 0) position setpoint: position (m), velocity (m/s) and
        acceleration feed-forward (m/s^2), all ENU, and heading (rad, ENU), in NED."""
        p, v, a = (frames.world_vector(x) for x in (pos, vel, acc))
        self.links[i].mav.set_position_target_local_ned_send(
            0,
            i + 1,
            1,
            self._mav.MAV_FRAME_LOCAL_NED,
            POSITION_MASK,
            *p,
            *v,
            *a,
            frames.yaw(yaw_rad),
            0.0,
        )

    def vision(self, i: int, time_s: float, pos, quat) -> None:
        """Vehicle i's (from 0) pose from motion capture, forwarded as external vision:
        ODOMETRY in MAV_FRAME_LOCAL_FRD (the same turn to NED as every setpoint) and
        MAV_FRAME_BODY_FRD, from a motion-capture estimator, velocity and covariances
        unknown (NaN). ``pos`` m world, ``quat`` body (FLU) to world, ``time_s`` its time."""
        m = self._mav
        unknown = [np.nan] * 3
        self.links[i].mav.odometry_send(
            int(time_s * 1e6),
            m.MAV_FRAME_LOCAL_FRD,
            m.MAV_FRAME_BODY_FRD,
            *frames.world_vector(pos),
            frames.attitude(quat),
            *unknown,
            *unknown,
            [np.nan] * 21,
            [np.nan] * 21,
            0,
            m.MAV_ESTIMATOR_TYPE_MOCAP,
        )

    def command(self, i: int, command: int, *params: float) -> None:
        """A COMMAND_LONG to vehicle i (from 0)."""
        values = [*params, *([0.0] * (7 - len(params)))]
        self.vehicles[i].acks.pop(command, None)
        self.links[i].mav.command_long_send(i + 1, 1, command, 0, *values)

    def set_mode(self, i: int, main: MainMode, sub: int = 0) -> None:
        m = self._mav
        custom = m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        self.command(i, m.MAV_CMD_DO_SET_MODE, custom, int(main), int(sub))

    def arm(self, i: int) -> None:
        self.command(i, self._mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)

    def hold(self, i: int) -> None:
        self.set_mode(i, MainMode.AUTO, AutoMode.LOITER)

    def land(self, i: int) -> None:
        self.set_mode(i, MainMode.AUTO, AutoMode.LAND)
