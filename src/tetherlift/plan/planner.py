"""The online formation planner: the admittance model (5) driven by F = F1 + F2 of (6)-(9).

Every UAV's desired position p_i^d follows

    p_i^d'' = k1 (F1_i + F2_i) - k2 p_i^d',        p_i^d(0) = the start, p_i^d'(0) = 0,

with k1 = 1/M_d (1/kg) and k2 = D_d/M_d (1/s), integrated at the control rate (semi-implicit
Euler); F is recomputed every ``plan_every`` control steps and held in between.

F1 (7), tension sharing, N. ``F1_i = sign * u_i (Gamma_ave - Gamma_i)``, Gamma_i = |T^_i| the
estimated tension, u_i the estimated cable direction (payload towards UAV i). This package uses
``sign = +1``: a UAV whose cable carries more than the average yields towards the pull (its
desired position moves towards the payload) and a slack one moves away from it, which is what
an admittance law does. The printed (7) (``v_i = -T_i / Gamma_i``) is ``sign = -1``; the tests
fly both: J1 falls by over 99 % under this sign and stays above half its start under the
printed one.
The direction must stay defined when a cable is slack (T^_i near 0), so it is regularised:

    u_i = (T^_i + eps Gamma_ave e_z) / |T^_i + eps Gamma_ave e_z|,

which is the cable direction when the cable carries much more than eps Gamma_ave, and straight
up (climbing tightens a slack cable, the payload being below) when it carries nothing.
Two additions to (7): F1 acts on the estimates low-passed over ``tension_filter_s`` (noise in
the measured velocities passes straight into T^), and |F1_i| is capped so that F1 alone never
asks for more than ``share_speed_m_s`` (a heavy payload's imbalance in newtons would otherwise
ask for metres per second and snap slack cables taut). The cap shrinks with the UAV's share
of the average, down to ``SLACK_CREEP`` of it for a slack cable, so a slack cable creeps
taut: at the full cap an inextensible cable snaps taut at speed, over-carries, yields slack
again and chatters (a 13-UAV heavy team's cables went slack 10,920 times in one flight).

F2 (9), formation and transport, N. ``F2_i = -k3 (p_i^d' - Dp_i)``, ``Dp_i = -grad_i J2`` (8),
k3 in N s/m, where J2 (m^2/s) is the cost of (3) with the potentials of
:mod:`tetherlift.plan.potentials`:

    J2 = sum_i sum_j V_ij(d_ij) + (1 - c) sum_i sum_k V_obs(rho_ik)
         + c n [V_tar(p_c - p_t) + sum_k V_obs(rho_ck)],

d_ij = |p_i^d - p_j^d| (3D; the band's springs act on the horizontal distance),
rho_ik = |w_i^d - q_k| - r_k - r_body,i the clearance of UAV i's body to cylinder k in the xy
plane, and rho_ck the clearance of the team's footprint (its UAVs and the payload estimated
from the tension directions) to cylinder k, see :mod:`tetherlift.plan.footprint`. A moving
cylinder counts as the path it sweeps over ``obstacle_horizon_s``.

Two formation terms join grad J2 outside (3) (:mod:`tetherlift.plan.cost`): the separation
guard on the measured UAV distances and the spring keeping the estimated payload inside the
formation.

Waypoints and stalls: the planner flies to each waypoint of its route in turn (passed within
``waypoint_radius_m``), then to the observation's target. When the desired centroid has not
come closer to its goal for ``stall_window_s``, it has stalled in a local minimum of J2: it
sets ``replan`` and the caller inserts a route around the cylinders
(:mod:`tetherlift.plan.routing`).
Both orders of each pair count, as in (3), so grad_i of the V_ij sum is ``2 sum_j V_ij'``.

Feed-forward: the flight stack needs p_d''' (jerk). Differentiating (5) gives
``p_d''' = k1 (F1' + F2') - k2 p_d''`` with ``F2' = -k3 (p_d'' + d/dt grad J2)``; d/dt grad J2
is the backward difference of the planner's own gradient over one planning step, and
``F1'`` uses the rate of the filtered estimates (``Gamma_i' = u_i . T_f'``, u_i held; the
observer's Td^ when the filter is off), zero while F1 is capped. Both are then limited with
the desired acceleration (``max_accel_m_s2``) and speed (``max_speed_m_s``).

J2 and its gradient are in :mod:`tetherlift.plan.cost`, waypoints and stalls in
:mod:`tetherlift.plan.progress`, the gains and their packing in :mod:`tetherlift.plan.gains`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import (
    COST_J1,
    COST_J2,
    COST_J2_PARTS,
    PLANNER_COST_TERMS,
    STATUS_REPLAN,
    EstimateArrays,
    PlannerReport,
    PlannerSignals,
    ReferenceArrays,
)
from tetherlift.jit import inline_kernel, kernel
from tetherlift.observation import Observation
from tetherlift.plan.admittance import (
    cable_direction,
    capped_share,
    limit_motion,
    publish_and_integrate,
    share_scale,
)
from tetherlift.plan.cost import cost_gradient, level_term, payload_inside_term, separation_guard
from tetherlift.plan.footprint import estimate_payload
from tetherlift.plan.gains import PlannerGains, make_planner_params
from tetherlift.plan.progress import current_goal, watch_progress
from tetherlift.plan.routing import reroute


class PlannerState(NamedTuple):
    """The desired state the planner integrates, what it produced last, and its route."""

    started: np.ndarray  # (1,) bool
    steps: np.ndarray  # (1,) int64, control steps since the planner started
    pos: np.ndarray  # (n, 3) m, p^d
    vel: np.ndarray  # (n, 3) m/s
    acc: np.ndarray  # (n, 3) m/s^2, held between planning steps
    jerk: np.ndarray  # (n, 3) m/s^3
    grad: np.ndarray  # (n, 3) m/s, grad J2 at the last planning step
    grad_prev: np.ndarray  # (n, 3) m/s, at the one before
    direction: np.ndarray  # (n, 3) regularised cable directions u_i
    force1: np.ndarray  # (n, 3) N, F1
    sharing: np.ndarray  # (n, 2): each |F1|'s rate, N/s (0 while capped), and, keeping
    # level, Gamma_ave - Gamma_i low-passed, N (one array: the state's size is the loop's cost)
    tension_f: np.ndarray  # (n, 3) N, the low-passed tension estimates F1 acts on
    tension_f_rate: np.ndarray  # (n, 3) N/s, their rate
    payload_est: np.ndarray  # (3,) m, the payload position estimated from the tensions
    payload_offset: np.ndarray  # (2,) m, its xy offset from the UAVs' centroid
    route: np.ndarray  # (W, 3) m, waypoints flown before the target
    route_count: np.ndarray  # (1,) int64, waypoints in ``route``
    route_index: np.ndarray  # (1,) int64, the waypoint flown to now (count: the target)
    best_distance: np.ndarray  # (1,) m, closest the centroid came to the current goal
    since_progress: np.ndarray  # (1,) int64, control steps since it last came closer
    stalls: np.ndarray  # (1,) int64, stalls noticed
    replan: np.ndarray  # (1,) bool, a stall asks for a route (see plan.routing)
    soft: np.ndarray  # (n + 1,) scratch of the footprint's support function
    goal: np.ndarray  # (3,) m, the point flown to now (a waypoint, or the target)
    centroid_grad: np.ndarray  # (3,) scratch: the gradient's centroid part
    cost: np.ndarray  # (5,) J1 (N^2, estimated tensions), J2 and its spacing, obstacle and
    # target parts (m^2/s)


ROUTE_CAPACITY = 64  # waypoints a route may add to the given ones


def make_planner_state(n: int, waypoints=()) -> PlannerState:
    """A planner that has not started (it starts from the reference it takes over), with
    the ``waypoints`` (k, 3) m to fly in order before the target."""
    f = np.zeros
    given = np.asarray(waypoints, dtype=float).reshape(-1, 3)
    route = f((len(given) + ROUTE_CAPACITY, 3))
    route[: len(given)] = given
    return PlannerState(
        started=np.zeros(1, dtype=np.bool_),
        steps=np.zeros(1, dtype=np.int64),
        pos=f((n, 3)),
        vel=f((n, 3)),
        acc=f((n, 3)),
        jerk=f((n, 3)),
        grad=f((n, 3)),
        grad_prev=f((n, 3)),
        direction=f((n, 3)),
        force1=f((n, 3)),
        sharing=f((n, 2)),
        tension_f=f((n, 3)),
        tension_f_rate=f((n, 3)),
        payload_est=f(3),
        payload_offset=f(2),
        route=route,
        route_count=np.array([len(given)], dtype=np.int64),
        route_index=np.zeros(1, dtype=np.int64),
        best_distance=np.full(1, np.inf),
        since_progress=np.zeros(1, dtype=np.int64),
        stalls=np.zeros(1, dtype=np.int64),
        replan=np.zeros(1, dtype=np.bool_),
        soft=f(n + 1),
        goal=f(3),
        centroid_grad=f(3),
        cost=f(len(PLANNER_COST_TERMS)),
    )


@inline_kernel
def _level_imbalance(pp, ps, i, imbalance, imbalance_rate, slack, mean):
    """Keeping level: the imbalance (N) F1 acts on for UAV i, and its rate (N/s), are the
    part of ``mean - Gamma_i`` that changed over the last ``level_time`` (a first-order
    high-pass, whose low-passed part is ps.sharing[i, 1]), so F1 yields to the payload's
    swing and no longer evens the steady shares; a slack cable (``slack``) still gets the
    whole ``mean``, which creeps it taut."""
    if ps.steps[0] == 0:
        ps.sharing[i, 1] = imbalance
    else:
        gain = min(pp.dt * pp.plan_every / pp.level_time, 1.0)
        ps.sharing[i, 1] += gain * (imbalance - ps.sharing[i, 1])
    if slack:
        return mean, 0.0
    fast = imbalance - ps.sharing[i, 1]
    return fast, imbalance_rate - fast / pp.level_time


@inline_kernel
def _tension_sharing(pp, tension_est, tension_rate_est, ps):
    """F1 (into ps.force1), the directions u_i and J1 of the estimated tensions; leaves the
    rate of each F1 magnitude (zero while capped) in ps.sharing[:, 0]. Keeping level, F1 acts
    on the imbalances' changes (:func:`_level_imbalance`)."""
    n = tension_est.shape[0]
    mean = 0.0
    for i in range(n):
        t = tension_est[i]
        mean += math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
    mean /= n
    lift = pp.slack_blend * mean
    mean_rate = 0.0
    for i in range(n):
        ux, uy, uz = cable_direction(tension_est[i], lift)
        ps.direction[i, 0] = ux
        ps.direction[i, 1] = uy
        ps.direction[i, 2] = uz
        r = tension_rate_est[i]
        rate = ux * r[0] + uy * r[1] + uz * r[2]  # Gamma_i', direction held
        ps.sharing[i, 0] = rate
        mean_rate += rate
    mean_rate /= n
    j1 = 0.0
    for i in range(n):
        t = tension_est[i]
        gamma = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        j1 += (gamma - mean) * (gamma - mean)
        kappa = share_scale(pp, i, mean)
        imbalance = mean - gamma
        imbalance_rate = mean_rate - ps.sharing[i, 0]
        if pp.level_time > 0.0:
            imbalance, imbalance_rate = _level_imbalance(
                pp, ps, i, imbalance, imbalance_rate, gamma < pp.taut_floor, mean
            )
        raw = pp.sign * kappa * imbalance
        share = capped_share(pp, raw, gamma, mean)
        for a in range(3):
            ps.force1[i, a] = share * ps.direction[i, a]
        rate = pp.sign * kappa * imbalance_rate
        ps.sharing[i, 0] = rate if share == raw else 0.0
    ps.cost[COST_J1] = j1


