"""Gains of the formation planner, the defaults it derives from the team, and their packing
for the compiled kernels.

k1, k2, k3 and c default to the paper's Section V. Every other length, speed, acceleration and
rate left at ``None`` is derived from what the team knows at the start (:class:`TeamScale`):
its own formation (the radius R of the start formation about its centroid), body radius and
thrust limit, never the payload or the cables. The scaling is Froude's: a cable-suspended
load swings with a time scale sqrt(L / g), and the team's size stands in for the unknown
cable length L, so speeds scale as sqrt(g R) and lengths as R:

======================  ===========================================  ==================
field                   default                                      paper team (R 6.9 m)
======================  ===========================================  ==================
approach_speed_m_s      0.18 sqrt(g R) (cruise speed)                1.48 m/s
max_speed_m_s           2 x cruise                                   2.96 m/s
max_accel_m_s2          min(0.15 g, 0.25 (thrust/weight - 1) g)      1.47 m/s^2
                        keeping level: 0.05 g in place of 0.15 g     0.49 m/s^2
target_knee_m           0.5 R                                        3.5 m
obstacle_range_m        0.45 R, at least 2 body radii                3.1 m
team_obstacle_range_m   footprint form: obstacle_range_m             3.1 m
                        centroid form: that plus the reach           12.0 m
obstacle_push_m_s       25 x cruise                                  37 m/s
spacing_push_m_s        25 x cruise                                  37 m/s
spacing_spring_per_s    8 x cruise / R                               1.7 1/s
share_speed_m_s         cruise / 3                                   0.49 m/s
obstacle_horizon_s      R / cruise                                   4.7 s
waypoint_radius_m       0.5 R                                        3.5 m
stall_window_s          4 R / cruise, at least 4 s                   18.7 s
level_tolerance_m       0.03 R (read with ``keep_level``)            0.21 m
level_time_s            R / cruise (read with ``keep_level``)        4.7 s
======================  ===========================================  ==================

Cruise speed: in steady flight without F1, ``|p_c^d'| = k1 k3 c a / (k2 + k1 k3)`` where a is
the target bowl's gain, so the gain is set from ``approach_speed_m_s``.

Tension sharing (F1, (7)) is in newtons. A UAV whose desired position moves at v feels its
cable's tension change at about ``m w^2 v`` per second, w^2 the stiffness per unit mass of its
position loop (about C_p R_p, 1/s^2), so the sharing loop's rate is ``w^2 m v / dGamma``: a
fixed gain in m/s per newton is a thousand times faster on a 25 kg airframe than on a 40 g
one, and the heavy team's cables snap between slack and taut. By default F1 is therefore
scaled per UAV by ``kappa_i = share_gain (k2 + k1 k3) / (k1 m_i g)``: an imbalance of one UAV
weight asks ``share_gain_m_s`` (3.3 m/s, which is the printed law, kappa = 1, on the paper's
4 kg UAVs), and the loop's rate, ``w^2 share_gain / g``, is the same at every scale. Where
the cables carry more than a UAV weighs (mean estimated tension Gamma_ave > m_i g), kappa_i
divides by Gamma_ave instead: the payload's swing then drives the tensions, and on the weight
alone the loop pumped it (a 3-UAV team, each cable 1.5 UAV weights, never settled).
``share_scale`` fixes kappa instead (1 is (7) as printed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import NamedTuple

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.plan.formation import spacing_bands, start_ring
from tetherlift.validation import as_array, require_non_negative, require_positive
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam, formation_radius_m

FROUDE = 0.18  # cruise speed / sqrt(g R)
MAX_ACCEL_G = 0.15  # default acceleration limit, in g
LEVEL_ACCEL_G = 0.05  # keeping level (a step of a tilts the swing's gravity by atan(a / g),
# which a swing overshoots up to twice: 5.7 degrees at 0.05 g)
TAUT_FLOOR_WEIGHT = 0.05  # a cable carrying less (in UAV weights) says nothing of the payload
SHARE_GAIN_M_S = 3.3  # F1's speed per UAV weight of imbalance: (7) on the paper's 4 kg UAVs
SHAPE_SPRING_FRACTION = 0.01  # the spring towards the start shape, in spacing springs
SWITCHES = ("team_footprint", "route_ahead", "keep_level")  # the gains that are true or false
FOOTPRINT_SOFTNESS = 0.05  # temperature of the footprint's soft support function, in R
HULL_RANGE_FRACTION = 0.5  # the payload-inside spring's range, in start ring inradii
HULL_PUSH = 10.0  # its push where the payload reaches an edge, in cruise speeds
LEVEL_TOLERANCE = 0.03  # the heights' default tolerance in keeping level, in R
GUARD_SHARE = 0.2  # the wall on measured UAV distances, in spacing walls (random seeds 0-199
# pass 190 times at 0.2 and 186 at 1, where lab teams shook; see plan.cost)


@dataclass(frozen=True)
class PlannerGains:
    """Parameters of the planner (``None``: derived from the team, see the module docstring).

    Attributes
    ----------
    k1 : 1/M_d, 1/kg.  k2 : D_d/M_d, 1/s.  k3 : gain of (9), N s/m.  c : team weight of (3).
    tension_sharing_sign : +1 (this package's F1, see :mod:`tetherlift.plan.planner`) or -1
        (as printed).
    slack_blend : eps of the regularised cable direction (dimensionless).
    tension_filter_s : time constant of a first-order low-pass on the estimated tensions
        before F1 and the payload estimate (0: none, F1' then uses the observer's rate).
    approach_speed_m_s : steady cruise speed towards the target (sets V_tar's gain).
    target_knee_m : distance from the target inside which the pull becomes linear (V_tar).
    spacing_min_m, spacing_max_m : the band [d_min, d_max] of UAV distances where V_ij = 0,
        the same for every pair; ``None`` gives each pair its own band around its distance
        in the start formation, ``spacing_min_fraction`` and ``spacing_max_fraction`` of it
        (a lower edge that would not clear the bodies is moved up, and said in the notices).
    spacing_push_m_s : |grad| of the inner wall of V_ij halfway between contact and d_min, m/s.
    spacing_spring_per_s : stiffness of V_ij beyond d_max (|grad| per metre of stretch), 1/s.
    obstacle_range_m : clearance at which V_obs activates, m.
    team_obstacle_range_m : clearance at which the team's V_obs (the c-weighted term of (3))
        activates, m. By default ``obstacle_range_m`` for the footprint form, whose clearance
        already counts the formation's extent; for the centroid form, ``obstacle_range_m``
        plus the start formation's reach (its farthest UAV from the centroid), so that, as
        with the footprint, the term sees a cylinder that comes within ``obstacle_range_m``
        of the formation's edge. With a range below the formation's half-width, a slim
        cylinder gets between the UAVs before the printed (3) sees it, whatever c is
        (``tetherlift fig4``).
    obstacle_push_m_s : |grad V_obs| at half that clearance, m/s.
    obstacle_horizon_s : a moving cylinder is avoided as the path it sweeps over this time.
    share_speed_m_s : the largest steady speed F1 alone may ask of a UAV. ``0``: no cap.
    share_gain_m_s : the steady speed F1 asks for an imbalance of one UAV weight (3.3 m/s by
        default, see the module docstring).
    share_scale : a fixed scale of F1 (1: the printed (7) in newtons; 0: no F1, the
        ``position-only`` planner) instead of ``share_gain_m_s``.
    max_speed_m_s, max_accel_m_s2 : limits on |p_i^d'| and |p_i^d''|.
    waypoint_radius_m : an intermediate waypoint counts as passed within this distance.
    stall_window_s : the team has stalled when its distance to the current waypoint has not
        fallen by a tenth of R for this long; it then routes around the cylinders it knows.
    plan_every : planning period in control steps (1: every step).
    team_footprint : the team's obstacle term acts on the footprint of the UAVs and the
        estimated payload (``True``), or on the centroid's clearance alone, as printed in (3)
        (``False``; the paper's J2, for comparison: see ``tetherlift fig4``).
    route_ahead : when no cylinder moves, the planner routes on its first step around the
        cylinders that the team, grown by its footprint, could not pass on the straight line
        to its first goal (``True``; a route through moving cylinders would be stale as soon
        as made, and the potentials see their velocities), or leaves them to the potentials
        until it stalls (``False``).
    keep_level : keep a rigid payload near the attitude it was lifted at, from what the team
        has: each UAV's height in the formation (above the formation's mean) stays within
        ``level_tolerance_m`` of the start's (a spring beyond it,
        :func:`tetherlift.plan.cost.level_term`), F1 damps the swing instead of evening the
        steady tensions (``level_time_s``), and the acceleration limit defaults to 0.05 g.
        ``False``: the paper's planner. The team-wide planner's alone (not the
        decentralized one's).
    level_tolerance_m : the height change left free; one more of it holds F1 at its cap.
    level_time_s : keeping level, F1 acts on the change of each cable's imbalance over about
        this time (a high-pass), so that it damps the payload's swing without evening the
        steady shares, which would tilt a rigid payload whose cables are tied unevenly; a
        slack cable still creeps taut (:func:`tetherlift.plan.planner._level_imbalance`).
    """

    k1: float = 1.4
    k2: float = 15.0
    k3: float = 1.0
    c: float = 0.5
    tension_sharing_sign: int = 1
    slack_blend: float = 0.05
    tension_filter_s: float = 0.1
    approach_speed_m_s: float | None = None
    target_knee_m: float | None = None
    spacing_min_m: float | None = None
    spacing_max_m: float | None = None
    spacing_min_fraction: float = 0.5
    spacing_max_fraction: float = 1.25
    spacing_push_m_s: float | None = None
    spacing_spring_per_s: float | None = None
    obstacle_range_m: float | None = None
    team_obstacle_range_m: float | None = None
    obstacle_push_m_s: float | None = None
    obstacle_horizon_s: float | None = None
    share_speed_m_s: float | None = None
    share_gain_m_s: float | None = None
    share_scale: float | None = None
    max_speed_m_s: float | None = None
    max_accel_m_s2: float | None = None
    waypoint_radius_m: float | None = None
    stall_window_s: float | None = None
    plan_every: int = 1
    team_footprint: bool = True
    route_ahead: bool = True
    keep_level: bool = False
    level_tolerance_m: float | None = None
    level_time_s: float | None = None

    def __post_init__(self) -> None:
        for name in SWITCHES:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"planner.{name}: must be true or false, got {getattr(self, name)!r}"
                )
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None or f.name in SWITCHES:
                continue
            field = f"planner.{f.name}"
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"{field}: must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ConfigError(f"{field}: must be finite, got {value!r}")
        for name in (
            "k1",
            "k2",
            "k3",
            "approach_speed_m_s",
            "target_knee_m",
            "spacing_push_m_s",
            "spacing_spring_per_s",
            "obstacle_range_m",
            "team_obstacle_range_m",
            "obstacle_push_m_s",
            "share_gain_m_s",
            "max_speed_m_s",
            "max_accel_m_s2",
            "waypoint_radius_m",
            "stall_window_s",
            "level_tolerance_m",
            "level_time_s",
        ):
            if getattr(self, name) is not None:
                field = f"planner.{name}"
                require_positive(field, as_array(field, getattr(self, name), ()))
        for name in ("tension_filter_s", "share_speed_m_s", "obstacle_horizon_s", "share_scale"):
            if getattr(self, name) is not None:
                field = f"planner.{name}"
                require_non_negative(field, as_array(field, getattr(self, name), ()))
        if not 0.0 < self.c < 1.0:
            raise ConfigError(f"planner.c: must be in (0, 1), got {self.c!r}")
        if self.tension_sharing_sign not in (1, -1):
            raise ConfigError(
                f"planner.tension_sharing_sign: must be 1 or -1, got {self.tension_sharing_sign!r}"
            )
        if not 0.0 < self.spacing_min_fraction < 1.0 < self.spacing_max_fraction:
            raise ConfigError(
                "planner.spacing_min_fraction: need 0 < spacing_min_fraction < 1 < "
                f"spacing_max_fraction, got {self.spacing_min_fraction} and "
                f"{self.spacing_max_fraction}"
            )
        if not 0.0 < self.slack_blend < 1.0:
            raise ConfigError(f"planner.slack_blend: must be in (0, 1), got {self.slack_blend!r}")
        if int(self.plan_every) != self.plan_every or self.plan_every < 1:
            raise ConfigError(f"planner.plan_every: must be an integer >= 1, got {self.plan_every}")
        lo, hi = self.spacing_min_m, self.spacing_max_m
        for name, value in (("spacing_min_m", lo), ("spacing_max_m", hi)):
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"planner.{name}: must be > 0 m, got {value!r}")
        if lo is not None and hi is not None and not 0.0 < lo < hi:
            raise ConfigError(
                f"planner.spacing_min_m: must be > 0 and below spacing_max_m ({hi}), got {lo}"
            )

    @property
    def target_gain_m_s(self) -> float:
        """|grad V_tar| far from the target, m/s (from the cruise speed, see the module)."""
        if self.approach_speed_m_s is None:
            raise ValueError("approach_speed_m_s is derived from the team: resolve the gains")
        return (
            self.approach_speed_m_s * (self.k2 + self.k1 * self.k3) / (self.k1 * self.k3 * self.c)
        )


class TeamScale(NamedTuple):
    """What the derived defaults are made of, from the team's own start."""

    radius_m: float  # RMS xy distance of the start formation from its centroid (>= 4 bodies)
    reach_m: float  # the largest xy distance of a UAV from that centroid
    body_radius_m: float  # the largest body radius
    weight_n: float  # the lightest UAV's weight
    thrust_to_weight: float  # the smallest thrust limit over weight


def team_scale(team: UavTeam, start_positions) -> TeamScale:
    """The :class:`TeamScale` of a team starting (at rest) at ``start_positions`` (n, 3) m."""
    body = float(np.max(team.body_radius))
    spread = formation_radius_m(start_positions)
    xy = np.asarray(start_positions, dtype=float).reshape(-1, 3)[:, :2]
    reach = float(np.max(np.linalg.norm(xy - xy.mean(axis=0), axis=1)))
    weight = team.mass * GRAVITY_M_S2
    return TeamScale(
        radius_m=max(spread, 4.0 * body),
        reach_m=reach,
        body_radius_m=body,
        weight_n=float(np.min(weight)),
        thrust_to_weight=float(np.min(team.thrust_max / weight)),
    )


def resolve_gains(gains: PlannerGains, scale: TeamScale) -> PlannerGains:
    """``gains`` with every ``None`` replaced by its default for a team of this scale."""
    radius = scale.radius_m
    cruise = (
        FROUDE * math.sqrt(GRAVITY_M_S2 * radius)
        if gains.approach_speed_m_s is None
        else gains.approach_speed_m_s
    )
    obstacle_range = (
        max(0.45 * radius, 2.0 * scale.body_radius_m)
        if gains.obstacle_range_m is None
        else gains.obstacle_range_m
    )
    derived = {
        "approach_speed_m_s": cruise,
        "max_speed_m_s": 2.0 * cruise,
        "max_accel_m_s2": GRAVITY_M_S2
        * min(
            LEVEL_ACCEL_G if gains.keep_level else MAX_ACCEL_G,
            0.25 * max(scale.thrust_to_weight - 1.0, 0.04),
        ),
        "target_knee_m": 0.5 * radius,
        "obstacle_range_m": obstacle_range,
        "team_obstacle_range_m": obstacle_range + (0.0 if gains.team_footprint else scale.reach_m),
        "obstacle_push_m_s": 25.0 * cruise,
        "spacing_push_m_s": 25.0 * cruise,
        "spacing_spring_per_s": 8.0 * cruise / radius,
        "share_speed_m_s": cruise / 3.0,
        "share_gain_m_s": SHARE_GAIN_M_S,
        "obstacle_horizon_s": radius / cruise,
        "waypoint_radius_m": 0.5 * radius,
        "stall_window_s": max(4.0, 4.0 * radius / cruise),
        "level_tolerance_m": LEVEL_TOLERANCE * radius,
        "level_time_s": radius / cruise,
    }
    return replace(gains, **{k: v for k, v in derived.items() if getattr(gains, k) is None})


class PlannerParams(NamedTuple):
    """The planner's fixed numbers, packed for the kernels (SI units)."""

    dt: float  # s, control step
    plan_every: int
    k1: float
    k2: float
    k3: float
    c: float
    sign: float
    slack_blend: float
    tension_filter: float  # s, 0 for none
    target_gain: float  # m/s
    target_knee: float  # m
    body_radius: np.ndarray  # (n,) m
    spacing_min: np.ndarray  # (n, n) m, lower edge of each pair's band
    spacing_max: np.ndarray  # (n, n) m, upper edge
    spacing_gain: np.ndarray  # (n, n) m^3/s, repulsion gain of each pair's inner wall
    spacing_spring: float  # 1/(m s)
    spacing_rest: np.ndarray  # (n, n) m, each pair's horizontal distance at the start
    spacing_shape: float  # 1/(m s), the weak spring towards it
    obstacle_range: float  # m, each UAV's own V_obs
    obstacle_gain: float  # m^3/s
    team_obstacle_range: float  # m, the team's V_obs (of the footprint or the centroid)
    team_obstacle_gain: float  # m^3/s
    obstacle_horizon: float  # s
    footprint_softness: float  # m, temperature of the footprint's soft support function
    team_footprint: bool  # False: the team term sees the centroid alone (the printed (3))
    route_ahead: bool  # in a static scene, route around the cylinders on the first step
    share_gain: float  # m/s per UAV weight of imbalance, or 0 when share_scale is fixed
    share_scale: float  # dimensionless scale of F1 when fixed
    weight: np.ndarray  # (n,) N, each UAV's weight
    taut_floor: float  # N, tension below which a cable does not locate the payload
    max_share: float  # N, cap on |F1_i|
    max_speed: float  # m/s
    max_accel: float  # m/s^2
    waypoint_radius: float  # m
    stall_window: int  # control steps without progress that make a stall
    stall_progress: float  # m, the progress that resets the stall clock
    route_clearance: float  # m, the radius of the team's footprint for routing
    ring_next: np.ndarray  # (n,) int64, the next UAV counter-clockwise about the start centroid
    level_offset: np.ndarray  # (n,) m, each UAV's height above the start's mean height
    level_spring: float  # 1/s, the level-keeping spring on the heights' change (0: off)
    level_tolerance: float  # m, the change it leaves free
    level_time: float  # s, F1's imbalances are high-passed over this (0: not keeping level)
    hull_range: float  # m, range of the payload-inside spring (0: off)
    hull_gain: float  # 1/s, its spring constant
    guard_share: float  # the separation guard's gain, in spacing walls' gains


def level_spring(g: PlannerGains) -> float:
    """The level-keeping spring, 1/s, of resolved gains ``g``: F1 at its cap (the force that
    asks ``share_speed_m_s``) is held ``level_tolerance_m`` beyond the free band. Without a
    cap, one UAV weight of imbalance is (the force that asks ``share_gain_m_s``)."""
    speed = g.share_speed_m_s if g.share_speed_m_s > 0.0 else g.share_gain_m_s
    return speed * (g.k2 + g.k1 * g.k3) / (g.k1 * g.k3 * g.level_tolerance_m)


def _repulsion_gain(push_m_s: float, range_m):
    """The gain k with |dV/drho| = push at rho = range / 2 (|dV/drho| = 4 k / range^3 there)."""
    return push_m_s * range_m**3 / 4.0


class PlannerSetup(NamedTuple):
    """The planner for one team: its resolved gains, packed numbers and start notices."""

    gains: PlannerGains
    params: PlannerParams
    notices: list[str]


def make_planner_params(
    gains: PlannerGains, team: UavTeam, start_positions, dt: float
) -> PlannerSetup:
    """Resolve and pack the gains for ``team`` starting at ``start_positions`` (n, 3) m."""
    start = as_array("start_positions", start_positions, (team.n, 3))
    scale = team_scale(team, start)
    g = resolve_gains(gains, scale)
    radius = np.asarray(team.body_radius, dtype=float).copy()
    lo, hi, notices = spacing_bands(g, radius, start)
    contact = radius[:, None] + radius[None, :]
    off = ~np.eye(len(radius), dtype=bool)
    if g.k2 * dt * g.plan_every >= 1.0:
        raise ConfigError(
            f"planner.plan_every: k2 x planning period = {g.k2 * dt * g.plan_every:.2f}"
            " must stay below 1 for the admittance model to integrate stably"
        )
    wall = np.where(off, lo - contact, 1.0)
    centred = start[:, :2] - start[:, :2].mean(axis=0)
    ring_next, ring_inradius = start_ring(start)
    hull_range = HULL_RANGE_FRACTION * ring_inradius
    params = PlannerParams(
        dt=float(dt),
        plan_every=int(g.plan_every),
        k1=float(g.k1),
        k2=float(g.k2),
        k3=float(g.k3),
        c=float(g.c),
        sign=float(g.tension_sharing_sign),
        slack_blend=float(g.slack_blend),
        tension_filter=float(g.tension_filter_s),
        target_gain=g.target_gain_m_s,
        target_knee=float(g.target_knee_m),
        body_radius=radius,
        spacing_min=lo,
        spacing_max=hi,
        spacing_gain=_repulsion_gain(g.spacing_push_m_s, wall),
        spacing_spring=float(g.spacing_spring_per_s),
        spacing_rest=np.linalg.norm(start[:, None, :2] - start[None, :, :2], axis=2),
        spacing_shape=SHAPE_SPRING_FRACTION * float(g.spacing_spring_per_s),
        obstacle_range=float(g.obstacle_range_m),
        obstacle_gain=_repulsion_gain(g.obstacle_push_m_s, g.obstacle_range_m),
        team_obstacle_range=float(g.team_obstacle_range_m),
        team_obstacle_gain=_repulsion_gain(g.obstacle_push_m_s, g.team_obstacle_range_m),
        obstacle_horizon=float(g.obstacle_horizon_s),
        footprint_softness=FOOTPRINT_SOFTNESS * scale.radius_m,
        team_footprint=bool(g.team_footprint),
        route_ahead=bool(g.route_ahead),
        share_gain=0.0 if g.share_scale is not None else float(g.share_gain_m_s),
        share_scale=1.0 if g.share_scale is None else float(g.share_scale),
        weight=np.asarray(team.mass, dtype=float) * GRAVITY_M_S2,
        taut_floor=TAUT_FLOOR_WEIGHT * scale.weight_n,
        max_share=math.inf
        if g.share_speed_m_s == 0.0
        else g.share_speed_m_s * (g.k2 + g.k1 * g.k3) / g.k1,
        max_speed=float(g.max_speed_m_s),
        max_accel=float(g.max_accel_m_s2),
        waypoint_radius=float(g.waypoint_radius_m),
        stall_window=max(1, round(g.stall_window_s / dt)),
        stall_progress=0.1 * scale.radius_m,
        route_clearance=float(np.max(np.linalg.norm(centred, axis=1))) + scale.body_radius_m,
        ring_next=ring_next,
        level_offset=start[:, 2] - start[:, 2].mean(),
        level_spring=level_spring(g) if g.keep_level else 0.0,
        level_tolerance=float(g.level_tolerance_m),
        level_time=float(g.level_time_s) if g.keep_level else 0.0,
        hull_range=hull_range,
        hull_gain=HULL_PUSH * g.approach_speed_m_s / max(hull_range, 1e-12),
        guard_share=GUARD_SHARE,
    )
    return PlannerSetup(g, params, notices)
