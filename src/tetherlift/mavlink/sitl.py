"""The truth simulator served as a fleet of MAVLink vehicles on UDP loopback.

Vehicle i (numbered from 1) is MAVLink system i, component 1 (the autopilot), listening on
``host:base_port + i - 1`` (PX4's SITL convention: 14540 for the first); it answers whoever
last sent to it. Each behaves as PX4 does in offboard (:mod:`tetherlift.mavlink.px4`) and
flies with its own controllers (:mod:`tetherlift.mavlink.autopilot`); all of them share one
truth simulator, payload and cables included.

It sends, in NED and FRD: HEARTBEAT (armed state and PX4 custom mode) and SYS_STATUS at
1 Hz, EXTENDED_SYS_STATE (landed state) at 5 Hz, ATTITUDE, ATTITUDE_QUATERNION,
LOCAL_POSITION_NED, ODOMETRY (pose in NED, velocity in FRD, as PX4), HIGHRES_IMU and
ATTITUDE_TARGET (the attitude and normalised thrust its own loops ask for, as PX4 streams it)
at 50 Hz (SET_MESSAGE_INTERVAL changes a rate), and COMMAND_ACK for every command. It takes
COMMAND_LONG and COMMAND_INT (arm/disarm, DO_SET_MODE, NAV_LAND,
SET_MESSAGE_INTERVAL, REQUEST_MESSAGE), SET_ATTITUDE_TARGET (quaternion and normalised
thrust) and SET_POSITION_TARGET_LOCAL_NED (position, velocity, acceleration, yaw).

With ``vision_timeout_s`` a vehicle has a local position estimate only while external
vision arrives (ODOMETRY in MAV_FRAME_LOCAL_FRD from a vision or motion-capture estimator,
or VISION_POSITION_ESTIMATE), as a PX4 vehicle indoors with EKF2 fusing it and nothing
else: until the first fix it sends no position and refuses to arm, and a fix older than
``vision_timeout_s`` makes it land. Its estimate is still its true state; how far the last
fix was from it is kept (``vision_error_m``), which tells a wrong frame at once.

A disarmed vehicle stands still where it is (on its stand, or held by hand: the fleet holds
it kinematically), so a team can be armed in the air one vehicle at a time; once armed it
flies on its own thrust. Links can be given latency, jitter and loss, both ways.

:meth:`SimulatedFleet.advance` runs in simulated time (lock-step, for tests: no sleeping);
:meth:`SimulatedFleet.serve` paces the same ticks to the wall clock.
"""

from __future__ import annotations

import math
import socket
from dataclasses import dataclass, field

import numpy as np

from tetherlift.binding import bind
from tetherlift.contracts import (
    BoxArrays,
    CommandArrays,
    Signals,
    make_controller_report,
    make_estimate_arrays,
    make_estimator_health,
    make_loss_report,
    make_observation_arrays,
    make_planner_report,
    make_sensor_readings,
)
from tetherlift.control.gains import ControlGains
from tetherlift.control.stack import FlightStack
from tetherlift.errors import ConfigError
from tetherlift.mavlink import frames
from tetherlift.mavlink.autopilot import fleet_signals, fly_vehicles, make_setpoints
from tetherlift.mavlink.px4 import FORCE_DISARM, AutoMode, Flight, MainMode, OffboardVehicle
from tetherlift.mavlink.wire import check_ports, load_pymavlink, run_paced
from tetherlift.plugins import ControllerContext
from tetherlift.rotations import euler_from_quat, quat_from_euler
from tetherlift.runlog import LogRowArguments, RunLog, make_log, write_bound_row
from tetherlift.sim.sensors import MotionCapture
from tetherlift.vehicles import GRAVITY_M_S2