@inline_kernel
def _filter_tensions(pp, tension_est, tension_rate_est, ps, first, period):
    """Low-pass the tension estimates into ps.tension_f (rate: the filter output's own
    derivative), or copy them with the observer's rates when the filter is off."""
    tau = pp.tension_filter
    for i in range(tension_est.shape[0]):
        for a in range(3):
            raw = tension_est[i, a]
            if tau <= 0.0:
                ps.tension_f[i, a] = raw
                ps.tension_f_rate[i, a] = tension_rate_est[i, a]
                continue
            if first:
                ps.tension_f[i, a] = raw
            else:
                ps.tension_f[i, a] += min(period / tau, 1.0) * (raw - ps.tension_f[i, a])
            ps.tension_f_rate[i, a] = (raw - ps.tension_f[i, a]) / tau


@inline_kernel
def _update_payload_offset(pp, obs, ps):
    """Re-estimate the payload from the filtered tensions and keep its xy offset from the
    observed centroid (held while no cable carries enough to say where it is)."""
    n = obs.uav_pos.shape[0]
    weight = estimate_payload(obs.uav_pos, ps.tension_f, pp.route_clearance, ps.payload_est)
    if weight <= n * pp.taut_floor:
        return
    ox = ps.payload_est[0]
    oy = ps.payload_est[1]
    for i in range(n):
        ox -= obs.uav_pos[i, 0] / n
        oy -= obs.uav_pos[i, 1] / n
    reach = math.sqrt(ox * ox + oy * oy)
    scale = 1.0 if reach <= 2.0 * pp.route_clearance else 2.0 * pp.route_clearance / reach
    ps.payload_offset[0] = scale * ox
    ps.payload_offset[1] = scale * oy


