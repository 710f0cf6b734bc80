"""The team flown against MAVLink vehicles: ``tetherlift fly``.

The team side of the simulated loop (the tension observer and the flight laws of the
scenario's controller, the scenario's planner, both built as in a simulated run) runs at the
setpoint rate on the vehicles' own telemetry (:class:`~tetherlift.mavlink.team_link.
TeamLink`): each step it reads every vehicle's newest state, writes the reference (the
scenario's take-off into its polygon from where the vehicles stand and its hold, or the
start held for the scenario's ``hold``; then the planner's) and sends each vehicle its setpoint,
one of two kinds:

* ``attitude`` (the paper's own position laws): the controller runs on the telemetry and
  each vehicle gets SET_ATTITUDE_TARGET, the controller's desired attitude and its thrust,
  normalised by the vehicle's full thrust (its airframe's thrust-to-weight);
* ``position`` (for autopilots that keep their own position loop): each vehicle gets
  SET_POSITION_TARGET_LOCAL_NED, the reference's position, velocity and acceleration as
  feed-forward (its horizontal part limited to the tilt limit's ``g tan(tilt)``); the
  tension estimates the planner needs come from the observer on the thrust each vehicle
  reports (:mod:`tetherlift.mavlink.reported_observer`), as no controller of the team's
  flies it.

Given a motion-capture system (:mod:`tetherlift.mavlink.mocap`), the bridge forwards each
vehicle's rigid body to it as external vision every tick a new pose has come (ODOMETRY, as
PX4 labs do with EKF2 fusing it); a body never seen is named before anything is armed, and
one not seen for ``link_timeout_s`` in flight makes the team hold, then land.

One :meth:`Bridge.tick` per setpoint period drives it through its phases: connect (every
vehicle heard, healthy, its position and attitude flowing, its estimates settled: still and
level), pre-flight checks (the geofence around where the team goes: see :class:`Safety`), stream
setpoints, offboard and arm (refused: every vehicle holds, then lands), fly, hold, land,
and finish once every vehicle reports itself landing. A mode or arming command that a
vehicle's heartbeat does not confirm is sent again every ``COMMAND_RETRY_S``, as a lossy
link needs.
Safety is the bridge's own, not only the vehicles': a vehicle not heard for
``link_timeout_s``, a vehicle outside the geofence or faster than ``max_speed_m_s``, Ctrl+C
or SIGTERM (:meth:`Bridge.stop`) make every vehicle hold, then land; the desired tilt is
clipped to ``max_tilt_rad``. :meth:`Bridge.run` paces the ticks to the wall clock; a test
alternates ticks with a lock-stepped simulated fleet. Every step of the flight is kept in
:attr:`Bridge.log` (:class:`~tetherlift.mavlink.flight_log.FlightLog`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from tetherlift.contracts import (
    make_observation_arrays,
)
from tetherlift.control.gains import ControlGains
from tetherlift.cylinders import CylinderTracks
from tetherlift.errors import ConfigError
from tetherlift.loop.status import status_message
from tetherlift.loop.team import BEFORE_FLIGHT, TeamStack
from tetherlift.mavlink.flight_log import FlightLog
from tetherlift.mavlink.frames import ThrustMap
from tetherlift.mavlink.px4 import AutoMode, MainMode
from tetherlift.mavlink.reported_observer import ReportedForceObserver
from tetherlift.mavlink.team_link import TeamLink
from tetherlift.mavlink.wire import run_paced
from tetherlift.rotations import euler_from_quat
from tetherlift.scenarios.kinds import build_or_config_error
from tetherlift.scenarios.phases import plan_start_s, takeoff_reference
from tetherlift.vehicles import GRAVITY_M_S2

STREAM_BEFORE_S = 1.2  # s of setpoints before offboard is asked for (PX4 1.14+ wants 1 s)
ARM_TIMEOUT_S = 3.0  # s for every vehicle to be armed in offboard
CONNECT_TIMEOUT_S = 10.0
COMMAND_RETRY_S = 0.25  # s between two sends of a mode or arming command not yet confirmed
LAND_CONFIRM_S = 3.0  # s for every vehicle to report itself landing, or disarmed
SETTLED_SPEED_M_S = 0.2  # a vehicle reporting itself faster than this is not at rest
SETTLED_TILT_RAD = 0.2  # nor one tilted more than this
OFFBOARD, AUTO = int(MainMode.OFFBOARD), int(MainMode.AUTO)
SETPOINT_KINDS = ("attitude", "position")


class Phase(Enum):
    CONNECTING = "connecting"
    STREAMING = "streaming"
    ARMING = "arming"
    FLYING = "flying"
    HOLDING = "holding"
    LANDING = "landing"
    DONE = "done"


@dataclass(frozen=True)
class Safety:
    """The bridge's own limits (m, m/s, rad, s)."""

    # beyond the box of the starts, the goal and the waypoints, widened by the start
    # formation's reach (its farthest UAV from the centroid) and the widest cylinder's radius
    geofence_margin_m: float = 5.0
    max_speed_m_s: float = 5.0
    max_tilt_rad: float = 0.6
    link_timeout_s: float = 0.5
    hold_s: float = 3.0  # a hold before the landing


