"""The closed loop's body, written once: every generated loop module is a copy of this file.

numba cannot cache a function that takes another function as an argument, so each pair of a
planner's and a controller's step functions gets a module of its own, written by
:func:`tetherlift.loop.compiled.loop_runner` into the cache directory: a copy of this file
with the block marked ``FLOWN`` below naming that pair (and whether the loop runs compiled
or in Python). Everything else is this file as it is: read, lint and edit it here. The steps
of the loop are listed in :mod:`tetherlift.loop.compiled`; its statuses in
:mod:`tetherlift.loop.status`.

Importing this module itself flies the paper's planner and flight stack (the defaults
below); nothing compiles before a function is first called.
"""

from numba import int64, njit, prange

from tetherlift.contracts import (
    STATUS_REPLAN,
    STATUS_UAV_LOST,
    AirSignals,
    ControllerSignals,
    EstimatorSignals,
    MonitorSignals,
    PlannerSignals,
    SensorSignals,
    SimulatorSignals,
)
from tetherlift.estimation.air_separation import separate_air
from tetherlift.estimation.loss_monitor import watch_losses
from tetherlift.estimation.state_estimator import estimate_states
from tetherlift.jit import inline_kernel, kernel
from tetherlift.loop.compiled import resolve
from tetherlift.loop.crew import gather_crew, lower_target, scatter_crew, steer_clear
from tetherlift.loop.stack import Part
from tetherlift.plan.scripted import scripted_step
from tetherlift.runlog import write_log_row
from tetherlift.sim.kernel import step_kernel
from tetherlift.sim.sensors import observe

# FLOWN: the steps this loop flies (module, qualified name) and whether it runs in Python
PLAN_STEP = ("tetherlift.plan.planner", "plan_step")
CONTROL_STEP = ("tetherlift.control.stack", "smc_step")
PYTHON = False
# FLOWN ends

plan_step = resolve(*PLAN_STEP, PYTHON)
control_step = resolve(*CONTROL_STEP, PYTHON)
# the boxes' places in the stack, as the kernels compare them
SENSORS, ESTIMATOR, PLANNER = int(Part.SENSORS), int(Part.ESTIMATOR), int(Part.PLANNER)
CONTROLLER, AIR, MONITOR = int(Part.CONTROLLER), int(Part.AIR), int(Part.MONITOR)
SIMULATOR = int(Part.SIMULATOR)
box_kernel = (lambda function: function) if PYTHON else inline_kernel
loop_kernel = (lambda function: function) if PYTHON else kernel


@box_kernel
def box_signals(model, st, ws, crew, signals, f_ext):
    """Every box's signals, named: each is step(params, state, signals) -> status."""
    s = signals  # a tetherlift.contracts.Signals
    return (
        SensorSignals(model=model, truth=st, readings=s.readings, obs=s.obs),
        EstimatorSignals(readings=s.readings, obs=s.obs),
        PlannerSignals(obs=s.obs, est=s.cable, ref=s.ref, report=s.planner),
        PlannerSignals(obs=crew.obs, est=crew.est, ref=crew.ref, report=s.planner),
        ControllerSignals(obs=s.obs, ref=s.ref, est=s.est, cmd=s.cmd, report=s.controller),
        AirSignals(ref=s.ref, est=s.est, cable=s.cable),
        MonitorSignals(obs=s.obs, est=s.est, ref=s.ref),
        SimulatorSignals(cmd=s.cmd, f_ext=f_ext),
        (st, ws),
    )


