"""The fixed-rate closed loop: truth simulator, sensors, the team's stack.

This is the only place where simulated time advances with the team in the loop. The body of a
step is in :mod:`tetherlift.loop.template` (its boxes declared in :mod:`tetherlift.loop.stack`);
:class:`ClosedLoop` puts the truth simulator, the team's sensors and its state estimator
under the team's side (:class:`~tetherlift.loop.team.TeamStack`: the plug-ins, a
:class:`~tetherlift.plugins.Planner` and a :class:`~tetherlift.plugins.Controller`, the air
separation, the loss monitor and the signal buffers between them), keeps the log
(:mod:`tetherlift.runlog`), and runs the loop in batches.
"""

from __future__ import annotations

import time

import numpy as np
from numba.core.errors import NumbaError

from tetherlift.binding import bind
from tetherlift.contracts import LoopStatus
from tetherlift.control.gains import ControlGains
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.estimation.air_separation import AirSeparation
from tetherlift.estimation.loss_monitor import LossMonitor
from tetherlift.estimation.state_estimator import StateEstimator
from tetherlift.jit import compile_notice
from tetherlift.loop.bound import LoopArguments, loop_keywords
from tetherlift.loop.compiled import cache_dir
from tetherlift.loop.stack import PARTS
from tetherlift.loop.team import ControllerChoice, PlannerChoice, TeamStack
from tetherlift.observation import Observation
from tetherlift.plan.scripted import FormationTransition, FormationTranslation
from tetherlift.runlog import LogArrays, RunLog, make_log
from tetherlift.sim.sensors import LabSensors, MotionCapture
from tetherlift.sim.simulator import Simulator
from tetherlift.validation import as_array