def planner_report(ps: PlannerState) -> PlannerReport:
    """The planner's report: views of its state (the step writes them there)."""
    return PlannerReport(ps.cost, ps.payload_est, ps.route_index, ps.stalls)


@inline_kernel
def static_scene(obstacle_velocity):
    """True when no cylinder moves: a route made now holds for the whole flight."""
    for k in range(obstacle_velocity.shape[0]):
        if obstacle_velocity[k, 0] != 0.0 or obstacle_velocity[k, 1] != 0.0:
            return False
    return True


@kernel
def plan_step(pp, ps, signals):
    """One control step of the planner for the whole team (the
    :class:`~tetherlift.plugins.Planner` step; ``signals`` a
    :class:`~tetherlift.contracts.PlannerSignals`).

    Reads the observation (UAV positions, obstacles, target) and the estimated tensions
    ``est`` only. On its first call it starts from ``ref`` (the desired positions it takes
    over, at rest). Writes the desired state of this step into ``ref`` (pos, vel, acc, jerk)
    and then integrates it one step. ``report`` is :func:`planner_report` of ``ps`` (written
    through the state). Returns REPLAN when it needs a route (ahead on its first step, or
    after a stall: the host routes, see :mod:`tetherlift.plan.routing`), else 0.
    """
    obs, ref = signals.obs, signals.ref
    tension_est, tension_rate_est = signals.est.tension, signals.est.tension_rate
    n = ps.pos.shape[0]
    if not ps.started[0]:
        for i in range(n):
            for a in range(3):
                ps.pos[i, a] = ref.pos[i, a]
                ps.vel[i, a] = 0.0
        ps.started[0] = True
        ps.steps[0] = 0
        ps.replan[0] = pp.route_ahead and static_scene(obs.obstacle_velocity)
    if ps.steps[0] % pp.plan_every == 0:
        period = pp.dt * pp.plan_every
        first = ps.steps[0] == 0
        for i in range(n):
            for a in range(3):
                ps.grad_prev[i, a] = ps.grad[i, a]
        _filter_tensions(pp, tension_est, tension_rate_est, ps, first, period)
        _update_payload_offset(pp, obs, ps)
        goal = ps.goal
        current_goal(ps, obs.target, goal)
        watch_progress(pp, ps, goal)
        current_goal(ps, obs.target, goal)
        ps.cost[COST_J2] = cost_gradient(
            pp,
            ps.pos,
            obs.obstacle_center,
            obs.obstacle_velocity,
            obs.obstacle_radius,
            goal,
            ps.payload_offset,
            ps.grad,
            ps.centroid_grad,
            ps.soft,
            ps.cost[COST_J2_PARTS:],
        )
        extra = separation_guard(pp, ps.pos, obs.uav_pos, ps.grad)
        extra += payload_inside_term(pp, ps.pos, ps.payload_offset, ps.grad)
        extra += level_term(pp, ps.pos, ps.grad)
        ps.cost[COST_J2] += extra
        ps.cost[COST_J2_PARTS] += extra  # a spacing term
        _tension_sharing(pp, ps.tension_f, ps.tension_f_rate, ps)
        for i in range(n):
            share_rate = ps.sharing[i, 0]
            for a in range(3):
                f2 = -pp.k3 * (ps.vel[i, a] + ps.grad[i, a])
                acc = pp.k1 * (ps.force1[i, a] + f2) - pp.k2 * ps.vel[i, a]
                grad_rate = 0.0 if first else (ps.grad[i, a] - ps.grad_prev[i, a]) / period
                f2_rate = -pp.k3 * (acc + grad_rate)
                ps.jerk[i, a] = pp.k1 * (share_rate * ps.direction[i, a] + f2_rate) - pp.k2 * acc
                ps.acc[i, a] = acc
            limit_motion(pp, ps.vel[i], ps.acc[i], ps.jerk[i])
    for i in range(n):
        publish_and_integrate(pp, ps.pos, ps.vel, ps.acc, ps.jerk, ref, i)
    ps.steps[0] += 1
    return STATUS_REPLAN if ps.replan[0] else 0


