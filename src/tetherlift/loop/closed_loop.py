"""The fixed-rate closed loop: truth simulator, motion capture, planner, controller.

This is the only place where simulated time advances with the team in the loop. The body of a
step is in :mod:`tetherlift.loop.compiled`; :class:`ClosedLoop` builds the plug-ins (a
:class:`~tetherlift.plugins.Planner` and a :class:`~tetherlift.plugins.Controller`), the
signal buffers between them (:mod:`tetherlift.contracts`) and the log
(:mod:`tetherlift.runlog`), and runs the loop in batches.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numba.core.errors import NumbaError

from tetherlift.binding import bind
from tetherlift.contracts import (
    LoopStatus,
    ReferenceArrays,
    Signals,
    make_command_arrays,
    make_controller_report,
    make_estimate_arrays,
    make_observation_arrays,
    make_planner_report,
    make_sensor_readings,
)
from tetherlift.control.gains import ControlGains
from tetherlift.control.reference import hold_reference
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.estimation.air_separation import AirSeparation, cable_buffers
from tetherlift.estimation.loss_monitor import LossCause, LossMonitor
from tetherlift.estimation.state_estimator import StateEstimator
from tetherlift.jit import compile_notice
from tetherlift.loop.bound import LoopArguments
from tetherlift.loop.compiled import PARTS, cache_dir, is_compiled, loop_runner
from tetherlift.observation import Observation
from tetherlift.plan.scripted import (
    FormationTransition,
    FormationTranslation,
    HoldPlanner,
    ScriptParams,
    hold_profile,
)
from tetherlift.plugins import ControllerContext, PlannerContext, check_plugin, plugin_buffer
from tetherlift.runlog import LogArrays, RunLog, make_log
from tetherlift.sim.sensors import LabSensors, MotionCapture
from tetherlift.sim.simulator import Simulator
from tetherlift.validation import as_array

PlannerChoice = Callable[[PlannerContext], object] | None
ControllerChoice = Callable[[ControllerContext], object] | None

_RUN_BEFORE: set = set()  # the loop runners this process has run (compiled or loaded) once
_BATCH_RUN_BEFORE: set = set()  # the same for their batched runs


def _build_planner(planner: PlannerChoice, context: PlannerContext):
    if planner is None:
        return HoldPlanner()
    built = planner(context)
    check_plugin(built, "planner")
    return built


def _carry_on(old, new, active: np.ndarray, fresh: tuple[str, ...] = ()) -> None:
    """Start the planner state ``new`` (built for the rows ``active`` of the UAVs ``old``
    flew) from ``old``: each field per UAV takes those rows, each field of the same shape is
    copied, and a field that maps neither way (scratch sized by the team, a graph) or is
    named in ``fresh`` stays as built."""
    if not (hasattr(old, "_fields") and hasattr(new, "_fields")):
        return
    k = len(active)
    for name in new._fields:
        if name in fresh:
            continue
        source, target = getattr(old, name, None), getattr(new, name)
        if not (isinstance(source, np.ndarray) and isinstance(target, np.ndarray)):
            continue
        if source.ndim and source.shape[0] > k and target.shape == (k, *source.shape[1:]):
            target[...] = source[active]
        elif target.shape == source.shape:
            target[...] = source


class ClosedLoop:
    """A simulator flown by a planner and a controller through the team's sensors and state
    estimator.

    Parameters
    ----------
    sim : the truth simulator (its current state is the start).
    gains : the default controller's gains (the paper's flight stack, checked against (17)
        and (19)); ignored when ``controller`` is given.
    sensors : :class:`~tetherlift.sim.sensors.LabSensors` (motion capture at a rate and an
        IMU, fused by the team's state estimator) or
        :class:`~tetherlift.sim.sensors.MotionCapture` (ideal full-state measurements; the
        default: exact and immediate).
    estimator : the team's :class:`~tetherlift.estimation.StateEstimator` (default: the one
        matched to ``sensors``, :meth:`StateEstimator.for_sensors`).
    loss_monitor : when the team calls a UAV lost
        (:class:`~tetherlift.estimation.loss_monitor.LossMonitor`, default on while the
        planner flies): the others then fly on as a team of their own, a planner built for
        them carrying on from the one before, and the lost UAV climbs clear and holds.
    floor_height_m : m, the height of the floor, known to the team as the cylinders are (a
        lab's or a field's ground), or ``None``. With one, a team whose loss monitor calls a
        UAV not following its commands sets the payload down (:meth:`set_down_target`)
        instead of flying on to the target.
    air_separation : how the team tells the air's push from the cables' pull in its tension
        estimates (:class:`~tetherlift.estimation.air_separation.AirSeparation`, default on):
        the planner and the log read the cables' share, the controller its full estimate.
    reference : a scripted reference (:class:`FormationTranslation` or
        :class:`FormationTransition`), or ``None`` to hold the start positions.
    planner : a callable that builds a :class:`~tetherlift.plugins.Planner` from a
        :class:`~tetherlift.plugins.PlannerContext` (a planner spec's ``build``, a plug-in
        class, or :class:`~tetherlift.plan.gains.PlannerGains`, which build the paper's
        planner), or ``None`` for the scripted reference alone. The loop knows no planner:
        it flies what this builds.
    controller : a callable that builds a :class:`~tetherlift.plugins.Controller` from a
        :class:`~tetherlift.plugins.ControllerContext`; default ``gains`` (a
        :class:`ControlGains` builds the paper's flight stack).
    plan_start_s : when the planner takes over, s (default: when the scripted reference ends,
        or at once); it starts at rest from the reference it takes over.
    target : (3,) m, the transport target written into every observation.
    waypoints : (k, 3) m, points the planner flies through in order before the target.
    disturbance_force : (n, 3) N, a constant world-frame force on each UAV (wind), unknown to
        the team; default none.
    compiled : run the compiled loop (default: when both plug-ins' steps are compiled) or
        the same loop in Python (``False``: the plug-ins' steps as pure Python).

    Notes
    -----
    ``notices`` lists what the set-up adapted or warns about (the simulator's start, the
    plug-ins' notices); ``planner_gains`` every number the paper's planner flies with, derived
    defaults included (None for another planner).

    ``run(seconds)`` advances and returns the log of that stretch; it can be called again to
    continue (for example after :meth:`Simulator.set_payload_mass`). If the simulation
    diverges, the :class:`SimulationDiverged` it raises carries the log so far as
    ``partial_log``.
    """

    def __init__(
        self,
        sim: Simulator,
        gains: ControlGains | None = None,
        sensors: MotionCapture | LabSensors | None = None,
        reference: FormationTranslation | FormationTransition | None = None,
        planner: PlannerChoice = None,
        plan_start_s: float | None = None,
        target=(0.0, 0.0, 0.0),
        disturbance_force=None,
        waypoints=(),
        controller: ControllerChoice = None,
        compiled: bool | None = None,
        estimator: StateEstimator | None = None,
        loss_monitor: LossMonitor | None = None,
        air_separation: AirSeparation | None = None,
        floor_height_m: float | None = None,
    ) -> None:
        self.sim = sim
        control_context = ControllerContext(sim.team, sim.dt, sim.state.uav_pos.copy())
        if controller is None:  # the gains build the paper's flight stack
            controller = ControlGains() if gains is None else gains
        self.controller = controller(control_context)
        check_plugin(self.controller, "controller")
        sensors = MotionCapture() if sensors is None else sensors
        self.sensor = sensors.build(sim.n, sim.dt)
        if estimator is None:
            estimator = StateEstimator.for_sensors(sensors)
        self.estimator = estimator.build(sim.n, sim.dt)
        monitor = LossMonitor() if loss_monitor is None else loss_monitor
        self.loss_monitor = monitor
        self.monitor = monitor.build(sim.team, sim.state.uav_pos, sim.dt)
        air = AirSeparation() if air_separation is None else air_separation
        self.air = air.build(sim.team, sim.dt)
        self.floor_height_m = None if floor_height_m is None else float(floor_height_m)
        self.setting_down = False  # the team is setting the payload down (a UAV not following)
        self.base = sim.state.uav_pos.copy()
        self._script_clock = np.zeros(1, dtype=np.int64)  # the scripted phase's state
        self.reference = reference
        self._profile_rows = None
        self.delta = np.zeros_like(self.base) if reference is None else reference.delta(self.base)
        self._f_ext = as_array(
            "disturbance_force", 0.0 if disturbance_force is None else disturbance_force, (sim.n, 3)
        )
        scripted_end_s = 0.0 if reference is None else reference.end_s
        handover = self.base + self._profile(round(scripted_end_s / sim.dt))[-1, 0] * self.delta
        route = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        plan_context = PlannerContext(
            sim.team, handover, sim.dt, as_array("waypoints", route, route.shape)
        )
        self._planner_choice, self._plan_context = planner, plan_context
        self.planner = _build_planner(planner, plan_context)
        if planner is None:
            self.plan_start_step = np.iinfo(np.int64).max
        else:
            start_s = scripted_end_s if plan_start_s is None else plan_start_s
            if not start_s >= 0.0:
                raise ConfigError(f"plan_start_s: must be >= 0 s, got {start_s}")
            self.plan_start_step = round(start_s / sim.dt)
        self.planner_gains = getattr(self.planner, "gains", None)
        n, m = sim.n, len(sim.obstacles)
        est = plugin_buffer(self.controller, "estimates", lambda: make_estimate_arrays(n))
        self.signals = Signals(
            readings=make_sensor_readings(n),
            health=self.estimator[1].health,
            losses=self.monitor[1].report,
            obs=make_observation_arrays(n, m),
            est=est,
            cable=cable_buffers(est, self.air[0]),
            ref=hold_reference(self.base),
            cmd=plugin_buffer(self.controller, "commands", lambda: make_command_arrays(n)),
            planner=plugin_buffer(self.planner, "report", make_planner_report),
            controller=plugin_buffer(self.controller, "report", lambda: make_controller_report(n)),
        )
        self.signals.obs.target[:] = as_array("target", target, (3,))
        # the UAVs the planner flies (all of them until one is lost) and their buffers
        self._crew = (
            np.arange(n, dtype=np.int64),
            make_observation_arrays(n, m),
            make_estimate_arrays(n),
            hold_reference(self.base),
        )
        self.notices = [*sim.notices, *self.controller.notices, *self.planner.notices]
        if compiled is None:
            compiled = is_compiled(self.planner.step) and is_compiled(self.controller.step)
        self.compiled = bool(compiled)
        self._runner = loop_runner(self.planner.step, self.controller.step, self.compiled)

    def _profile(self, n_steps: int) -> np.ndarray:
        """The scripted profile covering steps 0..n_steps, computed once and extended only
        when a later run needs more of it."""
        if self.reference is None:
            return hold_profile()
        if self._profile_rows is None or self._profile_rows.shape[0] <= n_steps:
            self._profile_rows = self.reference.profile(self.sim.dt, n_steps)
        return self._profile_rows

    @property
    def observation(self) -> Observation:
        """What the team saw at the last step."""
        return Observation.snapshot(self.signals.obs)

    @property
    def ref(self):
        """The reference of the last step (:class:`~tetherlift.contracts.ReferenceArrays`)."""
        return self.signals.ref

    def _advance(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        """Run ``n_steps`` steps, routing whenever the planner asks; returns the status."""
        end_step = int(self.sim.live_state.step[0]) + n_steps
        while True:
            remaining = end_step - int(self.sim.live_state.step[0])
            status = self._batch(remaining, log, log_every)
            if status == LoopStatus.UAV_LOST:
                self._reform()
                continue
            if status != LoopStatus.REPLAN:
                return status
            self.planner.replan(self.signals.obs)

    def _reform(self) -> None:
        """After the team called a UAV lost: send the lost ones clear (climb, then hold), and
        fly the others with a planner built for them that carries on from the last one (its
        desired states, route and filters, where the two planners' states have the same
        fields). A team left with fewer than three UAVs flies on as it was."""
        report = self.monitor[1].report
        active = np.flatnonzero(~report.lost).astype(np.int64)
        if len(active) < 3 or len(active) == len(self._crew[0]):
            return
        newly = np.setdiff1d(self._crew[0], active)
        if (
            self.floor_height_m is not None
            and self.loss_monitor.set_down
            and np.any(report.cause[newly] == LossCause.NOT_FOLLOWING)
        ):
            self.signals.obs.target[:] = self.set_down_target(active)
            self.setting_down = True
        self.loss_monitor.settle(self.monitor[1], self.sim.dt)
        self.air[1].member[:] = ~report.lost
        obs, ref = self.signals.obs, self.signals.ref
        # clear of the team: above its highest UAV, now and when it reaches the target
        heights = obs.uav_pos[active, 2]
        top = max(heights.max(), obs.target[2] + heights.max() - heights.mean())
        for i in np.flatnonzero(report.lost):
            ref.pos[i] = (*obs.uav_pos[i, :2], top + self.loss_monitor.clear_climb_m)
            ref.vel[i] = ref.acc[i] = ref.jerk[i] = 0.0
        team = self.sim.team.subset(active)
        route = np.zeros((0, 3)) if self.setting_down else self._plan_context.waypoints
        context = PlannerContext(team, ref.pos[active].copy(), self.sim.dt, route)
        old, new = self.planner, _build_planner(self._planner_choice, context)
        # setting down flies straight down: the route as built (none), not the old one
        fresh = ("route_count", "route_index") if self.setting_down else ()
        _carry_on(old.state, new.state, np.searchsorted(self._crew[0], active), fresh)
        self.planner = new
        self.signals = self.signals._replace(
            planner=plugin_buffer(new, "report", make_planner_report)
        )
        crew_ref = ReferenceArrays(*(np.array(getattr(ref, f)[active]) for f in ref._fields))
        k, m = len(active), len(self.sim.obstacles)
        self._crew = (active, make_observation_arrays(k, m), make_estimate_arrays(k), crew_ref)

    def set_down_target(self, active: np.ndarray) -> np.ndarray:
        """(3,) m: where the UAVs ``active`` fly to set the payload down: above where they
        are now (their centroid's xy), low enough for the payload to rest on the floor with
        slack cables (the floor plus 0.6 of the depth below them at which the planner
        estimates the payload hangs, its ``payload_est``), and four body radii above the floor
        at least. The team reads no cable length: only its own estimate."""
        obs = self.signals.obs
        centroid = obs.uav_pos[active].mean(axis=0)
        depth = float(centroid[2] - self.signals.planner.payload_est[2])
        depth = depth if np.isfinite(depth) and depth > 0.0 else 0.0
        clearance = 4.0 * float(self.sim.team.body_radius[active].max())
        height = self.floor_height_m + max(0.6 * depth, clearance)
        return np.array([centroid[0], centroid[1], height])

    def _arguments(self, end_step: int, log: LogArrays) -> LoopArguments:
        """``run_steps``'s arguments for a batch ending at ``end_step`` (but the last two)."""
        sim = self.sim
        model, st = sim.arrays
        profile = self._profile(min(end_step, self.plan_start_step))
        self._script_clock[0] = st.step[0]
        script = (ScriptParams(self.base, self.delta, profile), self._script_clock)
        return LoopArguments(
            model=model,
            st=st,
            ws=sim.workspace,
            sensor=self.sensor,
            estimator=self.estimator,
            air=self.air,
            monitor=self.monitor,
            crew=self._crew,
            signals=self.signals,
            planner=(self.planner.params, self.planner.state),
            controller=(self.controller.params, self.controller.state),
            script=script,
            plan_start_step=self.plan_start_step,
            f_ext=self._f_ext,
            log=log,
        )

    def _batch(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        end_step = int(self.sim.live_state.step[0]) + n_steps
        args = self._arguments(end_step, log)
        try:
            if self._runner in _RUN_BEFORE:
                return self._runner.run_steps(*args, log_every, n_steps)
            with compile_notice("the closed loop", cache_dir() / "compile_seconds"):
                status = self._runner.run_steps(*args, log_every, n_steps)
            _RUN_BEFORE.add(self._runner)
            return status
        except NumbaError as err:
            lines = [x.strip() for x in str(err).splitlines() if x.strip()]
            reasons = [x for x in lines if not x.startswith(("Failed in", "During:", "File "))]
            first = (reasons or lines or ["no reason given"])[0]
            raise ConfigError(
                f"the loop around the planner's and the controller's steps did not compile: "
                f"{first} (a compiled step must not allocate arrays; see tetherlift.plugins)"
            ) from None

    def bound_arguments(self, log: LogArrays, horizon_steps: int):
        """The loop's arguments bound once (:func:`tetherlift.binding.bind`), for callers
        that run many short batches; the scripted reference must cover ``horizon_steps``
        steps from now (the compiled loop only)."""
        if self._runner.run_bound is None:
            raise ConfigError("bound: needs the compiled loop (compiled=True)")
        end_step = int(self.sim.live_state.step[0]) + horizon_steps
        return bind(self._arguments(end_step, log))

    @property
    def run_bound(self):
        """``run_bound(bound, log_every, n_steps) -> status``: this loop's steps on arguments
        from :meth:`bound_arguments` (None for the loop in Python)."""
        return self._runner.run_bound

    @property
    def run_batch(self):
        """``run_batch(bounds, log_every, n_steps, status)``: many loops that fly this loop's
        plug-ins, each from its :meth:`bound_arguments` (a numba typed List of one type),
        ``n_steps[k]`` (int64) steps for loop k, in parallel over numba's threads;
        ``status[k]`` (int64) is loop k's status (None for the loop in Python). Its first
        call in a process, which compiles it or loads it from the cache, is announced if
        slow (:func:`~tetherlift.jit.compile_notice`)."""
        runner = self._runner
        if runner.run_batch is None or runner in _BATCH_RUN_BEFORE:
            return runner.run_batch

        def first_run(bounds, log_every, n_steps, status):
            with compile_notice("the batched closed loop", cache_dir() / "compile_seconds_batch"):
                runner.run_batch(bounds, log_every, n_steps, status)
            _BATCH_RUN_BEFORE.add(runner)

        return first_run

    def part(self, name: str, horizon_steps: int):
        """A function ``call(n_steps) -> status`` that calls one box of the loop alone
        (``name`` one of :data:`~tetherlift.loop.compiled.PARTS`) ``n_steps`` times on the
        loop's buffers as they are, for timing it (``tetherlift bench loop --parts``); the
        boxes change their own state, the simulator's advances the truth (the compiled loop
        only)."""
        index = PARTS.index(name)
        args = self.bound_arguments(make_log(1, self.sim.n, len(self.sim.obstacles)), horizon_steps)
        run_part = self._runner.run_part_bound
        return lambda n_steps: run_part(args, index, n_steps)

    def compile(self) -> float:
        """Compile the loop (or load it from numba's disk cache) without advancing; returns
        the seconds it took. :meth:`run` does this on its first call anyway; calling it first
        keeps compilation out of a timing."""
        t0 = time.perf_counter()
        self._advance(0, make_log(1, self.sim.n, len(self.sim.obstacles)), 1)
        return time.perf_counter() - t0

    def run(self, seconds: float, log_every: int = 10) -> RunLog:
        """Advance ``seconds`` of closed-loop flight; log every ``log_every`` steps."""
        if not seconds > 0.0:
            raise ConfigError(f"duration: must be > 0 s, got {seconds}")
        if int(log_every) < 1:
            raise ConfigError(f"log_every: must be >= 1, got {log_every}")
        sim = self.sim
        n_steps = round(seconds / sim.dt)
        log = make_log(n_steps // int(log_every) + 1, sim.n, len(sim.obstacles))
        status = self._advance(n_steps, log, int(log_every))
        st = sim.live_state
        result = RunLog.from_arrays(log)
        if status == LoopStatus.CONTROL_NONFINITE:
            err = SimulationDiverged(int(st.step[0]), float(st.time[0]), "the control command")
            err.partial_log = result
            raise err
        try:
            sim.check_status(status)
        except SimulationDiverged as err:
            err.partial_log = result
            raise
        return result