_RUN_BEFORE: set = set()  # the loop runners this process has run (compiled or loaded) once
_BATCH_RUN_BEFORE: set = set()  # the same for their batched runs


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
        class), :class:`~tetherlift.plan.gains.PlannerGains` (the paper's planner flying
        them), or ``None`` for the scripted reference alone. The loop knows no planner: it
        flies what this builds.
    controller : a callable that builds a :class:`~tetherlift.plugins.Controller` from a
        :class:`~tetherlift.plugins.ControllerContext`, or :class:`ControlGains` (the
        paper's flight stack flying them); default ``gains``.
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
        sensors = MotionCapture() if sensors is None else sensors
        self.sensor = sensors.build(sim.n, sim.dt)
        if estimator is None:
            estimator = StateEstimator.for_sensors(sensors)
        self.estimator = estimator.build(sim.n, sim.dt)
        self._f_ext = as_array(
            "disturbance_force", 0.0 if disturbance_force is None else disturbance_force, (sim.n, 3)
        )
        self.stack = TeamStack(
            sim.team,
            sim.dt,
            sim.state.uav_pos.copy(),
            len(sim.obstacles),
            controller=gains if controller is None else controller,  # None: the paper's
            planner=planner,
            reference=reference,
            plan_start_s=plan_start_s,
            target=target,
            waypoints=waypoints,
            loss_monitor=loss_monitor,
            air_separation=air_separation,
            floor_height_m=floor_height_m,
            health=self.estimator.state.health,
            compiled=compiled,
        )
        self.notices = [*sim.notices, *self.stack.notices]
        if isinstance(sensors, MotionCapture) and (sensors.dropout_rate or sensors.outlier_rate):
            self.notices.append(
                "sensors: the ideal sensors' lost frames and outliers reach the controllers "
                "with no state estimator between them (LabSensors fuses them in one)"
            )
        self.compiled = self.stack.compiled

    # the team's side, as the runners and the analysis read it
    @property
    def planner(self):
        """The planner flying now (a new one after each re-forming)."""
        return self.stack.planner

    @property
    def controller(self):
        return self.stack.controller

    @property
    def signals(self):
        """The signal buffers between the boxes (:class:`~tetherlift.contracts.Signals`)."""
        return self.stack.signals

    @property
    def monitor(self):
        """The loss monitor's :class:`~tetherlift.contracts.BoxArrays`."""
        return self.stack.monitor

    @property
    def air(self):
        """The air separation's :class:`~tetherlift.contracts.BoxArrays`."""
        return self.stack.air

    @property
    def events(self) -> list[tuple[float, str]]:
        """(s, what): the team's loss calls, in order."""
        return self.stack.events

    @property
    def revision(self) -> int:
        """How often the loop's arguments were rebuilt (a re-forming): arguments bound
        before (:meth:`bound_arguments`) must be bound again after it changed."""
        return self.stack.revision

    @property
    def crew(self) -> np.ndarray:
        """(k,) int64: the UAVs (counted from 0) still in the team, whom the planner flies."""
        return self.stack.crew.active

    @property
    def base(self) -> np.ndarray:
        """(n, 3) m, where the UAVs started."""
        return self.stack.base

    @property
    def plan_start_step(self) -> int:
        """The control step the planner takes over at."""
        return self.stack.plan_start_step

    @property
    def planner_gains(self):
        """Every number the paper's planner flies with (None for another planner)."""
        return self.stack.planner_gains

    @property
    def floor_height_m(self) -> float | None:
        return self.stack.floor_height_m

    def respond(self, status: int) -> bool:
        """The team's response to ``status`` (:meth:`TeamStack.respond
        <tetherlift.loop.team.TeamStack.respond>`): whether the flight goes on."""
        return self.stack.respond(status)

    @property
    def observation(self) -> Observation:
        """What the team saw at the last step."""
        return Observation.snapshot(self.signals.obs)

    @property
    def ref(self):
        """The reference of the last step (:class:`~tetherlift.contracts.ReferenceArrays`)."""
        return self.signals.ref

    def _advance(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        """Run ``n_steps`` steps, answering every status the stack answers itself
        (:meth:`respond`); returns the status the run ended on."""
        end_step = int(self.sim.live_state.step[0]) + n_steps
        while True:
            remaining = end_step - int(self.sim.live_state.step[0])
            status = self._batch(remaining, log, log_every)
            if not self.respond(status):
                return status

    def _arguments(self, end_step: int, log: LogArrays) -> LoopArguments:
        """``run_steps``'s arguments for a batch ending at ``end_step`` (but the last two)."""
        sim = self.sim
        model, st = sim.arrays
        return LoopArguments(
            model=model,
            st=st,
            ws=sim.workspace,
            sensor=self.sensor,
            estimator=self.estimator,
            team=self.stack.arguments(int(st.step[0]), end_step),
            f_ext=self._f_ext,
            log=log,
        )

    def _batch(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        end_step = int(self.sim.live_state.step[0]) + n_steps
        args = loop_keywords(self._arguments(end_step, log))
        try:
            if self.stack.runner in _RUN_BEFORE:
                return self.stack.runner.run_steps(**args, log_every=log_every, n_steps=n_steps)
            with compile_notice("the closed loop", cache_dir() / "compile_seconds"):
                status = self.stack.runner.run_steps(**args, log_every=log_every, n_steps=n_steps)
            _RUN_BEFORE.add(self.stack.runner)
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
        if self.stack.runner.run_bound is None:
            raise ConfigError("bound: needs the compiled loop (compiled=True)")
        end_step = int(self.sim.live_state.step[0]) + horizon_steps
        return bind(self._arguments(end_step, log))

    @property
    def run_bound(self):
        """``run_bound(bound, log_every, n_steps) -> status``: this loop's steps on arguments
        from :meth:`bound_arguments` (None for the loop in Python)."""
        return self.stack.runner.run_bound

    @property
    def run_batch(self):
        """``run_batch(bounds, log_every, n_steps, status)``: many loops that fly this loop's
        plug-ins, each from its :meth:`bound_arguments` (a numba typed List of one type),
        ``n_steps[k]`` (int64) steps for loop k, in parallel over numba's threads;
        ``status[k]`` (int64) is loop k's status (None for the loop in Python). Its first
        call in a process, which compiles it or loads it from the cache, is announced if
        slow (:func:`~tetherlift.jit.compile_notice`)."""
        runner = self.stack.runner
        if runner.run_batch is None or runner in _BATCH_RUN_BEFORE:
            return runner.run_batch

        def first_run(bounds, log_every, n_steps, status):
            with compile_notice("the batched closed loop", cache_dir() / "compile_seconds_batch"):
                runner.run_batch(bounds, log_every, n_steps, status)
            _BATCH_RUN_BEFORE.add(runner)

        return first_run

    def part(self, name: str, horizon_steps: int):
        """A function ``call(n_steps) -> status`` that calls one box of the loop alone
        (``name`` one of :data:`~tetherlift.loop.stack.PARTS`) ``n_steps`` times on the
        loop's buffers as they are, for timing it (``tetherlift bench loop --parts``); the
        boxes change their own state, the simulator's advances the truth (the compiled loop
        only)."""
        index = PARTS.index(name)
        args = self.bound_arguments(make_log(1, self.sim.n, len(self.sim.obstacles)), horizon_steps)
        run_part = self.stack.runner.run_part_bound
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
