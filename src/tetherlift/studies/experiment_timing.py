"""The paper's lab transport (Section VI) against the built-in ``paper-experiment-3uav``: how
long the transport takes, and in which stages, and the cruise speed that flies the paper's
timing.

The paper's transport starts at 35.5 s and arrives at 65 s (29.5 s), in three stages that it
names by the obstacles' potentials: 35.5-42 s "hardly enter the potential field of
obstacles", 42-55 s near the obstacles with their potentials active, 55-65 s the final
approach. The same stages are measured here from the log: the transport starts when the
planner does (after the take-off and the hold, ``planned_from_s``), the second stage is from
the first to the last logged sample with the obstacle part of J2 above zero, and the
transport ends at ``arrival_time_s`` (:mod:`tetherlift.analysis.metrics`).

The paper gives neither the target potential nor a speed; this package sets the target pull
from a cruise speed (``planner.approach_speed_m_s``, by default from the team's size, see
:mod:`tetherlift.plan.gains`). :func:`paper_timing` finds the cruise speed whose transport
takes the paper's 29.5 s, by a secant search on log(time) against log(speed).
"""

from __future__ import annotations

import math

import numpy as np

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.contracts import CostTerm
from tetherlift.scenarios.config import Scenario, load_scenario, validate_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.scenarios.phases import plan_start_s

MISSION = "paper-experiment-3uav"
PAPER_TRANSPORT_S = 29.5  # 35.5 s to 65 s
PAPER_STAGES_S = (6.5, 13.0, 10.0)  # 35.5-42, 42-55, 55-65 s
TOLERANCE_S = 0.25  # the search stops within this of the paper's transport time
MAX_FLIGHTS = 8


def with_cruise(scenario: Scenario, approach_speed_m_s: float) -> Scenario:
    """``scenario`` with this cruise speed, and a duration that leaves time to arrive at it
    (the planner's start plus three times the paper's transport, if longer)."""
    data = scenario.model_dump()
    data["planner"] = {**data["planner"], "approach_speed_m_s": approach_speed_m_s}
    data["duration"] = max(scenario.duration, plan_start_s(scenario) + 3.0 * PAPER_TRANSPORT_S)
    return validate_scenario(data)


def transport_timing(scenario: Scenario) -> dict:
    """Fly ``scenario`` and measure its transport: ``approach_speed_m_s`` (the cruise speed
    flown), ``transport_s`` (s, None if it did not arrive), the three stages
    ``approach_s``, ``among_obstacles_s`` and ``final_s`` (s), the centroid's straight
    ``distance_m`` to the target and ``path_m`` flown (m), ``mean_speed_m_s`` and
    ``peak_speed_m_s`` of the centroid, and ``outcome``."""
    flight = fly(scenario)
    m = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    log = flight.log
    t = log.time
    start = m["planned_from_s"]
    arrival = m["arrival_time_s"]
    end = len(t) if arrival is None else int(np.searchsorted(t, arrival)) + 1
    first = int(np.searchsorted(t, start))
    centroid = log.uav_pos.mean(axis=1)
    steps = np.linalg.norm(np.diff(centroid[first:end], axis=0), axis=1)
    speed = steps / np.diff(t[first:end])
    active = np.flatnonzero(log.cost[first:end, int(CostTerm.J2_OBSTACLES)] > 0.0) + first
    transport = None if arrival is None else arrival - start
    stages = (None, None, None)
    if transport is not None:
        stages = (
            (t[active[0]] - start, t[active[-1]] - t[active[0]], arrival - t[active[-1]])
            if len(active)
            else (transport, 0.0, 0.0)
        )
    return {
        "approach_speed_m_s": flight.loop.planner_gains.approach_speed_m_s,
        "transport_s": transport,
        "approach_s": stages[0],
        "among_obstacles_s": stages[1],
        "final_s": stages[2],
        "distance_m": float(np.linalg.norm(centroid[first] - np.asarray(scenario.target))),
        "path_m": float(steps.sum()),
        "mean_speed_m_s": None if transport is None else float(steps.sum()) / transport,
        "peak_speed_m_s": float(speed.max()) if len(speed) else 0.0,
        "outcome": m["outcome"],
    }


def paper_timing(scenario: Scenario | None = None) -> tuple[dict, dict]:
    """The built-in's transport at its default cruise speed, and at the cruise speed whose
    transport takes the paper's 29.5 s (within TOLERANCE_S). Raises RuntimeError if the
    search does not get there in MAX_FLIGHTS flights."""
    base = load_scenario(MISSION) if scenario is None else scenario
    default = transport_timing(base)
    if default["transport_s"] is None:
        raise RuntimeError(f"{base.name}: the team did not arrive at its default cruise speed")
    points = [(default["approach_speed_m_s"], default["transport_s"])]
    speed = points[0][0] * points[0][1] / PAPER_TRANSPORT_S  # transport time ~ 1 / speed
    for _ in range(MAX_FLIGHTS):
        timed = transport_timing(with_cruise(base, speed))
        if timed["transport_s"] is None:
            raise RuntimeError(f"{base.name}: no arrival at a cruise of {speed:.4g} m/s")
        if abs(timed["transport_s"] - PAPER_TRANSPORT_S) <= TOLERANCE_S:
            return default, timed
        points.append((speed, timed["transport_s"]))
        (v0, t0), (v1, t1) = points[-2], points[-1]
        slope = (math.log(t1) - math.log(t0)) / (math.log(v1) - math.log(v0))
        speed = v1 * math.exp((math.log(PAPER_TRANSPORT_S) - math.log(t1)) / slope)
    raise RuntimeError(
        f"{base.name}: no cruise speed gave {PAPER_TRANSPORT_S} s in {MAX_FLIGHTS} flights"
    )
