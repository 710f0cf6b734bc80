"""The scripted phases a scenario asks for before its planner: the take-off into its
polygon and when the planner takes over (the simulated loop and a flight over MAVLink fly
the same ones)."""

from __future__ import annotations

import numpy as np

from tetherlift.plan.scripted import FormationTransition, regular_polygon_formation
from tetherlift.scenarios.config import Scenario


def takeoff_reference(scenario: Scenario, start=None) -> FormationTransition | None:
    """The scripted climb into the take-off polygon from ``start`` ((n, 3) m; default the
    scenario's start positions), or None."""
    spec = scenario.takeoff
    if spec is None:
        return None
    start = np.array(scenario.uavs if start is None else start, dtype=float)
    end = regular_polygon_formation(start, spec.height, spec.side)
    return FormationTransition(end, duration_s=spec.duration, start_s=0.0)


def plan_start_s(scenario: Scenario) -> float:
    """When the planner takes over, s from the flight's start: after the take-off and its
    hold, or after the scenario's ``hold``."""
    spec = scenario.takeoff
    return scenario.hold if spec is None else spec.duration + spec.hold
