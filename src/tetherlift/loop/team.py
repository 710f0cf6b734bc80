"""The team's side of the loop, built once and flown by every runner.

:class:`TeamStack` holds what a team has and does between its sensing and its vehicles: the
controller (a plug-in), the planner (a plug-in) and its scripted phase before it, the air
separation, the loss monitor, the signal buffers between them
(:class:`~tetherlift.contracts.Signals`), the crew it flies after a loss, and its responses
to the statuses the stack answers (:meth:`TeamStack.respond`: a route, a re-forming). The
closed loop (:class:`~tetherlift.loop.ClosedLoop`) puts the truth simulator and the sensors
under it; the MAVLink bridge (:class:`~tetherlift.mavlink.bridge.Bridge`) puts real or
simulated vehicles under it and runs one team step per setpoint period with
:meth:`TeamStack.step` (the same compiled code: ``run_team`` of the generated loop,
:mod:`tetherlift.loop.template`). It is built from the team's own airframes and starts, the
obstacles it is told of, the target: nothing of the payload or the cables.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from tetherlift.binding import bind
from tetherlift.contracts import (
    BoxArrays,
    EstimatorHealth,
    LoopStatus,
    ReferenceArrays,
    Signals,
    make_command_arrays,
    make_controller_report,
    make_estimate_arrays,
    make_estimator_health,
    make_observation_arrays,
    make_planner_report,
    make_sensor_readings,
)
from tetherlift.control.gains import ControlGains
from tetherlift.control.reference import hold_reference
from tetherlift.control.stack import FlightStack
from tetherlift.errors import ConfigError
from tetherlift.estimation.air_separation import AirSeparation, cable_buffers
from tetherlift.estimation.loss_monitor import STOPPED_FLYING, LossMonitor, loss_call
from tetherlift.loop.bound import TeamArguments
from tetherlift.loop.compiled import is_compiled, loop_runner
from tetherlift.loop.crew import Crew, brake_for, make_clearance, make_descent
from tetherlift.loop.stack import ANSWERED
from tetherlift.loop.status import loss_message
from tetherlift.measures import tension_spread
from tetherlift.plan.gains import PlannerGains
from tetherlift.plan.planner import FormationPlanner
from tetherlift.plan.scripted import (
    FormationTransition,
    FormationTranslation,
    HoldPlanner,
    ScriptParams,
    hold_profile,
)
from tetherlift.plugins import ControllerContext, PlannerContext, check_plugin, plugin_buffer
from tetherlift.validation import as_array
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

BEFORE_FLIGHT = -1  # the step of a team whose vehicles are not yet flying (TeamStack.step)

# a builder of a plug-in from its context, or gains: the paper's planner or flight stack
PlannerChoice = Callable[[PlannerContext], object] | PlannerGains | None
ControllerChoice = Callable[[ControllerContext], object] | ControlGains | None


def _build_planner(planner: PlannerChoice, context: PlannerContext):
    if planner is None:
        return HoldPlanner()
    if isinstance(planner, PlannerGains):  # data: the paper's planner flying them
        built = FormationPlanner.from_context(context, planner)
    else:
        built = planner(context)
    check_plugin(built, "planner")
    return built


def _build_controller(controller: ControllerChoice, context: ControllerContext):
    if isinstance(controller, ControlGains):  # data: the paper's flight stack flying them
        built = FlightStack.from_context(context, controller)
    else:
        built = controller(context)
    check_plugin(built, "controller")
    return built


def _carry_on(old, new, active: np.ndarray, fresh: tuple[str, ...] = ()) -> None:
    """Start the planner state ``new`` (built for the rows ``active`` of the UAVs ``old``
    flew) from ``old``: each field per UAV takes those rows, each field of the same shape is
    copied, a named tuple in both (a wrapped planner's inner state) is carried on the same
    way, and a field that maps neither way (scratch sized by the team, a graph) or is named
    in ``fresh`` stays as built."""
    if not (hasattr(old, "_fields") and hasattr(new, "_fields")):
        return
    k = len(active)
    for name in new._fields:
        if name in fresh:
            continue
        source, target = getattr(old, name, None), getattr(new, name)
        if hasattr(source, "_fields"):
            _carry_on(source, target, active, fresh)
            continue
        if not (isinstance(source, np.ndarray) and isinstance(target, np.ndarray)):
            continue
        if source.ndim and source.shape[0] > k and target.shape == (k, *source.shape[1:]):
            target[...] = source[active]
        elif target.shape == source.shape:
            target[...] = source


class TeamStack:
    """The team's side of the loop (see the module docstring).

    Parameters
    ----------
    team : the UAVs' own airframes.
    dt : s, the control step.
    start : (n, 3) m, where the UAVs start (their own positions).
    obstacle_count : how many cylinders the team is told of.
    controller, planner, reference, plan_start_s, target, waypoints, loss_monitor,
    air_separation, floor_height_m, compiled : as in :class:`~tetherlift.loop.ClosedLoop`.
    health : the state estimator's health buffers, when the team has one (else fresh ones,
        left as they are).

    Notes
    -----
    :attr:`events` lists the team's loss calls, :attr:`revision` counts the re-formings
    (arguments bound before one must be bound again), :attr:`notices` what the plug-ins
    adapted or warn about.
    """

    def __init__(
        self,
        team: UavTeam,
        dt: float,
        start: np.ndarray,
        obstacle_count: int,
        controller: ControllerChoice = None,
        planner: PlannerChoice = None,
        reference: FormationTranslation | FormationTransition | None = None,
        plan_start_s: float | None = None,
        target=(0.0, 0.0, 0.0),
        waypoints=(),
        loss_monitor: LossMonitor | None = None,
        air_separation: AirSeparation | None = None,
        floor_height_m: float | None = None,
        health: EstimatorHealth | None = None,
        compiled: bool | None = None,
    ) -> None:
        self.team, self.dt, self.obstacle_count = team, float(dt), int(obstacle_count)
        n, m = team.n, self.obstacle_count
        start = np.array(start, dtype=float)
        control_context = ControllerContext(team, self.dt, start.copy())
        self.controller = _build_controller(
            ControlGains() if controller is None else controller, control_context
        )
        self.loss_monitor = LossMonitor() if loss_monitor is None else loss_monitor
        self.monitor = self.loss_monitor.build(team, start, self.dt)
        air = AirSeparation() if air_separation is None else air_separation
        self.air = air.build(team, self.dt)
        self.floor_height_m = None if floor_height_m is None else float(floor_height_m)
        self.events: list[tuple[float, str]] = []  # (s, what): the team's loss calls, in order
        self.lost_called: set[int] = set()  # the UAVs (from 0) whose loss is in events
        self.revision = 0  # how often the team's arguments were rebuilt (a re-forming)
        self.setting_down = False  # the team is setting the payload down (a UAV not following)
        self.base = start
        self.script_clock = np.zeros(1, dtype=np.int64)  # the scripted phase's state
        self.reference = reference
        self._profile_rows = None
        self.delta = np.zeros_like(self.base) if reference is None else reference.delta(self.base)
        scripted_end_s = 0.0 if reference is None else reference.end_s
        handover = self.base + self._profile(round(scripted_end_s / self.dt))[-1, 0] * self.delta
        route = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        plan_context = PlannerContext(
            team,
            handover,
            self.dt,
            as_array("waypoints", route, route.shape),
            np.arange(n, dtype=np.int64),
        )
        self._planner_choice, self._plan_context = planner, plan_context
        self.planner = _build_planner(planner, plan_context)
        if planner is None:
            self.plan_start_step = np.iinfo(np.int64).max
        else:
            start_s = scripted_end_s if plan_start_s is None else plan_start_s
            if not start_s >= 0.0:
                raise ConfigError(f"plan_start_s: must be >= 0 s, got {start_s}")
            self.plan_start_step = round(start_s / self.dt)
        self.planner_gains = getattr(self.planner, "gains", None)
        est = plugin_buffer(self.controller, "estimates", lambda: make_estimate_arrays(n))
        self.signals = Signals(
            readings=make_sensor_readings(n),
            health=make_estimator_health(n) if health is None else health,
            losses=self.monitor.state.report,
            obs=make_observation_arrays(n, m),
            est=est,
            cable=cable_buffers(est, self.air.params),
            ref=hold_reference(self.base),
            cmd=plugin_buffer(self.controller, "commands", lambda: make_command_arrays(n)),
            planner=plugin_buffer(self.planner, "report", make_planner_report),
            controller=plugin_buffer(self.controller, "report", lambda: make_controller_report(n)),
        )
        self.signals.obs.target[:] = as_array("target", target, (3,))
        # the UAVs the planner flies (all of them until one is lost) and their buffers
        self.crew = Crew(
            np.arange(n, dtype=np.int64),
            make_observation_arrays(n, m),
            make_estimate_arrays(n),
            hold_reference(self.base),
            make_clearance(
                n,
                self.loss_monitor.clear_speed_m_s,
                self.dt,
                self.loss_monitor.tied_share * team.weight,
            ),
            make_descent(self.loss_monitor.set_down_speed_m_s, self.dt),
        )
        self.notices = [*self.controller.notices, *self.planner.notices]
        if compiled is None:
            compiled = is_compiled(self.planner.step) and is_compiled(self.controller.step)
        self.compiled = bool(compiled)
        self.runner = loop_runner(self.planner.step, self.controller.step, self.compiled)
        self._bound: Any = None  # step's arguments, bound for (revision, end_step)
        self._bound_for: tuple = ()

    def _profile(self, n_steps: int) -> np.ndarray:
        """The scripted profile covering steps 0..n_steps, computed once and extended only
        when a later run needs more of it."""
        if self.reference is None:
            return hold_profile()
        if self._profile_rows is None or self._profile_rows.shape[0] <= n_steps:
            self._profile_rows = self.reference.profile(self.dt, n_steps)
        return self._profile_rows

    def respond(self, status: int) -> bool:
        """Answer a status that the team's own stack answers (every runner calls this, so the
        team responds the same way in each): ``REPLAN``, the planner routes; ``UAV_LOST``, the
        team re-forms without the UAVs it lost (:meth:`_reform`; each new call is added to
        :attr:`events` by :func:`~tetherlift.loop.status.loss_message`). Returns whether the
        flight goes on after it (False for OK and for every status that ends the flight,
        which :func:`~tetherlift.loop.status.status_message` names). After a re-forming the
        team's arguments are new: :attr:`revision` counts them, and arguments bound before
        must be bound again."""
        if status == LoopStatus.REPLAN:
            self.planner.replan(self.signals.obs)
            return True
        if status != LoopStatus.UAV_LOST:
            return False
        report = self.monitor.state.report
        for i in np.flatnonzero(report.lost):
            if int(i) not in self.lost_called:
                self.lost_called.add(int(i))
                at_s = float(report.detected_at_s[i])
                self.events.append((at_s, loss_message(int(i), int(report.cause[i]), at_s)))
        self._reform()
        return True

    def _reform(self) -> None:
        """After the team called a UAV lost: send the lost ones clear (climb, then hold), and
        fly the others with a planner built for them that carries on from the last one (its
        desired states, route and filters, where the two planners' states have the same
        fields). A team left with fewer than three UAVs flies on as it was."""
        report = self.monitor.state.report
        active = np.flatnonzero(~report.lost).astype(np.int64)
        if len(active) < 3 or len(active) == len(self.crew.active):
            return
        newly = np.setdiff1d(self.crew.active, active)
        if (
            self.floor_height_m is not None
            and self.loss_monitor.set_down
            and np.isin(report.cause[newly], STOPPED_FLYING).any()
        ):
            # the target glides on with the crew, braking as gently as the payload's depth
            # asks, then comes down from the crew's height to the set-down's at its speed
            # (tetherlift.loop.crew.lower_target, every step), for a soft touchdown
            final = self.set_down_target(active)
            obs, descent = self.signals.obs, self.crew.descent
            obs.target[:] = (final[0], final[1], max(final[2], obs.uav_pos[active, 2].mean()))
            descent.height_m[0] = final[2]
            descent.glide_m_s[:] = obs.uav_vel[active, :2].mean(axis=0)
            descent.brake_m_s2[0] = brake_for(
                self.loss_monitor.set_down_speed_m_s, self.payload_depth_m(active), GRAVITY_M_S2
            )
            descent.going[0] = True
            self.setting_down = True
        self.loss_monitor.settle(self.monitor.state, self.dt)
        self.air.state.member[:] = ~report.lost
        obs, ref, clearance = self.signals.obs, self.signals.ref, self.crew.clearance
        # clear of the team: above its highest UAV, now and when it reaches the target,
        # flown to at the clearance's speed from where the UAV is (tetherlift.loop.crew)
        heights = obs.uav_pos[active, 2]
        top = max(heights.max(), obs.target[2] + heights.max() - heights.mean())
        for i in np.flatnonzero(report.lost):
            if not clearance.going[i]:
                ref.pos[i] = obs.uav_pos[i]
                ref.vel[i] = ref.acc[i] = ref.jerk[i] = 0.0
            clearance.point_m[i] = (*obs.uav_pos[i, :2], top + self.loss_monitor.clear_climb_m)
            clearance.going[i] = True
        team = self.team.subset(active)
        route = np.zeros((0, 3)) if self.setting_down else self._plan_context.waypoints
        context = PlannerContext(team, ref.pos[active].copy(), self.dt, route, active)
        old, new = self.planner, _build_planner(self._planner_choice, context)
        # a new planner counts its steps from 0: its first planning step takes no backward
        # difference across the re-forming (its cost is another's: a jerk from the jump in its
        # gradient sent the crew's attitudes the wrong way, 0.9 m off their references) and
        # starts what it starts on its first step (a decentralized planner's views); setting
        # down flies straight down: the route as built (none), not the old one
        fresh = ("steps", "route_count", "route_index") if self.setting_down else ("steps",)
        _carry_on(old.state, new.state, np.searchsorted(self.crew.active, active), fresh)
        self.planner = new
        self.signals = self.signals._replace(
            planner=plugin_buffer(new, "report", make_planner_report)
        )
        crew_ref = ReferenceArrays(*(np.array(getattr(ref, f)[active]) for f in ref._fields))
        k, m = len(active), self.obstacle_count
        self.crew = Crew(
            active,
            make_observation_arrays(k, m),
            make_estimate_arrays(k),
            crew_ref,
            clearance,
            self.crew.descent,
        )
        self.revision += 1

    def set_down_target(self, active: np.ndarray) -> np.ndarray:
        """(3,) m: where the UAVs ``active`` fly to set the payload down: above where they
        are now (their centroid's xy), low enough for the payload to rest on the floor with
        slack cables (the floor plus 0.6 of the depth below them at which the planner
        estimates the payload hangs, its ``payload_est``), and four body radii above the floor
        at least. The team reads no cable length: only its own estimate."""
        centroid = self.signals.obs.uav_pos[active].mean(axis=0)
        clearance = 4.0 * float(self.team.body_radius[active].max())
        height = self.floor_height_m + max(0.6 * self.payload_depth_m(active), clearance)
        return np.array([centroid[0], centroid[1], height])

    def payload_depth_m(self, active: np.ndarray) -> float:
        """m, how far below the UAVs ``active`` (their centroid) the planner estimates the
        payload hangs (its ``payload_est``); 0 without an estimate."""
        centroid_z = float(self.signals.obs.uav_pos[active, 2].mean())
        depth = centroid_z - float(self.signals.planner.payload_est[2])
        return depth if np.isfinite(depth) and depth > 0.0 else 0.0

    def arguments(self, step: int, end_step: int) -> TeamArguments:
        """The team's arguments for steps from ``step`` (the scripted phase's clock) up to
        ``end_step`` (the scripted profile covers them)."""
        profile = self._profile(min(end_step, self.plan_start_step))
        self.script_clock[0] = max(step, 0)
        return TeamArguments(
            script=BoxArrays(ScriptParams(self.base, self.delta, profile), self.script_clock),
            planner=BoxArrays(self.planner.params, self.planner.state),
            controller=BoxArrays(self.controller.params, self.controller.state),
            air=self.air,
            monitor=self.monitor,
            crew=self.crew,
            signals=self.signals,
            plan_start_step=self.plan_start_step,
        )

    def step(self, step: int, end_step: int, fly_controller: bool = True) -> int:
        """One team step at control step ``step`` on the signals as they are (the
        observation written by the caller): the reference, the controller (unless
        ``fly_controller`` is False), the air separation and the loss monitor, then the
        response to a status the stack answers (:meth:`respond`). Returns the status that
        ends the flight (the controller's), or 0. ``end_step``: the last step the flight
        may reach (the scripted profile is computed up to it once). ``step`` BEFORE_FLIGHT
        (vehicles not yet flying): the scripted phase's start is held and nothing is
        planned or watched."""
        compiled = self.runner.run_team_bound is not None
        if self._bound_for != (self.revision, end_step):  # built, or re-formed since
            arguments = self.arguments(step, end_step)
            self._bound = bind(arguments) if compiled else arguments
            self._bound_for = (self.revision, end_step)
        self.script_clock[0] = max(step, 0)
        run = self.runner.run_team_bound if compiled else self.runner.run_team
        status = run(self._bound, step, fly_controller)
        if status in ANSWERED:
            self.respond(status)
            return 0
        return int(status)

    def own_view(self, tolerance_m: float, settle_speed_m_s: float) -> dict:
        """How the flight went as the team itself can tell, from its own signals now (no
        truth): the UAVs it called lost (``uavs_lost``, as ``metrics.json`` lists them), its
        crew's centroid against the target (``reached_target_est``: within ``tolerance_m``
        and slower than ``settle_speed_m_s``; ``distance_to_target_est_m``), and the crew's
        estimated cable tensions (``tension_est_N``, every UAV's, N; their spread
        ``tension_spread_est``, (max - min) / mean over the crew)."""
        signals, crew = self.signals, self.crew.active
        report = signals.losses
        lost = [
            loss_call(int(i), int(report.cause[i]), float(report.detected_at_s[i]))
            for i in np.flatnonzero(report.lost)
        ]
        obs = signals.obs
        distance = float(np.linalg.norm(obs.uav_pos[crew].mean(axis=0) - obs.target))
        speed = float(np.linalg.norm(obs.uav_vel[crew].mean(axis=0)))
        gamma = np.linalg.norm(signals.cable.tension, axis=1)
        return {
            "uavs_lost": lost,
            "reached_target_est": distance <= tolerance_m and speed <= settle_speed_m_s,
            "distance_to_target_est_m": distance,
            "tension_est_N": gamma.tolist(),
            "tension_spread_est": float(tension_spread(gamma[crew])),
        }
