"""Build a scenario's simulator and closed loop, and fly it with progress reports.

:func:`build_loop` turns a validated :class:`~tetherlift.scenarios.config.Scenario` into the
truth simulator (which alone gets the payload and cables) and the
:class:`~tetherlift.loop.ClosedLoop` that flies it: the optional take-off as a scripted
reference, then the formation planner. :func:`fly` runs it in chunks so a caller can show
progress, and keeps everything already computed when the simulation diverges.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tetherlift.control.gains import ControlGains
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.loop import ClosedLoop
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario
from tetherlift.scenarios.kinds import build_or_config_error
from tetherlift.scenarios.phases import plan_start_s, takeoff_reference
from tetherlift.scenarios.preflight import preflight_notices
from tetherlift.sim import Cables, Cylinder, Faults, Ground, Payload, RigidPayload, Simulator, Wind

CHUNK_S = 1.0


def control_gains(scenario: Scenario) -> ControlGains | None:
    """The gains the scenario's controller flies (scaled for its team's start) when it is
    the paper's flight stack, else None."""
    gains = getattr(scenario.controller, "gains", None)
    gains = None if gains is None else gains()
    return gains.for_team(scenario.uavs) if isinstance(gains, ControlGains) else None


def scenario_cylinders(scenario: Scenario) -> list[Cylinder]:
    """The scenario's obstacles as validated :class:`Cylinder` s (what the team is told of
    them, and what the simulator flies among)."""
    return [
        Cylinder.build(
            o.center,
            o.radius,
            o.velocity,
            waypoints=o.waypoints or None,
            times=o.times or None,
            name=f"obstacles[{k}]",
        )
        for k, o in enumerate(scenario.obstacles)
    ]


def build_simulator(scenario: Scenario) -> Simulator:
    """The truth simulator of the scenario, at its start."""
    team = scenario.team()
    obstacles = scenario_cylinders(scenario)
    ground = None if scenario.ground is None else Ground(**scenario.ground.model_dump())
    faults = scenario.faults
    # the file numbers UAVs and cables from 1, the simulator's arrays from 0
    cut = [(f.uav - 1, f.at_s) for f in faults.uav_lost if f.mode == "cable"]
    cut += [(f.cable - 1, f.at_s) for f in faults.cable_snap]
    rotors = [(f.uav - 1, f.at_s) for f in faults.uav_lost if f.mode == "rotors"]
    try:
        return _simulator(scenario, team, obstacles, ground, rotors, cut)
    except ConfigError as err:  # named as the scenario names them
        text = (
            str(err)
            .replace("uav_positions", "uavs")
            .replace("payload_position", "payload.position")
        )
        raise ConfigError(text) from None


def _payload(spec) -> Payload | RigidPayload:
    """The simulator's payload of a scenario's ``payload`` section."""
    if spec.model == "point":
        return Payload(spec.mass, spec.drag_n_s_m)
    return RigidPayload(
        spec.mass,
        spec.attachments,
        spec.size,
        spec.inertia,
        spec.drag_n_s_m,
        spec.angular_drag_n_m_s,
    )


def _simulator(scenario: Scenario, team, obstacles, ground, rotors, cut) -> Simulator:
    n, wind = len(scenario.uavs), scenario.wind
    return Simulator(
        team,
        _payload(scenario.payload),
        Cables.build(
            scenario.cables.lengths,
            model=scenario.cables.model,
            **scenario.cables.elastic_parameters(),
        ),
        uav_positions=np.array(scenario.uavs),
        payload_position=scenario.payload.position,
        payload_euler=scenario.payload.euler,
        ground=ground,
        obstacles=obstacles,
        attitude_model=scenario.attitude_model,
        dt=scenario.dt,
        faults=Faults.build(n, uav_lost=rotors, cable_cut=cut),
        wind=None
        if wind is None
        else Wind(
            wind.mean_m_s,
            wind.gust_m_s,
            wind.gust_time_s,
            wind.uav_drag_n_s_m,
            seed=scenario.sensors.seed,
        ),
    )


def build_loop(
    scenario: Scenario, compiled: bool | None = None, wrap_planner: Callable | None = None
) -> ClosedLoop:
    """The scenario's closed loop: simulator, motion capture, controller, planner
    (``compiled``: as in :class:`~tetherlift.loop.ClosedLoop`; ``wrap_planner``: a function
    ``wrap(planner, context)`` of the scenario's planner and the
    :class:`~tetherlift.plugins.PlannerContext` it was built from that returns the planner to
    fly, for example a learned correction of it; called again for the planner of a team
    that re-formed)."""
    sim = build_simulator(scenario)
    takeoff = takeoff_reference(scenario)
    wrap = (lambda planner, _: planner) if wrap_planner is None else wrap_planner
    loop = ClosedLoop(
        sim,
        controller=lambda context: build_or_config_error(
            scenario.controller, context, "controller"
        ),
        sensors=scenario.sensors.build(),
        air_separation=scenario.estimation.build(),
        floor_height_m=None if scenario.ground is None else scenario.ground.height,
        reference=takeoff,
        planner=lambda context: wrap(
            build_or_config_error(scenario.planner, context, "planner"), context
        ),
        plan_start_s=plan_start_s(scenario),
        target=scenario.goal,
        waypoints=scenario.waypoints,
        compiled=compiled,
    )
    loop.notices += preflight_notices(scenario, sim)
    return loop


@dataclass
class Flight:
    """What one run produced: the log (complete, or up to the divergence), timings, and the
    divergence if there was one. ``wall_time_s`` is the flight alone; compiling the loop (or
    loading it from numba's cache) took ``compile_time_s`` before it."""

    scenario: Scenario
    loop: ClosedLoop
    log: RunLog
    wall_time_s: float
    compile_time_s: float
    diverged: SimulationDiverged | None = None

    @property
    def waypoints(self) -> list[list[float]]:
        """Every waypoint the planner flew to before the target, m: the scenario's and those
        its routing added."""
        return self.loop.planner.waypoints_flown()

    @property
    def simulated_s(self) -> float:
        """Simulated time at the last logged sample, s."""
        return float(self.log.time[-1]) if len(self.log.time) else 0.0


def fly(
    scenario: Scenario,
    loop: ClosedLoop | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> Flight:
    """Fly the scenario for its duration; ``progress(simulated_s, duration_s)`` after each
    chunk. The payload's mass changes at the steps its ``faults.payload_mass`` entries name.
    A divergence ends the flight early and is returned, not raised."""
    loop = build_loop(scenario) if loop is None else loop
    compile_s = loop.compile()
    logs: list[RunLog] = []
    dt = scenario.dt
    total_steps = round(scenario.duration / dt)
    chunk_steps = max(1, round(CHUNK_S / dt))
    done_steps = 0
    diverged = None
    changes = sorted((round(c.at_s / dt), c.mass) for c in scenario.faults.payload_mass)
    t0 = time.perf_counter()
    while done_steps < total_steps:
        while changes and changes[0][0] <= done_steps:
            loop.sim.set_payload_mass(changes.pop(0)[1])  # from this step on
        steps = min(chunk_steps, total_steps - done_steps)
        if changes:
            steps = min(steps, changes[0][0] - done_steps)
        try:
            logs.append(loop.run(steps * dt, log_every=scenario.log_steps))
        except SimulationDiverged as err:
            logs.append(err.partial_log)
            diverged = err
            break
        done_steps += steps
        if progress is not None:
            progress(done_steps * dt, total_steps * dt)
    wall = time.perf_counter() - t0
    return Flight(scenario, loop, RunLog.concatenate(logs), wall, compile_s, diverged)