TICK_S = 0.004  # s of simulated time between two looks at the links (250 Hz)
LOG_CHUNK_ROWS = 25_000  # rows of the truth's log a chunk (100 s at a row a tick)
LAND_SPEED_M_S = 0.5  # the descent of LAND (PX4's MPC_LAND_SPEED)
LANDED_SPEED_M_S = 0.2  # slower than this, and near the floor: landed
DEFAULT_RATES_HZ = {
    "HEARTBEAT": 1.0,
    "SYS_STATUS": 1.0,
    "EXTENDED_SYS_STATE": 5.0,
    "ATTITUDE": 50.0,
    "ATTITUDE_QUATERNION": 50.0,
    "LOCAL_POSITION_NED": 50.0,
    "ODOMETRY": 50.0,
    "HIGHRES_IMU": 50.0,
    "ATTITUDE_TARGET": 50.0,
}
MAV_RESULT_ACCEPTED, MAV_RESULT_DENIED, MAV_RESULT_UNSUPPORTED = 0, 2, 3
# The vehicles' own attitude loop: PX4's attitude gains (MC_ROLL_P, MC_PITCH_P, MC_YAW_P, 1/s)
# as C_a, its rate loop's bandwidth as R_a; the position loop as the paper's.
AUTOPILOT_GAINS = ControlGains(attitude_c=(6.5, 6.5, 2.8), attitude_r=(20.0, 20.0, 10.0))


def _claim(host: str, port: int) -> None:
    """OSError if ``host:port`` is taken (pymavlink's own sockets share a port silently)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind((host, port))


def _number(value) -> float:
    """A command's parameter, 0 when not given (NaN) or not finite."""
    return float(value) if math.isfinite(value) else 0.0


@dataclass(frozen=True)
class LinkQuality:
    """How a link between the team and a vehicle degrades messages, both ways."""

    latency_s: float = 0.0  # s, every message's delay
    jitter_s: float = 0.0  # s, plus a uniform delay in [0, jitter_s)
    loss: float = 0.0  # share of messages lost

    def __post_init__(self) -> None:
        for name in ("latency_s", "jitter_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name}: must be >= 0 s, got {value}")
        if not 0.0 <= self.loss < 1.0:
            raise ConfigError(f"loss: must be in [0, 1), got {self.loss}")

    def delivery(self, now_s: float, rng: np.random.Generator) -> float | None:
        """When a message sent now arrives (None: lost)."""
        if self.loss > 0.0 and rng.random() < self.loss:
            return None
        jitter = rng.random() * self.jitter_s if self.jitter_s > 0.0 else 0.0
        return now_s + self.latency_s + jitter


@dataclass
class _Vehicle:
    """One vehicle's link and commander."""

    link: object
    commander: OffboardVehicle
    thrust_map: frames.ThrustMap
    intervals_s: dict[str, float]
    last_sent_s: dict[str, float] = field(default_factory=dict)
    vision_s: float = -math.inf  # when the last external-vision fix arrived, s
    vision_error_m: float = math.nan  # its distance from the true position, m
    inbox: list = field(default_factory=list)  # (arrival s, message)
    outbox: list = field(default_factory=list)  # (arrival s, bytes)
    heard: bool = False