@loop_kernel
def run_steps(
    model,
    st,
    ws,
    sensor,
    estimator,
    air,
    monitor,
    crew,
    signals,
    planner,
    controller,
    script,
    plan_start_step,
    f_ext,
    log,
    log_every,
    n_steps,
):
    """Run ``n_steps`` closed-loop steps, a log row every ``log_every``, on the fields of a
    tetherlift.loop.bound.LoopArguments and of its TeamArguments, passed by name
    (tetherlift.loop.bound.loop_keywords); see tetherlift.loop.compiled.

    The arguments' form and order are measured (``tetherlift bench loop --sizes 4``, ideal
    sensors, the same machine): the LoopArguments as one argument costs 6.7 us a step, these
    fields in this order 6.4, the same fields with ``signals`` and ``crew`` first 10.4 (numba
    passes every array's fields as arguments of their own). Measure before changing them."""
    ep, es = estimator
    obs, cmd = signals.obs, signals.cmd
    boxes = box_signals(model, st, ws, crew, signals, f_ext)
    sensing, estimating = boxes[0], boxes[1]
    simulating, truth = boxes[7], boxes[8]
    n = st.uav_pos.shape[0]
    for _ in range(n_steps):
        step = st.step[0]
        observe(sensor.params, sensor.state, sensing)
        if ep.enabled:  # a call copies its tuples: none for the ideal sensors
            estimate_states(ep, es, estimating)
        status, plan_status, monitor_status = team_step(
            step, script, planner, controller, air, monitor, crew, signals, plan_start_step,
            boxes, True,
        )  # fmt: skip
        if status != 0:
            return status
        for i in range(n):
            obs.thrust_cmd[i] = cmd.thrust[i]
            for c in range(3):
                obs.torque_cmd[i, c] = cmd.torque[i, c]
        status = step_kernel(model, truth, simulating)
        if status != 0:
            return status
        if st.step[0] % log_every == 0:
            write_log_row(log, st, signals, step >= plan_start_step)
        if monitor_status == STATUS_UAV_LOST:
            return STATUS_UAV_LOST
        if plan_status == STATUS_REPLAN:
            return STATUS_REPLAN
    return 0


@box_kernel
def team_step(
    step, script, planner, controller, air, monitor, crew, signals, plan_start_step, boxes,
    fly_controller,
):  # fmt: skip
    """The team's side of control step ``step`` (the fields of a tetherlift.loop.bound.
    TeamArguments, ``boxes`` the boxes' signals): the reference (scripted before
    ``plan_start_step``, then the planner's, on the crew's rows once the team lost UAVs), the
    controller (unless ``fly_controller`` is False: a runner whose vehicles fly their own
    loops fills the estimates itself), the air separation and the loss monitor. Returns the
    controller's status, the planner's and the monitor's."""
    obs, cable, ref = signals.obs, signals.cable, signals.ref
    planning_team, planning_crew, controlling = boxes[2], boxes[3], boxes[4]
    separating, watching = boxes[5], boxes[6]
    mp, ms = monitor
    active = crew.active
    planning = step >= plan_start_step
    if not planning:  # the scripted phase: a take-off, or a hold
        plan_status = scripted_step(script.params, script.state, planning_team)
    elif active.shape[0] == obs.uav_pos.shape[0]:
        plan_status = plan_step(planner.params, planner.state, planning_team)
    else:  # the team flies on without the UAVs it lost (or sets the payload down)
        lower_target(crew.descent, obs.target)
        gather_crew(active, obs, cable, crew.obs, crew.est)
        plan_status = plan_step(planner.params, planner.state, planning_crew)
        scatter_crew(active, crew.ref, ref)
        steer_clear(crew.clearance, ref, cable)  # the lost ones fly clear, if not tied
    status = 0
    if fly_controller:
        status = control_step(controller.params, controller.state, controlling)
        if status != 0:
            return status, plan_status, 0
    separate_air(air.params, air.state, separating)
    monitor_status = 0
    if planning and mp.enabled and step % mp.check_steps == 0:
        monitor_status = watch_losses(mp, ms, watching)
    return status, plan_status, monitor_status


