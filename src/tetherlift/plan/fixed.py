"""The classic baseline: a rigid formation whose centroid flies an obstacle-avoiding route.

The team keeps the shape it starts in (every UAV's offset from the centroid fixed) and the
desired centroid flies to each corner of a route in turn, then to the target: a velocity
pursuit at the cruise speed (slowing linearly inside ``target_knee_m`` of the target) with
the desired acceleration ``(v* - v) max_accel / cruise`` limited to ``max_accel``. No tension
feedback, no formation potentials: what the tension-balance planner is compared against.

The route is the shortest path of the centroid around the cylinders the observation shows,
each inflated by the formation's radius, a body radius and half the obstacle range (a moving
one also by the path it sweeps over the obstacle horizon), from
:mod:`tetherlift.plan.routing`. It is made on the first step and remade every
``replan_period_s`` (moving cylinders), through the host (``report.replan``).

Speeds, accelerations and lengths default to those the tension-balance planner derives for
the same team (:mod:`tetherlift.plan.gains`), so the two fly at the same cruise speed.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import COST_J1, PLANNER_COST_TERMS, STATUS_REPLAN, PlannerReport
from tetherlift.jit import kernel
from tetherlift.plan.gains import PlannerGains, make_planner_params
from tetherlift.plan.routing import route_with_margin

ROUTE_CAPACITY = 64  # corners a route may hold


class FixedParams(NamedTuple):
    """Numbers of the fixed-formation planner, SI units."""

    dt: float  # s
    cruise: float  # m/s
    max_accel: float  # m/s^2
    knee: float  # m, the pursuit slows linearly inside this distance of the target
    waypoint_radius: float  # m, a corner counts as passed within this distance
    replan_every: int  # control steps between routes
    route_margin: float  # m, the cylinders' inflation for routing
    obstacle_horizon: float  # s, a moving cylinder counts as the path it sweeps this long


class FixedState(NamedTuple):
    """The desired centroid, the formation's offsets, the route and the report."""

    started: np.ndarray  # (1,) bool
    steps: np.ndarray  # (1,) int64, control steps since the start
    centroid: np.ndarray  # (3,) m
    vel: np.ndarray  # (3,) m/s
    offset: np.ndarray  # (n, 3) m, each UAV's desired position minus the centroid
    route: np.ndarray  # (W, 3) m
    route_count: np.ndarray  # (1,) int64
    route_index: np.ndarray  # (1,) int64, the corner flown to (= count: the target)
    cost: np.ndarray  # (5,) J1 of the estimated tensions (N^2) first; J2 terms are 0
    payload_est: np.ndarray  # (3,) m, not estimated: stays 0
    stalls: np.ndarray  # (1,) int64, never counted: stays 0
    replan: np.ndarray  # (1,) bool


@kernel
def fixed_step(pp, ps, signals):
    """One control step of the rigid formation (the :class:`~tetherlift.plugins.Planner`
    step; ``signals.report`` is a view of ``ps``). Returns REPLAN when it needs a route
    (on its first step, then every ``replan_every`` steps), else 0."""
    obs, est, ref = signals.obs, signals.est, signals.ref
    n = ref.pos.shape[0]
    if not ps.started[0]:
        for a in range(3):
            ps.centroid[a] = 0.0
            for i in range(n):
                ps.centroid[a] += ref.pos[i, a] / n
            ps.vel[a] = 0.0
        for i in range(n):
            for a in range(3):
                ps.offset[i, a] = ref.pos[i, a] - ps.centroid[a]
        ps.started[0] = True
        ps.replan[0] = True
    index = ps.route_index[0]
    count = ps.route_count[0]
    goal = obs.target if index >= count else ps.route[index]
    dx = goal[0] - ps.centroid[0]
    dy = goal[1] - ps.centroid[1]
    dz = goal[2] - ps.centroid[2]
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    if index < count and distance < pp.waypoint_radius:
        ps.route_index[0] = index + 1
    speed = pp.cruise if index < count else pp.cruise * min(1.0, distance / pp.knee)
    scale = speed / distance if distance > 1e-9 else 0.0
    gain = pp.max_accel / pp.cruise
    ax = gain * (scale * dx - ps.vel[0])
    ay = gain * (scale * dy - ps.vel[1])
    az = gain * (scale * dz - ps.vel[2])
    norm = math.sqrt(ax * ax + ay * ay + az * az)
    if norm > pp.max_accel:
        ax, ay, az = ax * pp.max_accel / norm, ay * pp.max_accel / norm, az * pp.max_accel / norm
    acc = (ax, ay, az)
    for i in range(n):
        for a in range(3):
            ref.pos[i, a] = ps.centroid[a] + ps.offset[i, a]
            ref.vel[i, a] = ps.vel[a]
            ref.acc[i, a] = acc[a]
            ref.jerk[i, a] = 0.0
    for a in range(3):
        ps.vel[a] += pp.dt * acc[a]
        ps.centroid[a] += pp.dt * ps.vel[a]
    mean = 0.0
    for i in range(n):
        t = est.tension[i]
        mean += math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) / n
    j1 = 0.0
    for i in range(n):
        t = est.tension[i]
        gamma = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        j1 += (gamma - mean) * (gamma - mean)
    ps.cost[COST_J1] = j1
    ps.steps[0] += 1
    if ps.steps[0] % pp.replan_every == 0:
        ps.replan[0] = True
    return STATUS_REPLAN if ps.replan[0] else 0


