"""The paper's stated future work: each UAV plans for itself from what its neighbours send.

Every UAV integrates its own row of the admittance model (5) of :mod:`tetherlift.plan.planner`
with what it knows:

* **Communication graph**: ``ring`` (each UAV talks to the two next to it in the start's
  angular order) or ``k-nearest`` (its k nearest at the start, both ways). Every
  ``period_s`` each UAV broadcasts a message to its neighbours; a message arrives
  ``delay_s`` later (whole rounds), or never, with probability ``drop_rate`` per link and round
  (a deterministic hash of the seed, the round and the link: runs repeat exactly).
* **Positions by gossip**: a message carries the sender's view of every UAV's desired
  position with its age; the receiver keeps the freshest of each. UAV i evaluates J2 of (3) on
  its own view (its own row always current) and flies its own row of -grad J2; the team's
  terms use the centroid of its view. Its footprint is the UAVs alone (no payload estimate:
  that needs every UAV's tension).
* **Average tension by consensus**: F1_i of (7) needs Gamma_ave. By default
  (``consensus: gossip``) the messages carry the tension magnitudes the sender knows, with
  their ages, like the positions, and UAV i averages the freshest it has (its own current):
  every UAV converges to the same values, stale by the delay, whatever the losses. With
  ``consensus: dynamic`` UAV i keeps an estimate x_i instead, updated each round by dynamic
  average consensus,
  ``x_i += (Gamma_i - Gamma_i,prev) + eps sum_j (x_j - x_i)`` over the messages it received,
  both x as sent in the round the message left (so a delayed exchange still moves as much
  into x_i as out of x_j), which tracks the average of the time-varying Gamma_i on a
  connected graph (``eps`` within the stable range for the delay, :func:`stable_gain`). A
  link loses a round's messages in both directions together: the sum of the x_i, and so
  their average, is kept. Inside the loop it is fragile: F1 drives Gamma_i towards x_i and
  the change flows back into x_i, so with delays (which force a small eps) the estimates can
  drift apart; gossip has no such feedback.

Like the central planner, F1 acts on tensions low-passed over ``tension_filter_s`` and is
capped; there is no jerk feed-forward and no routing around traps (``stalls`` stays 0).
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
    PlannerReport,
)
from tetherlift.errors import ConfigError
from tetherlift.jit import kernel
from tetherlift.plan.admittance import (
    cable_direction,
    capped_share,
    limit_motion,
    publish_and_integrate,
    share_scale,
)
from tetherlift.plan.cost import cost_gradient
from tetherlift.plan.formation import start_ring
from tetherlift.plan.gains import PlannerGains, make_planner_params

GRAPHS = ("ring", "k-nearest")
CONSENSUS = ("gossip", "dynamic")


class DecentralizedParams(NamedTuple):
    inner: tuple  # PlannerParams of the same team (gains, bands, potentials)
    neighbours: np.ndarray  # (n, n) bool, j sends to i
    period: int  # control steps per communication round
    delay_rounds: int  # rounds a message takes
    drop_rate: float  # probability a message is lost on a link
    seed: int
    consensus_gain: float  # eps (dynamic consensus)
    gossip: bool  # average the gossiped tensions (True) or run dynamic average consensus


class DecentralizedState(NamedTuple):
    started: np.ndarray  # (1,) bool
    steps: np.ndarray  # (1,) int64
    pos: np.ndarray  # (n, 3) m, each UAV's own desired position
    vel: np.ndarray  # (n, 3) m/s
    acc: np.ndarray  # (n, 3) m/s^2
    jerk: np.ndarray  # (n, 3) m/s^3, zero: no feed-forward
    views: np.ndarray  # (n, n, 3) m, UAV i's view of every desired position
    stamp: np.ndarray  # (n, n) int64, the round each entry of the view was sent in
    view_gamma: np.ndarray  # (n, n) N, UAV i's view of every tension magnitude (gossip)
    average: np.ndarray  # (n,) N, each UAV's estimate of the average tension
    gamma_prev: np.ndarray  # (n,) N, its own tension at the last round
    tension_f: np.ndarray  # (n, 3) N, low-passed estimates
    sent_views: np.ndarray  # (D, n, n, 3) m, the views sent in the last D rounds
    sent_stamp: np.ndarray  # (D, n, n) int64
    sent_gamma: np.ndarray  # (D, n, n) N, the tension views sent
    sent_average: np.ndarray  # (D, n) N
    gamma: np.ndarray  # (n,) N, scratch: the filtered tension magnitudes
    grad: np.ndarray  # (n, 3) scratch
    acc3: np.ndarray  # (3,) scratch
    soft: np.ndarray  # (n + 1,) scratch
    no_payload: np.ndarray  # (2,) zeros: the footprint without a payload estimate
    cost: np.ndarray  # (5,) the report (J1 of the estimates, J2 of UAV 0's view)
    payload_est: np.ndarray  # (3,) zeros
    route_index: np.ndarray  # (1,)
    stalls: np.ndarray  # (1,)


MODULUS = 2147483647  # 2^31 - 1, the Park-Miller generator's


@kernel
def _uniform(seed, round_, i, j):
    """A number in [0, 1) from (seed, round, link): three Park-Miller steps on a mix of them
    (every product stays below 2^63)."""
    x = (seed * 1000003 + round_ * 7919 + i * 104729 + j * 1299709) % MODULUS
    for _ in range(3):
        x = (48271 * max(x, 1)) % MODULUS
    return x / MODULUS


@kernel
def _communicate(dp, ds, round_, gamma):
    """One round: broadcast, then receive what was sent ``delay_rounds`` ago."""
    n = ds.pos.shape[0]
    slots = ds.sent_views.shape[0]
    slot = round_ % slots
    for i in range(n):  # dynamic consensus: follow the change of the own tension
        ds.average[i] += gamma[i] - ds.gamma_prev[i]
        ds.gamma_prev[i] = gamma[i]
    for j in range(n):
        ds.sent_average[slot, j] = ds.average[j]
        for k in range(n):
            ds.sent_stamp[slot, j, k] = ds.stamp[j, k]
            ds.sent_gamma[slot, j, k] = ds.view_gamma[j, k]
            for a in range(3):
                ds.sent_views[slot, j, k, a] = ds.views[j, k, a]
    if round_ < dp.delay_rounds:
        return
    arrived = (round_ - dp.delay_rounds) % slots
    for i in range(n):
        pull = 0.0
        for j in range(n):
            lost = _uniform(dp.seed, round_, min(i, j), max(i, j)) < dp.drop_rate
            if not dp.neighbours[i, j] or lost:
                continue
            pull += ds.sent_average[arrived, j] - ds.sent_average[arrived, i]
            for k in range(n):
                if k != i and ds.sent_stamp[arrived, j, k] > ds.stamp[i, k]:
                    ds.stamp[i, k] = ds.sent_stamp[arrived, j, k]
                    ds.view_gamma[i, k] = ds.sent_gamma[arrived, j, k]
                    for a in range(3):
                        ds.views[i, k, a] = ds.sent_views[arrived, j, k, a]
        if not dp.gossip:
            ds.average[i] += dp.consensus_gain * pull


@kernel
def decentralized_step(dp, ds, signals):
    """One control step of every UAV's own planner (the :class:`~tetherlift.plugins.Planner`
    step; ``signals.report`` is a view of ``ds``). Returns 0: it never asks for a route."""
    obs, est, ref = signals.obs, signals.est, signals.ref
    pp = dp.inner
    n = ds.pos.shape[0]
    if not ds.started[0]:
        for i in range(n):
            for a in range(3):
                ds.pos[i, a] = ref.pos[i, a]
                ds.vel[i, a] = 0.0
                ds.tension_f[i, a] = est.tension[i, a]
                for k in range(n):
                    ds.views[k, i, a] = ref.pos[i, a]  # the start formation is shared
        ds.started[0] = True
    tau = pp.tension_filter
    blend = 1.0 if tau <= 0.0 else min(pp.dt / tau, 1.0)
    mean = 0.0
    j1 = 0.0
    for i in range(n):
        for a in range(3):
            ds.tension_f[i, a] += blend * (est.tension[i, a] - ds.tension_f[i, a])
    _norms(ds.tension_f, ds.gamma)
    if ds.steps[0] == 0:
        for i in range(n):
            ds.average[i] = ds.gamma[i]
            ds.gamma_prev[i] = ds.gamma[i]
            for k in range(n):
                ds.view_gamma[k, i] = ds.gamma[i]
    if ds.steps[0] % dp.period == 0:
        round_ = ds.steps[0] // dp.period
        for i in range(n):
            ds.stamp[i, i] = round_
            ds.view_gamma[i, i] = ds.gamma[i]
            for a in range(3):
                ds.views[i, i, a] = ds.pos[i, a]
        _communicate(dp, ds, round_, ds.gamma)
    if dp.gossip:
        for i in range(n):
            ds.view_gamma[i, i] = ds.gamma[i]
            total = 0.0
            for k in range(n):
                total += ds.view_gamma[i, k]
            ds.average[i] = total / n
    for i in range(n):
        t = ds.tension_f[i]
        mean += math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) / n
    for i in range(n):
        for a in range(3):
            ds.views[i, i, a] = ds.pos[i, a]
        j2 = cost_gradient(
            pp,
            ds.views[i],
            obs.obstacle_center,
            obs.obstacle_velocity,
            obs.obstacle_radius,
            obs.target,
            ds.no_payload,
            ds.grad,
            ds.acc3,
            ds.soft,
            ds.cost[COST_J2_PARTS:],
        )
        if i == 0:
            ds.cost[COST_J2] = j2
        t = ds.tension_f[i]
        g = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        j1 += (g - mean) * (g - mean)
        ux, uy, uz = cable_direction(t, pp.slack_blend * ds.average[i])
        raw = pp.sign * share_scale(pp, i, ds.average[i]) * (ds.average[i] - g)
        share = capped_share(pp, raw, g, ds.average[i])
        f1 = (share * ux, share * uy, share * uz)
        for a in range(3):
            f2 = -pp.k3 * (ds.vel[i, a] + ds.grad[i, a])
            ds.acc[i, a] = pp.k1 * (f1[a] + f2) - pp.k2 * ds.vel[i, a]
            ds.jerk[i, a] = 0.0
        limit_motion(pp, ds.vel[i], ds.acc[i], ds.jerk[i])
    ds.cost[COST_J1] = j1
    for i in range(n):
        publish_and_integrate(pp, ds.pos, ds.vel, ds.acc, ds.jerk, ref, i)
    ds.steps[0] += 1
    return 0


@kernel
def _norms(vectors, out):
    """|vectors[i]| into out[i] (n,) and return out."""
    for i in range(vectors.shape[0]):
        v = vectors[i]
        out[i] = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return out


def stable_gain(degree: int, delay_rounds: int) -> float:
    """Half the largest consensus gain that is stable with this delay: ``x(t+1) = x(t) -
    eps L x(t - d)`` is stable for ``eps lambda_max(L) < 2 sin(pi / (2 (2 d + 1)))``, and
    ``lambda_max <= 2 x degree``."""
    return math.sin(math.pi / (2.0 * (2 * delay_rounds + 1))) / (2.0 * max(degree, 1))


def communication_graph(start: np.ndarray, graph: str, k: int) -> np.ndarray:
    """(n, n) bool neighbours: ``ring`` in the start's angular order, or each UAV's ``k``
    nearest at the start (made symmetric)."""
    n = start.shape[0]
    links = np.zeros((n, n), dtype=bool)
    if graph == "ring":
        nxt, _ = start_ring(start)
        for i in range(n):
            links[i, nxt[i]] = links[nxt[i], i] = True
    else:
        d = np.linalg.norm(start[:, None, :2] - start[None, :, :2], axis=2)
        np.fill_diagonal(d, np.inf)
        for i in range(n):
            for j in np.argsort(d[i])[: min(k, n - 1)]:
                links[i, j] = links[j, i] = True
    return links


class DecentralizedPlanner:
    """Every UAV its own planner, a :class:`~tetherlift.plugins.Planner`.

    Parameters
    ----------
    context : :class:`~tetherlift.plugins.PlannerContext`.
    graph : ``"ring"`` or ``"k-nearest"``; ``k`` : neighbours per UAV for k-nearest.
    period_s : s between communication rounds; ``delay_s`` : s a message takes (rounded up to
        whole rounds); ``drop_rate`` : probability a message is lost; ``seed`` : of the losses.
    consensus_gain : eps of the consensus (default: :func:`stable_gain` for the graph and the
        delay).
    gains : :class:`~tetherlift.plan.gains.PlannerGains` of every UAV's law.
    """

    step = staticmethod(decentralized_step)

    def __init__(
        self,
        context,
        graph: str = "ring",
        k: int = 2,
        period_s: float = 0.02,
        delay_s: float = 0.0,
        drop_rate: float = 0.0,
        seed: int = 0,
        consensus: str = "gossip",
        consensus_gain: float | None = None,
        gains: PlannerGains | None = None,
    ):
        if consensus not in CONSENSUS:
            raise ConfigError(
                f"planner.consensus: must be one of {', '.join(CONSENSUS)}, got {consensus!r}"
            )
        if graph not in GRAPHS:
            raise ConfigError(f"planner.graph: must be one of {', '.join(GRAPHS)}, got {graph!r}")
        setup = make_planner_params(
            gains or PlannerGains(), context.team, context.start, context.dt
        )
        self.gains, self.notices = setup.gains, list(setup.notices)
        n = context.start.shape[0]
        links = communication_graph(np.asarray(context.start, dtype=float), graph, k)
        degree = int(links.sum(axis=1).max())
        period = max(1, round(period_s / context.dt))
        delay_rounds = math.ceil(round(delay_s / context.dt) / period)
        eps = stable_gain(degree, delay_rounds) if consensus_gain is None else consensus_gain
        self.params = DecentralizedParams(
            setup.params,
            links,
            period,
            delay_rounds,
            float(drop_rate),
            int(seed),
            float(eps),
            consensus == "gossip",
        )
        slots = delay_rounds + 1
        f = np.zeros
        self.state = DecentralizedState(
            started=np.zeros(1, dtype=np.bool_),
            steps=np.zeros(1, dtype=np.int64),
            pos=f((n, 3)),
            vel=f((n, 3)),
            acc=f((n, 3)),
            jerk=f((n, 3)),
            views=f((n, n, 3)),
            stamp=np.zeros((n, n), dtype=np.int64),
            view_gamma=f((n, n)),
            average=f(n),
            gamma_prev=f(n),
            tension_f=f((n, 3)),
            sent_views=f((slots, n, n, 3)),
            sent_stamp=np.zeros((slots, n, n), dtype=np.int64),
            sent_gamma=f((slots, n, n)),
            sent_average=f((slots, n)),
            gamma=f(n),
            grad=f((n, 3)),
            acc3=f(3),
            soft=f(n + 1),
            no_payload=f(2),
            cost=f(len(PLANNER_COST_TERMS)),
            payload_est=f(3),
            route_index=np.zeros(1, dtype=np.int64),
            stalls=np.zeros(1, dtype=np.int64),
        )
        ds = self.state
        self.report = PlannerReport(ds.cost, ds.payload_est, ds.route_index, ds.stalls)

    def replan(self, observation) -> None:
        """Never asked: this planner does not route."""

    def waypoints_flown(self) -> list[list[float]]:
        """None: it flies straight to the target."""
        return []