@loop_kernel
def run_team(team, step, fly_controller):
    """One control step of the team's side alone (``team``: a tetherlift.loop.bound.
    TeamArguments), for a runner whose truth is not a simulator here (the MAVLink bridge);
    returns the first status that is not 0 of the controller, the monitor and the planner
    (in that order, as run_steps does), or 0."""
    boxes = box_signals(0, 0, 0, team.crew, team.signals, 0)
    status, plan_status, monitor_status = team_step(
        step, team.script, team.planner, team.controller, team.air, team.monitor, team.crew,
        team.signals, team.plan_start_step, boxes, fly_controller,
    )  # fmt: skip
    if status != 0:
        return status
    if monitor_status == STATUS_UAV_LOST:
        return STATUS_UAV_LOST
    return plan_status


@loop_kernel
def run_part(args, part, n_steps):
    """``n_steps`` calls of one box alone, ``part`` a tetherlift.loop.stack.Part, on the
    loop's buffers as they are (``args`` a tetherlift.loop.bound.LoopArguments; to time it:
    ``tetherlift bench loop --parts``). The boxes still change their own state; the
    simulator's advances the truth."""
    model, st, log, team = args.model, args.st, args.log, args.team
    sensor, estimator, air, monitor = args.sensor, args.estimator, team.air, team.monitor
    crew, signals, planner, controller = team.crew, team.signals, team.planner, team.controller
    ws, f_ext = args.ws, args.f_ext
    boxes = box_signals(model, st, ws, crew, signals, f_ext)
    sensing, estimating, planning_team, _, controlling = boxes[:5]
    separating, watching, simulating, truth = boxes[5:]
    status = 0
    for _ in range(n_steps):
        if part == SENSORS:
            status = observe(sensor.params, sensor.state, sensing)
        elif part == ESTIMATOR:
            status = estimate_states(estimator.params, estimator.state, estimating)
        elif part == PLANNER:
            status = plan_step(planner.params, planner.state, planning_team)
        elif part == CONTROLLER:
            status = control_step(controller.params, controller.state, controlling)
        elif part == AIR:
            status = separate_air(air.params, air.state, separating)
        elif part == MONITOR:
            status = watch_losses(monitor.params, monitor.state, watching)
        elif part == SIMULATOR:
            status = step_kernel(model, truth, simulating)
        else:
            log.count[0] = 0
            write_log_row(log, st, signals, True)
    return status


@njit(cache=True)
def run_part_bound(bound, part, n_steps):
    """``run_part`` on arguments bound by tetherlift.binding.bind."""
    return run_part(bound.args, part, n_steps)


@njit(cache=True)
def run_team_bound(bound, step, fly_controller):
    """``run_team`` on team arguments bound by tetherlift.binding.bind."""
    return run_team(bound.args, step, fly_controller)


@njit(cache=True)
def run_bound(bound, log_every, n_steps):
    """``run_steps`` on arguments bound by tetherlift.binding.bind."""
    a, t = bound.args, bound.args.team
    return run_steps(
        model=a.model,
        st=a.st,
        ws=a.ws,
        sensor=a.sensor,
        estimator=a.estimator,
        script=t.script,
        planner=t.planner,
        controller=t.controller,
        air=t.air,
        monitor=t.monitor,
        crew=t.crew,
        signals=t.signals,
        plan_start_step=t.plan_start_step,
        f_ext=a.f_ext,
        log=a.log,
        log_every=log_every,
        n_steps=n_steps,
    )


@njit(cache=True, parallel=True)
def run_batch(bounds, log_every, n_steps, status):
    """``run_bound`` on each loop of ``bounds`` (a numba typed List of bound arguments of
    one type), ``n_steps[k]`` steps for loop k (none for 0), spread over numba's threads
    (the GIL released); ``status[k]`` is its status."""
    for j in prange(len(bounds)):
        k = int64(j)  # prange counts unsigned; a typed List is indexed signed
        status[k] = run_bound(bounds[k], log_every, n_steps[k]) if n_steps[k] > 0 else 0