class FixedFormationPlanner:
    """The rigid-formation baseline, a :class:`~tetherlift.plugins.Planner`.

    Parameters
    ----------
    context : :class:`~tetherlift.plugins.PlannerContext`.
    approach_speed_m_s, max_accel_m_s2, target_knee_m, waypoint_radius_m : as in
        :class:`~tetherlift.plan.gains.PlannerGains` (``None``: derived from the team the same
        way).
    replan_period_s : s between routes (``None``: the obstacle horizon).
    """

    step = staticmethod(fixed_step)

    def __init__(
        self,
        context,
        approach_speed_m_s: float | None = None,
        max_accel_m_s2: float | None = None,
        target_knee_m: float | None = None,
        waypoint_radius_m: float | None = None,
        replan_period_s: float | None = None,
    ):
        gains = PlannerGains(
            approach_speed_m_s=approach_speed_m_s,
            max_accel_m_s2=max_accel_m_s2,
            target_knee_m=target_knee_m,
            waypoint_radius_m=waypoint_radius_m,
        )
        setup = make_planner_params(gains, context.team, context.start, context.dt)
        g, derived = setup.gains, setup.params
        period = g.obstacle_horizon_s if replan_period_s is None else replan_period_s
        self.gains = g
        self.notices: list[str] = []
        self.params = FixedParams(
            dt=float(context.dt),
            cruise=float(g.approach_speed_m_s),
            max_accel=float(g.max_accel_m_s2),
            knee=float(g.target_knee_m),
            waypoint_radius=float(g.waypoint_radius_m),
            replan_every=max(1, round(period / context.dt)),
            route_margin=derived.route_clearance + 0.5 * derived.obstacle_range,
            obstacle_horizon=float(g.obstacle_horizon_s),
        )
        n = context.start.shape[0]
        given = np.asarray(context.waypoints, dtype=float).reshape(-1, 3)
        self._given = given
        self._given_at = list(range(len(given)))  # where each given waypoint sits in the route
        self._given_done = 0  # given waypoints passed before the current route
        route = np.zeros((len(given) + ROUTE_CAPACITY, 3))
        route[: len(given)] = given
        self.state = FixedState(
            started=np.zeros(1, dtype=np.bool_),
            steps=np.zeros(1, dtype=np.int64),
            centroid=np.zeros(3),
            vel=np.zeros(3),
            offset=np.zeros((n, 3)),
            route=route,
            route_count=np.array([len(given)], dtype=np.int64),
            route_index=np.zeros(1, dtype=np.int64),
            cost=np.zeros(len(PLANNER_COST_TERMS)),
            payload_est=np.zeros(3),
            stalls=np.zeros(1, dtype=np.int64),
            replan=np.zeros(1, dtype=np.bool_),
        )
        ps = self.state
        self.report = PlannerReport(ps.cost, ps.payload_est, ps.route_index, ps.stalls)
        self._flown: list[list[float]] = []  # route points passed before the current route

    def replan(self, observation) -> None:
        """Route the centroid from where it is through the given waypoints it has not passed
        to the target, around the observed cylinders."""
        pp, ps = self.params, self.state
        ps.replan[0] = False
        passed = int(ps.route_index[0])
        self._flown.extend(ps.route[:passed].tolist())
        self._given_done += sum(1 for k in self._given_at if k < passed)
        stops = [*self._given[self._given_done :], np.asarray(observation.target, dtype=float)]
        swept = np.linalg.norm(observation.obstacle_velocity, axis=1) * pp.obstacle_horizon
        centers = observation.obstacle_center + 0.5 * pp.obstacle_horizon * (
            observation.obstacle_velocity
        )
        radii = observation.obstacle_radius + 0.5 * swept
        here = ps.centroid.copy()
        route: list[np.ndarray] = []
        self._given_at = []
        for stop in stops:
            corners = route_with_margin(here[:2], stop[:2], centers, radii, pp.route_margin)
            corners = np.zeros((0, 2)) if corners is None else corners
            path = np.vstack([here[:2], corners, stop[:2]])
            legs = np.linalg.norm(np.diff(path, axis=0), axis=1)
            along = np.cumsum(legs)[:-1] / max(legs.sum(), 1e-12)
            heights = here[2] + along * (stop[2] - here[2])
            route.extend(np.column_stack([corners, heights[: len(corners)]]))
            self._given_at.append(len(route))
            route.append(stop)
            here = stop
        route = route[:-1][: ps.route.shape[0]]  # the last stop is the observation's target
        self._given_at.pop()
        ps.route[: len(route)] = np.asarray(route).reshape(-1, 3)
        ps.route_count[0] = len(route)
        ps.route_index[0] = 0

    def waypoints_flown(self) -> list[list[float]]:
        """The route points the centroid has passed so far, m."""
        return self._flown + self.state.route[: int(self.state.route_index[0])].tolist()