@dataclass
class FlightRecord:
    """What a flight leaves: events (s since the bridge started, what happened), control
    periods, tracking errors, and when the flight began (s since the bridge started)."""

    events: list[tuple[float, str]] = field(default_factory=list)
    periods_s: list[float] = field(default_factory=list)
    errors_m: list[float] = field(default_factory=list)
    flying_s: float = 0.0
    armed_at_s: float | None = None


class Bridge:
    """A scenario's team flown against MAVLink vehicles (see the module docstring).

    Parameters
    ----------
    scenario : the validated scenario (its airframes, planner, controller, obstacles,
        target, hold; its payload and cables are not read).
    link : the :class:`TeamLink` to its vehicles.
    rate_hz : setpoints per second (50-1000); the team's control step is its inverse.
    safety : :class:`Safety`.
    duration_s : how long the team flies once armed (default: the scenario's duration).
    setpoints : ``attitude`` or ``position`` (see the module docstring).
    mocap : a motion-capture system (``latest(name)``), or None.
    mocap_bodies : each vehicle's rigid body in it (default ``uav1``, ``uav2``, ...).
    hover_thrust : each vehicle's normalised hover thrust without the payload (PX4's
        ``MPC_THR_HOVER``; one for all, or one per vehicle): its thrust map is calibrated
        from it; default: full thrust is the airframe's thrust-to-weight times its weight.
    """

    def __init__(
        self,
        scenario,
        link: TeamLink,
        rate_hz: float = 100.0,
        safety: Safety | None = None,
        duration_s: float | None = None,
        setpoints: str = "attitude",
        mocap=None,
        mocap_bodies: list[str] | None = None,
        hover_thrust: float | list[float] | None = None,
    ) -> None:
        if not 50.0 <= rate_hz <= 1000.0:
            raise ConfigError(f"--rate: must be in [50, 1000] Hz, got {rate_hz}")
        if setpoints not in SETPOINT_KINDS:
            raise ConfigError(f"--setpoints: one of {', '.join(SETPOINT_KINDS)}, got {setpoints}")
        self.position_setpoints = setpoints == "position"
        n = len(scenario.uavs)
        bodies = [f"uav{i + 1}" for i in range(n)] if mocap_bodies is None else mocap_bodies
        if len(bodies) != n:
            raise ConfigError(f"--mocap-bodies: one per vehicle ({n}), got {len(bodies)}")
        self.mocap, self.mocap_bodies = mocap, list(bodies)
        self.forwarded = [0] * n  # motion-capture poses forwarded, per vehicle
        self._forwarded_s = [None] * n
        self.scenario = scenario
        self.link = link
        self.dt = 1.0 / rate_hz
        self.safety = Safety() if safety is None else safety
        self.duration_s = float(scenario.duration if duration_s is None else duration_s)
        self.team = scenario.team()
        self.thrust_maps = self._thrust_maps(hover_thrust)
        n, m = self.team.n, len(scenario.obstacles)
        self.obs = make_observation_arrays(n, m)
        self.obs.target[:] = scenario.goal
        self._tracks = CylinderTracks.from_specs(scenario.obstacles)
        self.obs.obstacle_radius[:] = [o.radius for o in scenario.obstacles]
        self.record = FlightRecord()
        self.log = FlightLog()
        self.phase = Phase.CONNECTING
        self._clock0 = self._phase_since = link.clock()
        self._last_tick: float | None = None
        self.stack: TeamStack | None = None  # built once every vehicle is heard
        self._observer = None
        self._fly_start: float | None = None
        self._fence: tuple[np.ndarray, np.ndarray] | None = None
        self._last_command_s = -math.inf

    def _thrust_maps(self, hover_thrust) -> list[ThrustMap]:
        """Each vehicle's thrust map: from its hover thrust, or from its airframe."""
        if hover_thrust is None:
            return [ThrustMap(float(t)) for t in self.team.thrust_max]
        hover = np.atleast_1d(np.asarray(hover_thrust, dtype=float))
        if hover.size not in (1, self.team.n):
            raise ConfigError(
                f"--hover-thrust: one value, or one per vehicle ({self.team.n}), got {hover.size}"
            )
        hover = np.broadcast_to(hover, (self.team.n,))
        weights = self.team.mass * GRAVITY_M_S2
        return [ThrustMap.from_hover(w, h) for w, h in zip(weights, hover, strict=True)]

    # -- phases ------------------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.phase == Phase.DONE

    def _enter(self, phase: Phase, why: str = "") -> None:
        self.phase = phase
        self._phase_since = self.link.clock()
        self._event(phase.value + (f": {why}" if why else ""))

    def _event(self, text: str) -> None:
        self.record.events.append((self.link.clock() - self._clock0, text))

    def stop(self, why: str = "stopped") -> None:
        """Every vehicle holds, then lands (Ctrl+C, SIGTERM, a safety limit)."""
        if self.phase in (Phase.HOLDING, Phase.LANDING, Phase.DONE):
            return
        self._enter(Phase.HOLDING, why)
        self._insist(self.link.clock(), force=True)

    def _unconfirmed(self) -> list[int]:
        """The vehicles (from 0) whose heartbeat does not yet show what this phase asked:
        armed in offboard (arming), holding or landing (holding), landing or disarmed
        (landing)."""
        loiter, land = (AUTO, int(AutoMode.LOITER)), (AUTO, int(AutoMode.LAND))
        wanted = {
            Phase.ARMING: lambda v: v.armed and v.mode[0] == OFFBOARD,
            Phase.HOLDING: lambda v: not v.armed or v.mode in (loiter, land),
            Phase.LANDING: lambda v: not v.armed or v.mode == land,
        }[self.phase]
        return [i for i, v in enumerate(self.link.vehicles) if not wanted(v)]

    def _insist(self, now: float, force: bool = False) -> None:
        """Send this phase's command again to every vehicle that has not confirmed it, every
        COMMAND_RETRY_S (a command or its answer can be lost on the way)."""
        if not force and now - self._last_command_s < COMMAND_RETRY_S:
            return
        self._last_command_s = now
        for i in self._unconfirmed():
            if self.phase == Phase.ARMING:
                if self.link.vehicles[i].mode[0] != OFFBOARD:
                    self.link.set_mode(i, MainMode.OFFBOARD)
                if not self.link.vehicles[i].armed:
                    self.link.arm(i)
            elif self.phase == Phase.HOLDING:
                self.link.hold(i)
            else:
                self.link.land(i)

    def tick(self) -> None:
        """One setpoint period of the bridge."""
        link = self.link
        now = link.clock()
        if self._last_tick is not None and self.phase == Phase.FLYING:
            self.record.periods_s.append(now - self._last_tick)
        self._last_tick = now
        link.poll()
        self._forward_mocap()
        since = now - self._phase_since
        if self.phase == Phase.CONNECTING:
            link.hello()
            if not self._missing() and not self._moving() and not self._unseen(now):
                self._preflight()
            elif since > CONNECT_TIMEOUT_S and self._unseen(now):
                bodies = [self.mocap_bodies[i - 1] for i in self._unseen(now)]
                raise ConfigError(f"fly: motion capture never saw the rigid bodies {bodies}")
            elif since > CONNECT_TIMEOUT_S and self._missing():
                raise ConfigError(f"fly: vehicles {self._missing()} did not answer")
            elif since > CONNECT_TIMEOUT_S:
                raise ConfigError(
                    f"fly: vehicles {self._moving()} never settled at rest before arming "
                    f"(faster than {SETTLED_SPEED_M_S} m/s or tilted over {SETTLED_TILT_RAD} rad)"
                )
        elif self.phase == Phase.STREAMING:
            self._fly_step(now, flying=False)
            if since >= STREAM_BEFORE_S:
                self._enter(Phase.ARMING)
                self._insist(now, force=True)
        elif self.phase == Phase.ARMING:
            self._fly_step(now, flying=False)
            refused = self._unconfirmed()
            if not refused:
                self._fly_start = now
                self.record.armed_at_s = now - self._clock0
                self._enter(Phase.FLYING)
            elif since > ARM_TIMEOUT_S:
                self.stop(f"vehicles {[i + 1 for i in refused]} not armed in offboard")
            else:
                self._insist(now)
        elif self.phase == Phase.FLYING:
            self._fly_step(now, flying=True)
            self.record.flying_s = now - self._fly_start
            self._watch(now)
        elif self.phase == Phase.HOLDING and since >= self.safety.hold_s:
            self._enter(Phase.LANDING)
            self._insist(now, force=True)
        elif self.phase == Phase.HOLDING:
            self._insist(now)
        elif self.phase == Phase.LANDING:
            unconfirmed = self._unconfirmed()
            if not unconfirmed:
                self._enter(Phase.DONE, "every vehicle landing")
            elif since > LAND_CONFIRM_S:
                never = [i + 1 for i in unconfirmed]
                self._enter(Phase.DONE, f"vehicles {never} never confirmed the landing")
            else:
                self._insist(now)

    def _forward_mocap(self) -> None:
        """Every new motion-capture pose to its vehicle, as external vision."""
        if self.mocap is None:
            return
        for i, name in enumerate(self.mocap_bodies):
            pose = self.mocap.latest(name)
            if pose is not None and pose.time_s != self._forwarded_s[i]:
                self.link.vision(i, pose.time_s, pose.pos, pose.quat)
                self._forwarded_s[i] = pose.time_s
                self.forwarded[i] += 1

    def _unseen(self, now: float, within_s: float = math.inf) -> list[int]:
        """The vehicles (from 1) whose rigid body motion capture has not seen within
        ``within_s`` (never, by default); none without motion capture."""
        if self.mocap is None:
            return []
        seen = self._forwarded_s
        return [i + 1 for i, t in enumerate(seen) if t is None or now - t > within_s]

    def _moving(self) -> list[int]:
        """The vehicles whose estimates have not settled at rest (to be armed, every one must
        report itself still and level)."""
        moving = []
        for i, v in enumerate(self.link.vehicles):
            _, x, y, _ = v.quat
            tilt = 2.0 * np.arcsin(min(1.0, float(np.hypot(x, y))))  # from the body's z up
            if np.linalg.norm(v.vel) > SETTLED_SPEED_M_S or tilt > SETTLED_TILT_RAD:
                moving.append(i + 1)
        return moving

    def _missing(self) -> list[int]:
        return [
            i + 1
            for i, v in enumerate(self.link.vehicles)
            if not (v.has_position and v.has_attitude and v.healthy)
            or (self.position_setpoints and not v.has_target)  # its thrust is needed
        ]

    def _preflight(self) -> None:
        """Checks before any vehicle is armed; builds the team's stack (the controller, the
        planner and its scripted phase, the air separation, the loss monitor: the same
        :class:`~tetherlift.loop.team.TeamStack` a simulated run flies) from where the
        vehicles are."""
        self.link.observe(self.obs, 0.0)
        start = self.obs.uav_pos.copy()
        goal = np.array(self.scenario.goal)
        corners = np.vstack([start, goal, *map(np.asarray, self.scenario.waypoints)])
        # the team flies in formation round its centroid and round the cylinders: the box of
        # where it goes, widened by the formation's reach and the widest cylinder's radius
        xy = start[:, :2] - start[:, :2].mean(axis=0)
        reach_m = float(np.max(np.linalg.norm(xy, axis=1)))
        widest_m = max((o.radius for o in self.scenario.obstacles), default=0.0)
        margin = reach_m + widest_m + self.safety.geofence_margin_m
        self._fence = (corners.min(axis=0) - margin, corners.max(axis=0) + margin)
        scenario = self.scenario
        self.stack = TeamStack(
            self.team,
            self.dt,
            start,
            len(scenario.obstacles),
            controller=lambda context: build_or_config_error(
                scenario.controller, context, "controller"
            ),
            planner=lambda context: build_or_config_error(scenario.planner, context, "planner"),
            reference=takeoff_reference(scenario, start),
            plan_start_s=plan_start_s(scenario),
            target=scenario.goal,
            waypoints=scenario.waypoints,
            air_separation=scenario.estimation.build(),
            floor_height_m=None if scenario.ground is None else scenario.ground.height,
        )
        signals = self.stack.signals
        for name in signals.obs._fields:  # what the vehicles said so far, into the stack's
            getattr(signals.obs, name)[...] = getattr(self.obs, name)
        self.obs = signals.obs
        signals.ref.yaw[:] = self.obs.euler[:, 2]  # each vehicle keeps its heading
        self._end_step = round(self.duration_s / self.dt) + 1
        if self.position_setpoints:
            gains = self._observer_gains().for_team(start)
            self._observer = ReportedForceObserver(self.team, self.dt, gains, self.obs)
            self._observer.warm_up()
        # first called in flight: compiled (or loaded) now, not then
        self.stack.step(BEFORE_FLIGHT, self._end_step, fly_controller=not self.position_setpoints)
        self.link.request_pose_rate(1.0 / self.dt, thrust=self.position_setpoints)
        self._event("connected: every vehicle heard, healthy, its pose flowing")
        self._enter(Phase.STREAMING)

    def _observer_gains(self) -> ControlGains:
        """The tension observer's gains of the scenario's controller, if it has them (the
        paper's stack, the geometric controller), else the paper's."""
        spec = self.scenario.controller
        names = ("observer_l1_per_s", "observer_l2_per_s2")
        if all(hasattr(spec, name) for name in names):
            return ControlGains(**{name: tuple(getattr(spec, name)) for name in names})
        return ControlGains()

    def _fly_step(self, now: float, flying: bool) -> None:
        """Observe, run the team's stack one step, send every vehicle its setpoint."""
        t = 0.0 if self._fly_start is None else now - self._fly_start
        self.link.observe(self.obs, t)
        self._tracks.centers(t, self.obs.obstacle_center)  # where they are told to be, on
        self._tracks.velocities(t, self.obs.obstacle_velocity)  # the flight's clock
        signals = self.stack.signals
        if self.position_setpoints and flying:  # the estimates of the vehicles' own thrust
            estimate = self._observer.step(self._reported_thrust())
            signals.est.tension[...] = estimate.tension
            signals.est.tension_rate[...] = estimate.tension_rate
        step = min(round(t / self.dt), self._end_step) if flying else BEFORE_FLIGHT
        called = len(self.stack.events)
        status = self.stack.step(step, self._end_step, fly_controller=not self.position_setpoints)
        for _, text in self.stack.events[called:]:
            self._event(f"{text}; the team flies on without it")
        if status != 0:
            self.stop(status_message(status, t))
            return
        sent = self._send_position() if self.position_setpoints else self._send_attitude()
        thrust, euler_d, normalised = sent
        self.obs.thrust_cmd[:] = thrust  # the team's own commands, as the monitor reads them
        if flying:
            error = np.linalg.norm(self.obs.uav_pos - signals.ref.pos, axis=1)
            self.record.errors_m.append(float(np.sqrt(np.mean(error * error))))
            tension = signals.cable.tension  # the cables' share, as a simulated run logs it
            self.log.append(t, self.obs, signals.ref, tension, thrust, euler_d, normalised)

    def _reported_thrust(self) -> np.ndarray:
        """(n,) N: the thrust each vehicle says its loops ask for (ATTITUDE_TARGET)."""
        pairs = zip(self.thrust_maps, self.link.vehicles, strict=True)
        return np.array([float(m.newtons(v.thrust_setpoint)) for m, v in pairs])

    def _send_attitude(self):
        """Each vehicle's attitude setpoint sent from the controller's step of this tick
        (its tilt clipped); (thrust N, desired attitude rad, normalised thrust)."""
        signals = self.stack.signals
        cmd, report = signals.cmd, signals.controller
        tilt = self.safety.max_tilt_rad
        thrusts = zip(self.thrust_maps, cmd.thrust, strict=True)
        normalised = [float(thrust_map.normalised(t)) for thrust_map, t in thrusts]
        for i in range(self.team.n):
            roll, pitch, yaw = report.euler_d[i]
            euler = (min(tilt, max(-tilt, roll)), min(tilt, max(-tilt, pitch)), yaw)
            self.link.attitude(i, euler, normalised[i])
        self.obs.torque_cmd[:] = cmd.torque
        return cmd.thrust, report.euler_d, normalised

    def _send_position(self):
        """Each vehicle's position setpoint sent, the acceleration feed-forward's horizontal
        part within ``g tan(max_tilt)``; (the reported thrust N, the reported attitude target
        rad, its normalised thrust)."""
        ref = self.stack.signals.ref
        horizontal_max = GRAVITY_M_S2 * np.tan(self.safety.max_tilt_rad)
        euler_d = np.zeros((self.team.n, 3))
        for i, vehicle in enumerate(self.link.vehicles):
            acc = ref.acc[i].copy()
            horizontal = float(np.hypot(acc[0], acc[1]))
            if horizontal > horizontal_max:
                acc[:2] *= horizontal_max / horizontal
            self.link.position(i, ref.pos[i], ref.vel[i], acc, float(ref.yaw[i]))
            euler_d[i] = euler_from_quat(*vehicle.attitude_target)
        normalised = [v.thrust_setpoint for v in self.link.vehicles]
        return self._reported_thrust(), euler_d, normalised

    def _watch(self, now: float) -> None:
        """The bridge's limits while flying."""
        timeout = self.safety.link_timeout_s
        silent = self.link.silent(timeout, now)
        if silent:
            self.stop(f"link lost: vehicles {silent} not heard for {timeout} s")
            return
        unseen = self._unseen(now, timeout)
        if unseen:
            self.stop(f"motion capture lost: vehicles {unseen} not seen for {timeout} s")
            return
        left = [i + 1 for i, v in enumerate(self.link.vehicles) if v.mode[0] != OFFBOARD]
        if left:
            self.stop(f"vehicles {left} left offboard (their own failsafe, or a pilot)")
            return
        low, high = self._fence
        outside = [
            i + 1
            for i in range(self.team.n)
            if np.any(self.obs.uav_pos[i] < low) or np.any(self.obs.uav_pos[i] > high)
        ]
        if outside:
            self.stop(f"geofence: vehicles {outside} outside it")
            return
        fast = [
            i + 1
            for i in range(self.team.n)
            if np.linalg.norm(self.obs.uav_vel[i]) > self.safety.max_speed_m_s
        ]
        if fast:
            self.stop(f"speed limit: vehicles {fast} faster than {self.safety.max_speed_m_s} m/s")
            return
        if self.record.flying_s >= self.duration_s:
            self.stop("the mission's time is up")

    def run(self, stop=None) -> FlightRecord:
        """Tick in real time until done (``stop()`` true: every vehicle holds, then lands)."""

        def going() -> bool:
            if stop is not None and stop():
                self.stop("interrupted")
            return not self.done

        run_paced(self.tick, self.dt, going)
        return self.record

    def metrics(self) -> dict:
        """What ``metrics.json`` says of a flight: link health and tracking, and what the team
        can tell of its flight from its own signals
        (:meth:`~tetherlift.loop.team.TeamStack.own_view`: the UAVs it called lost, whether
        its crew reached the target by its own estimates, its tension estimates)."""
        periods = np.array(self.record.periods_s) * 1e3
        errors = np.array(self.record.errors_m)
        link = self.link.vehicles

        def pct(q):
            return float(np.percentile(periods, q)) if periods.size else None

        return {
            "vehicles": self.team.n,
            "flying_s": self.record.flying_s,
            "setpoint_rate_hz": 1.0 / self.dt,
            "control_period_p50_ms": pct(50),
            "control_period_p99_ms": pct(99),
            "messages_received": [v.received for v in link],
            "messages_lost": [v.lost for v in link],
            "mocap_poses_forwarded": list(self.forwarded) if self.mocap is not None else None,
            "tracking_rms_m": float(np.sqrt(np.mean(errors * errors))) if errors.size else None,
            "events": [f"{t:.3f} s: {text}" for t, text in self.record.events],
            **self._own_view(),
        }

    def _own_view(self) -> dict:
        if self.stack is None:  # never connected: the team knows nothing of a flight
            return {"uavs_lost": []}
        scenario = self.scenario
        return self.stack.own_view(scenario.target_tolerance, scenario.settle_speed)