class SimulatedFleet:
    """A scenario's truth simulator as n MAVLink vehicles (see the module docstring).

    Parameters
    ----------
    sim : the truth simulator (its current state is the start), for example
        :func:`tetherlift.scenarios.mission.build_simulator` of a scenario.
    base_port : UDP port of vehicle 1; vehicle i listens on ``base_port + i - 1``.
    host : the address the vehicles listen on (loopback by default).
    quality : :class:`LinkQuality` of every link.
    floor_height_m : m, where a landing vehicle touches down (default 0).
    stream_timeout_s, hold_s : the commander's setpoint timeout and failsafe hold, s.
    vision_timeout_s : s, if given every vehicle needs external vision within this long to
        have a position estimate (see the module docstring); None: it has its own.
    seed : of the links' losses and jitter.
    """

    def __init__(
        self,
        sim,
        base_port: int = 14540,
        host: str = "127.0.0.1",
        quality: LinkQuality | None = None,
        floor_height_m: float = 0.0,
        stream_timeout_s: float = 0.5,
        hold_s: float = 5.0,
        seed: int = 0,
        vision_timeout_s: float | None = None,
    ) -> None:
        mavutil, self._mav = load_pymavlink("sitl")
        if vision_timeout_s is not None and not vision_timeout_s > 0.0:
            raise ConfigError(f"vision_timeout: must be > 0 s, got {vision_timeout_s}")
        self.vision_timeout_s = vision_timeout_s
        check_ports(base_port, sim.n)
        self.sim = sim
        self.quality = LinkQuality() if quality is None else quality
        self.floor_height_m = float(floor_height_m)
        self._rng = np.random.default_rng(seed)
        n = sim.n
        self._steps_per_tick = max(1, round(TICK_S / sim.dt))
        sensors = MotionCapture().build(n, sim.dt)
        self._obs = make_observation_arrays(n, len(sim.obstacles))
        start = sim.live_state.uav_pos.copy()
        context = ControllerContext(sim.team, sim.dt, start)
        stack = FlightStack.from_context(context, AUTOPILOT_GAINS)
        self._autopilot = BoxArrays(stack.params, stack.state)
        self.setpoints = make_setpoints(start)
        readings = make_sensor_readings(n)
        self._signals = fleet_signals(sim, self._obs, readings, self.setpoints, stack.state)
        self._sensor = sensors
        self._inv_mass = sim.model.uav_inv_mass.copy()
        self.vehicles = []
        for i in range(n):
            try:
                _claim(host, base_port + i)
                link = mavutil.mavlink_connection(
                    f"udpin:{host}:{base_port + i}",
                    source_system=i + 1,
                    source_component=1,
                    dialect="common",
                )
            except OSError as err:
                self.close()
                raise ConfigError(
                    f"base_port: vehicle {i + 1} cannot listen on {host}:{base_port + i} "
                    f"({err.strerror or err})"
                ) from None
            self.vehicles.append(
                _Vehicle(
                    link=link,
                    commander=OffboardVehicle(
                        stream_timeout_s=stream_timeout_s,
                        hold_s=hold_s,
                        position_valid=vision_timeout_s is None,
                    ),
                    thrust_map=frames.ThrustMap(float(sim.team.thrust_max[i])),
                    intervals_s={k: 1.0 / v for k, v in DEFAULT_RATES_HZ.items()},
                )
            )
            self._hold_on_stand(i)
        self._last_vel = sim.live_state.uav_vel.copy()
        self._last_time = self.time_s
        self._truth_signals = Signals(
            readings=readings,
            health=make_estimator_health(n),
            losses=make_loss_report(n),
            obs=self._obs,
            est=make_estimate_arrays(n),
            cable=make_estimate_arrays(n),
            ref=self.setpoints.ref,
            cmd=CommandArrays(stack.state.thrust_cmd, stack.state.torque_cmd),
            planner=make_planner_report(),
            controller=make_controller_report(n),
        )
        self._logs: list[RunLog] = []
        self._new_log_chunk()

    # -- the vehicles' bodies ---------------------------------------------------------------

    def _hold_on_stand(self, i: int) -> None:
        """Vehicle i disarmed: held still where it is (kinematic, at rest)."""
        st = self.sim.live_state
        self.sim.model.uav_inv_mass[i] = 0.0
        st.uav_vel[i] = 0.0
        self.setpoints.flight[i] = int(Flight.DISARMED)

    def _release(self, i: int) -> None:
        """Vehicle i armed: it flies on its own thrust, its observer started afresh."""
        self.sim.model.uav_inv_mass[i] = self._inv_mass[i]
        cs = self._autopilot.state
        cs.xi1[i] = 0.0  # at rest: T^ = xi1 - m L1 v starts at 0
        cs.xi2[i] = 0.0
        cs.thrust_cmd[i] = self.sim.team.mass[i] * GRAVITY_M_S2

    @property
    def time_s(self) -> float:
        """Simulated time now, s."""
        return float(self.sim.live_state.time[0])

    def landed(self, i: int) -> bool:
        """Vehicle i is at the floor and slow."""
        st = self.sim.live_state
        low = st.uav_pos[i, 2] - self.floor_height_m <= 2.0 * self.sim.team.body_radius[i]
        return bool(low and np.linalg.norm(st.uav_vel[i]) < LANDED_SPEED_M_S)

    # -- the loop ----------------------------------------------------------------------------

    def advance(self, seconds: float) -> None:
        """Run ``seconds`` of simulated time (whole steps), looking at the links every tick
        (lock-step: as fast as it computes)."""
        left = max(1, round(seconds / self.sim.dt))
        while left > 0:
            steps = min(left, self._steps_per_tick)
            self._tick(steps)
            left -= steps

    def serve(self, seconds: float | None = None, stop=None) -> None:
        """Run in real time for ``seconds`` (or until ``stop()`` is true, or forever)."""
        tick_s = self._steps_per_tick * self.sim.dt
        ticks = [0]

        def going() -> bool:
            if seconds is not None and ticks[0] * tick_s >= seconds:
                return False
            ticks[0] += 1
            return not (stop is not None and stop())

        run_paced(self._tick, tick_s, going)

    def _new_log_chunk(self) -> None:
        self._log = make_log(LOG_CHUNK_ROWS, self.sim.n, len(self.sim.obstacles))
        row = LogRowArguments(self._log, self.sim.live_state, self._truth_signals, False)
        self._log_row = bind(row)

    def truth_log(self) -> RunLog:
        """The truth of the flight so far, a row a tick (:class:`~tetherlift.runlog.RunLog`;
        the team's fields empty: the fleet knows only the truth and its own autopilots)."""
        return RunLog.concatenate([*self._logs, RunLog.from_arrays(self._log)])

    @property
    def log_steps(self) -> int:
        """Control steps between two rows of :meth:`truth_log`."""
        return self._steps_per_tick

    def truth_metrics(self, scenario, wall_time_s: float) -> dict | None:
        """The truth's metrics of the flight so far, as ``tetherlift run`` writes them
        (:func:`tetherlift.analysis.metrics.truth_metrics` of :meth:`truth_log`, sampled a
        row a tick), for the ``scenario`` the fleet flies; None before two rows."""
        from tetherlift.analysis.metrics import truth_metrics

        log = self.truth_log()
        if len(log.time) < 2:
            return None
        sampled = scenario.model_copy(update={"log_steps": self.log_steps})
        return truth_metrics(log, sampled, wall_time_s)

    def close(self) -> None:
        """Close every link."""
        for vehicle in self.vehicles:
            vehicle.link.close()

    def _tick(self, steps: int | None = None) -> None:
        """Read the links, advance ``steps`` steps (default a tick's), send what is due."""
        steps = self._steps_per_tick if steps is None else steps
        now = self.time_s
        for i, vehicle in enumerate(self.vehicles):
            self._receive(i, vehicle, now)
            commander = vehicle.commander
            before = commander.flight
            if self.vision_timeout_s is not None:
                fresh = now - vehicle.vision_s <= self.vision_timeout_s
                commander.position_estimate(now, fresh)
            commander.tick(now, self.landed(i))
            self._apply_flight(i, before, commander.flight)
            if commander.flight == Flight.LAND:  # the reference descends over this tick
                ref = self.setpoints.ref
                ref.pos[i, 2] -= LAND_SPEED_M_S * steps * self.sim.dt
                ref.vel[i] = (0.0, 0.0, -LAND_SPEED_M_S)
        st = self.sim.live_state
        self._last_vel[:] = st.uav_vel
        self._last_time = now
        sensing, piloting, simulating = self._signals
        status = fly_vehicles(
            self._sensor,
            sensing,
            self._autopilot,
            piloting,
            self.sim.model,
            (st, self.sim.workspace),
            simulating,
            steps,
        )
        self.sim.check_status(status)
        write_bound_row(self._log_row)
        if self._log.count[0] == LOG_CHUNK_ROWS:
            self._logs.append(RunLog.from_arrays(self._log))
            self._new_log_chunk()
        now = self.time_s
        for i, vehicle in enumerate(self.vehicles):
            self._telemetry(i, vehicle, now)
            self._flush(vehicle, now)

    def _apply_flight(self, i: int, before: Flight, after: Flight) -> None:
        """The commander changed what vehicle i flies: set its body and its reference."""
        self.setpoints.flight[i] = int(after)
        if after == before:
            return
        st = self.sim.live_state
        if after == Flight.DISARMED:
            self._hold_on_stand(i)
            return
        if before == Flight.DISARMED:
            self._release(i)
        if after in (Flight.HOLD, Flight.LAND):
            ref = self.setpoints.ref
            ref.pos[i] = st.uav_pos[i]
            ref.vel[i] = ref.acc[i] = ref.jerk[i] = 0.0
            ref.yaw[i] = st.euler[i, 2]

    # -- messages in -------------------------------------------------------------------------

    def _receive(self, i: int, vehicle: _Vehicle, now: float) -> None:
        while (msg := vehicle.link.recv_msg()) is not None:
            if msg.get_type() == "BAD_DATA":
                continue
            arrival = self.quality.delivery(now, self._rng)
            if arrival is not None:
                vehicle.inbox.append((arrival, msg))
        due = [m for t, m in vehicle.inbox if t <= now]
        vehicle.inbox = [(t, m) for t, m in vehicle.inbox if t > now]
        for msg in due:
            vehicle.heard = True
            self._handle(i, vehicle, msg, now)

    def _handle(self, i: int, vehicle: _Vehicle, msg, now: float) -> None:
        kind = msg.get_type()
        commander = vehicle.commander
        addressed = (
            "SET_ATTITUDE_TARGET",
            "SET_POSITION_TARGET_LOCAL_NED",
            "COMMAND_LONG",
            "COMMAND_INT",
        )
        if kind in addressed and msg.target_system not in (0, i + 1):
            return
        if kind == "SET_ATTITUDE_TARGET":
            if not msg.type_mask & 128:  # bit 7: ignore the attitude
                w, x, y, z = frames.attitude(msg.q)
                self.setpoints.euler[i] = euler_from_quat(w, x, y, z)
            if not msg.type_mask & 64:  # bit 6: ignore the thrust
                self.setpoints.thrust[i] = float(vehicle.thrust_map.newtons(msg.thrust))
            before = commander.flight
            commander.setpoint(now, Flight.OFFBOARD_ATTITUDE)
            self._apply_flight(i, before, commander.flight)
        elif kind == "SET_POSITION_TARGET_LOCAL_NED":
            ref = self.setpoints.ref
            mask = msg.type_mask
            if not mask & 0b111:
                ref.pos[i] = frames.world_vector([msg.x, msg.y, msg.z])
            if not mask & 0b111000:
                ref.vel[i] = frames.world_vector([msg.vx, msg.vy, msg.vz])
            if not mask & 0b111000000:
                ref.acc[i] = frames.world_vector([msg.afx, msg.afy, msg.afz])
            if not mask & 1024:
                ref.yaw[i] = frames.yaw(msg.yaw)
            before = commander.flight
            commander.setpoint(now, Flight.OFFBOARD_POSITION)
            self._apply_flight(i, before, commander.flight)
        elif kind == "ODOMETRY" and msg.frame_id == self._mav.MAV_FRAME_LOCAL_FRD:
            if msg.estimator_type in self._vision_estimators:
                self._vision(i, vehicle, now, [msg.x, msg.y, msg.z])
        elif kind == "VISION_POSITION_ESTIMATE":
            self._vision(i, vehicle, now, [msg.x, msg.y, msg.z])
        elif kind in ("COMMAND_LONG", "COMMAND_INT"):  # COMMAND_INT's x, y, z are unused here
            result = self._command(i, vehicle, msg, now)
            self._send(vehicle, now, vehicle.link.mav.command_ack_encode(msg.command, result))

    @property
    def _vision_estimators(self) -> tuple[int, int]:
        return self._mav.MAV_ESTIMATOR_TYPE_VISION, self._mav.MAV_ESTIMATOR_TYPE_MOCAP

    def _vision(self, i: int, vehicle: _Vehicle, now: float, ned) -> None:
        """An external-vision fix of vehicle i at ``ned`` (m, the vehicle's local NED)."""
        if not np.all(np.isfinite(ned)):
            return
        vehicle.vision_s = now
        true = self.sim.live_state.uav_pos[i]
        vehicle.vision_error_m = float(np.linalg.norm(frames.world_vector(ned) - true))

    def _command(self, i: int, vehicle: _Vehicle, msg, now: float) -> int:
        """A COMMAND_LONG's or COMMAND_INT's result (a parameter not given is NaN, read as
        0)."""
        mav = self._mav
        p1, p2, p3 = (_number(x) for x in (msg.param1, msg.param2, msg.param3))
        commander = vehicle.commander
        before = commander.flight
        if msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            force = round(p2) == FORCE_DISARM
            ok = commander.arm(now, p1 > 0.5, force=force, landed=self.landed(i))
        elif msg.command == mav.MAV_CMD_DO_SET_MODE:
            ok = commander.set_mode(now, round(p2), round(p3))
        elif msg.command == mav.MAV_CMD_NAV_LAND:
            ok = commander.set_mode(now, MainMode.AUTO, AutoMode.LAND)
        elif msg.command == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(vehicle, round(p1), p2)
        elif msg.command == mav.MAV_CMD_REQUEST_MESSAGE:
            if round(p1) != mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
                return MAV_RESULT_UNSUPPORTED
            self._send(vehicle, now, self._autopilot_version(vehicle))
            return MAV_RESULT_ACCEPTED
        else:
            return MAV_RESULT_UNSUPPORTED
        self._apply_flight(i, before, commander.flight)
        return MAV_RESULT_ACCEPTED if ok else MAV_RESULT_DENIED

    def _set_interval(self, vehicle: _Vehicle, message_id: int, interval_us: float) -> int:
        names = {getattr(self._mav, f"MAVLINK_MSG_ID_{k}"): k for k in DEFAULT_RATES_HZ}
        if message_id not in names:
            return MAV_RESULT_UNSUPPORTED
        name = names[message_id]
        if interval_us == 0:  # the default rate
            vehicle.intervals_s[name] = 1.0 / DEFAULT_RATES_HZ[name]
        else:
            vehicle.intervals_s[name] = math.inf if interval_us < 0 else interval_us * 1e-6
        return MAV_RESULT_ACCEPTED

    # -- messages out ------------------------------------------------------------------------

    def _send(self, vehicle: _Vehicle, now: float, msg) -> None:
        if not vehicle.heard:  # nobody to answer yet
            return
        mav = vehicle.link.mav
        data = msg.pack(mav)
        mav.seq = (mav.seq + 1) % 256
        arrival = self.quality.delivery(now, self._rng)
        if arrival is not None:
            vehicle.outbox.append((arrival, data))

    def _flush(self, vehicle: _Vehicle, now: float) -> None:
        due = [d for t, d in vehicle.outbox if t <= now]
        vehicle.outbox = [(t, d) for t, d in vehicle.outbox if t > now]
        for data in due:
            vehicle.link.write(data)

    def _due(self, vehicle: _Vehicle, name: str, now: float) -> bool:
        last = vehicle.last_sent_s.get(name, -math.inf)
        if now - last + 1e-9 < vehicle.intervals_s[name]:
            return False
        vehicle.last_sent_s[name] = now
        return True

    def _telemetry(self, i: int, vehicle: _Vehicle, now: float) -> None:
        mav, m = vehicle.link.mav, self._mav
        commander = vehicle.commander
        st = self.sim.live_state
        boot_ms = int(now * 1e3)
        if self._due(vehicle, "HEARTBEAT", now):
            base = m.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            if commander.armed:
                base |= m.MAV_MODE_FLAG_SAFETY_ARMED
            status = m.MAV_STATE_ACTIVE if commander.armed else m.MAV_STATE_STANDBY
            msg = mav.heartbeat_encode(
                m.MAV_TYPE_QUADROTOR, m.MAV_AUTOPILOT_PX4, base, commander.custom_mode, status
            )
            self._send(vehicle, now, msg)
        if self._due(vehicle, "SYS_STATUS", now):
            sensors = 0b1111  # gyro, accelerometer, magnetometer, barometer: present and healthy
            msg = mav.sys_status_encode(sensors, sensors, sensors, 0, 0, -1, -1, 0, 0, 0, 0, 0, 0)
            self._send(vehicle, now, msg)
        if self._due(vehicle, "EXTENDED_SYS_STATE", now):
            landed = m.MAV_LANDED_STATE_ON_GROUND if self.landed(i) else m.MAV_LANDED_STATE_IN_AIR
            self._send(vehicle, now, mav.extended_sys_state_encode(0, landed))
        rates = frames.body_vector(st.body_rate[i])
        q = frames.attitude(quat_from_euler(*st.euler[i]))
        if self._due(vehicle, "ATTITUDE_QUATERNION", now):
            self._send(vehicle, now, mav.attitude_quaternion_encode(boot_ms, *q, *rates))
        if self._due(vehicle, "ATTITUDE", now):
            roll, pitch, yaw = euler_from_quat(*q)
            self._send(vehicle, now, mav.attitude_encode(boot_ms, roll, pitch, yaw, *rates))
        located = commander.position_valid  # no estimate: no position to send
        if located and self._due(vehicle, "LOCAL_POSITION_NED", now):
            p = frames.world_vector(st.uav_pos[i])
            v = frames.world_vector(st.uav_vel[i])
            self._send(vehicle, now, mav.local_position_ned_encode(boot_ms, *p, *v))
        if located and self._due(vehicle, "ODOMETRY", now):  # pose in NED, velocity in FRD
            p = frames.world_vector(st.uav_pos[i])
            v = frames.body_vector(st.rotation[i].T @ st.uav_vel[i])
            msg = mav.odometry_encode(
                int(now * 1e6),
                m.MAV_FRAME_LOCAL_NED,
                m.MAV_FRAME_BODY_FRD,
                *p,
                q,
                *v,
                *rates,
                [math.nan] * 21,
                [math.nan] * 21,
            )
            self._send(vehicle, now, msg)
        if self._due(vehicle, "HIGHRES_IMU", now):
            dt = now - self._last_time
            specific = (st.uav_vel[i] - self._last_vel[i]) / dt + np.array([0.0, 0.0, GRAVITY_M_S2])
            accel = frames.body_vector(st.rotation[i].T @ specific)
            msg = mav.highres_imu_encode(
                int(now * 1e6), *accel, *rates, 0.0, 0.0, 0.0, 1013.25, 0.0, 0.0, 20.0, 0x3F
            )
            self._send(vehicle, now, msg)
        if self._due(vehicle, "ATTITUDE_TARGET", now):
            self._send(vehicle, now, self._attitude_target(i, vehicle, boot_ms))

    def _attitude_target(self, i: int, vehicle: _Vehicle, boot_ms: int):
        """What vehicle i's own loops ask for (as PX4 streams it): the attitude setpoint
        (NED, FRD) and the thrust, normalised by its full thrust."""
        cs = self._autopilot.state
        q = frames.attitude(quat_from_euler(*cs.euler_d[i]))
        thrust = float(vehicle.thrust_map.normalised(cs.thrust_cmd[i]))
        ignore_rates = 0b111
        return vehicle.link.mav.attitude_target_encode(
            boot_ms, ignore_rates, q, 0.0, 0.0, 0.0, thrust
        )

    def _autopilot_version(self, vehicle: _Vehicle):
        m = self._mav
        capabilities = (
            m.MAV_PROTOCOL_CAPABILITY_MAVLINK2
            | m.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
            | m.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
            | m.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        )
        return vehicle.link.mav.autopilot_version_encode(
            capabilities, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0
        )
