"""Pre-flight warnings: what in a valid scenario will make the mission fail or start badly.

Each is one line for the run's notices (the mission still flies):

* the target inside a cylinder at some time of the mission (moving cylinders followed every
  0.1 s), or, when the mission ends, closer to one than the arrival tolerance and two UAV
  bodies (the centroid cannot settle there with UAVs around it);
* a UAV body, a cable or the payload that starts inside a cylinder: a contact from the
  first step;
* a payload placed where its cables do not hold it and no ground carries it: it starts in free
  fall and snaps the cables taut;
* a payload that takes more than ``LIFT_MARGIN`` of the team's spare thrust (the thrust left
  over the UAVs' own weight): little left to climb, tilt and reject disturbances, and none
  when a cable carries more than its share; one that weighs more than all of it cannot be
  lifted at all (without a ground, it pulls the team down).

Cylinders are numbered as in the file (``obstacles[k]``).
"""

from __future__ import annotations

import numpy as np

from tetherlift.cylinders import obstacle_centers
from tetherlift.scenarios.config import Scenario
from tetherlift.sim import GRAVITY_M_S2, Simulator
from tetherlift.sim.feasible import lowest_feasible_point

LIFT_MARGIN = 0.6  # of the team's spare thrust the payload may take without a warning
FREE_FALL_M = 0.01  # a payload this far above its resting point is in free fall


def _target_notices(scenario: Scenario, sim: Simulator) -> list[str]:
    if not scenario.obstacles:
        return []
    model = sim.model
    goal = np.array(scenario.goal[:2])
    # the centroid must settle within the tolerance, with UAV bodies around it
    room = scenario.target_tolerance + 2.0 * float(np.max(sim.team.body_radius))
    radius = np.array([o.radius for o in scenario.obstacles])
    centres = np.zeros((len(radius), 2))
    times = np.linspace(0.0, scenario.duration, max(2, 10 * int(scenario.duration) + 1))
    gap = np.empty((len(times), len(radius)))  # target to each cylinder's surface over time
    for j, t in enumerate(times):
        obstacle_centers(
            t,
            model.obstacle_wp_start,
            model.obstacle_wp_time,
            model.obstacle_wp_xy,
            model.obstacle_velocity,
            centres,
        )
        gap[j] = np.linalg.norm(centres - goal, axis=1) - radius
    notices = []
    for k in range(len(radius)):
        inside = times[gap[:, k] < 0.0]
        if inside.size:
            when = (
                "" if inside.size == len(times) else f" from {inside[0]:.3g} to {inside[-1]:.3g} s"
            )
            notices.append(
                f"target: {list(scenario.goal)} is inside obstacles[{k}]{when}: the team "
                "cannot reach it"
            )
        elif gap[-1, k] < room:
            notices.append(
                f"target: {list(scenario.goal)} is {gap[-1, k]:.3g} m from obstacles[{k}] at the "
                f"end, less than the arrival tolerance and two UAV bodies ({room:.3g} m): the "
                "team cannot settle there"
            )
    return notices


def _start_contact_notices(sim: Simulator) -> list[str]:
    """Each UAV body, cable and payload that starts inside a cylinder (the simulator's own
    clearance and intersection reports at the start)."""
    state = sim.state
    notices = []
    for i, k in zip(*np.nonzero(state.uav_clearance < 0.0), strict=True):
        notices.append(
            f"uavs[{i}]: UAV {i + 1} starts inside obstacles[{k}] (its body "
            f"{-state.uav_clearance[i, k]:.3g} m into it): a contact from the first step"
        )
    for i, k in zip(*np.nonzero(state.cable_hits), strict=True):
        notices.append(
            f"cables: cable {i + 1} starts through obstacles[{k}]: a contact from the first step"
        )
    for k in np.flatnonzero(state.payload_hits):
        notices.append(
            f"payload.position: the payload starts inside obstacles[{k}]: a contact from the "
            "first step"
        )
    return notices


def _free_fall_notice(scenario: Scenario, sim: Simulator) -> list[str]:
    given = scenario.payload.position
    if given is None:
        return []  # hung at rest by construction
    state = sim.state
    if scenario.ground is not None and state.payload_pos[2] <= scenario.ground.height + 1e-6:
        return []  # resting on the ground
    arms = state.cable_anchor - state.payload_pos  # a rigid payload's, at its start attitude
    rest = lowest_feasible_point(state.uav_pos - arms, sim.cables.length)
    drop = float(state.payload_pos[2] - rest[2])
    if drop <= FREE_FALL_M:
        return []
    return [
        f"payload.position: {list(given)} is {drop:.3g} m above where its cables would hold it "
        "and no ground carries it: it starts in free fall and snaps the cables taut (leave "
        "position out to hang it at rest)"
    ]


def _lift_notice(scenario: Scenario, sim: Simulator) -> list[str]:
    spare = float(np.sum(sim.team.thrust_max - sim.team.weight))
    weight = scenario.payload.mass * GRAVITY_M_S2
    if weight <= LIFT_MARGIN * spare:
        return []
    share = (
        f"payload.mass: its weight ({weight:.3g} N) takes {weight / spare:.0%} of the team's "
        f"spare thrust ({spare:.3g} N over the UAVs' own weight)"
    )
    if weight <= spare:
        return [f"{share}: little margin to climb, tilt and hold against disturbances"]
    if scenario.ground is None:
        return [f"{share}: the team cannot hold it up, and it pulls the team down"]
    return [f"{share}: the team cannot lift it off the ground"]


def preflight_notices(scenario: Scenario, sim: Simulator) -> list[str]:
    """The warnings of the module docstring for the scenario and its simulator at the start."""
    return [
        *_target_notices(scenario, sim),
        *_start_contact_notices(sim),
        *_free_fall_notice(scenario, sim),
        *_lift_notice(scenario, sim),
    ]