class FormationPlanner:
    """The paper's planner (tension balance), a :class:`~tetherlift.plugins.Planner`.

    Parameters
    ----------
    team : :class:`~tetherlift.vehicles.UavTeam`, the UAVs' own airframes (body radii,
        masses and thrust limits set the derived defaults).
    start_positions : (n, 3) m, where the desired formation starts (at rest).
    gains : :class:`PlannerGains` (``None`` fields derived from the team).
    dt : s, the control step.
    waypoints : (k, 3) m, points to fly through in order before the observation's target.

    Notes
    -----
    ``update(observation, tension_est, tension_rate_est)`` returns the
    :class:`~tetherlift.contracts.ReferenceArrays` for this step. It reads an
    :class:`~tetherlift.observation.Observation` (UAV positions, obstacles and target) and the
    estimated tensions, nothing else. ``notices`` lists what the set-up adapted; ``gains``
    holds every number it flies with.
    """

    step = staticmethod(plan_step)

    def __init__(
        self, team, start_positions, gains: PlannerGains | None = None, dt=1e-3, waypoints=()
    ):
        start = np.asarray(start_positions, dtype=float)
        setup = make_planner_params(PlannerGains() if gains is None else gains, team, start, dt)
        self.gains, self.params, self.notices = setup
        self.n = start.shape[0]
        self.state = make_planner_state(self.n, waypoints)
        self.report = planner_report(self.state)
        self.reference = ReferenceArrays(
            start.copy(),
            np.zeros_like(start),
            np.zeros_like(start),
            np.zeros_like(start),
            np.zeros(self.n),
        )

    @classmethod
    def from_context(cls, context, gains: PlannerGains | None = None) -> FormationPlanner:
        """Built from a :class:`~tetherlift.plugins.PlannerContext`."""
        return cls(context.team, context.start, gains, context.dt, context.waypoints)

    def replan(self, observation) -> None:
        """Route around the cylinders the packed ``observation`` shows (ahead on the first
        step, or after a stall)."""
        reroute(self.params, self.state, observation)

    def waypoints_flown(self) -> list[list[float]]:
        """The waypoints flown before the target, m: the given ones and the routed ones."""
        return self.state.route[: int(self.state.route_count[0])].tolist()

    def update(self, observation: Observation, tension_est, tension_rate_est) -> ReferenceArrays:
        """The desired state of every UAV for this step."""
        if not isinstance(observation, Observation):
            raise TypeError(
                "FormationPlanner.update reads an Observation (what the team can know), got "
                f"{type(observation).__name__}"
            )
        est = EstimateArrays(
            np.ascontiguousarray(tension_est, dtype=float).reshape(self.n, 3),
            np.ascontiguousarray(tension_rate_est, dtype=float).reshape(self.n, 3),
        )
        packed = observation.pack()
        signals = PlannerSignals(packed, est, self.reference, self.report)
        if plan_step(self.params, self.state, signals) == STATUS_REPLAN:
            self.replan(packed)
        return self.reference
