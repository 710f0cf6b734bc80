"""Gains of the formation planner, and their packing for the compiled kernels.

Defaults are the paper's Section V (k1, k2, k3, c) and potentials sized for its 10-m scale;
:mod:`tetherlift.plan.planner` gives the laws they enter.

Cruise speed: in steady flight without F1, ``|p_c^d'| = k1 k3 c a / (k2 + k1 k3)`` where a is
the target bowl's gain, so the gain is set from ``approach_speed_m_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.validation import as_array, require_non_negative, require_positive


@dataclass(frozen=True)
class PlannerGains:
    """Parameters of the planner; defaults are the paper's Section V (k1, k2, k3, c) and
    potentials sized for its 10-m scale.

    Attributes
    ----------
    k1 : 1/M_d, 1/kg.  k2 : D_d/M_d, 1/s.  k3 : gain of (9), N s/m.  c : team weight of (3).
    tension_sharing_sign : +1 (this package's F1, see the module docstring) or -1 (as printed).
    slack_blend : eps of the regularised cable direction (dimensionless).
    tension_filter_s : time constant of a first-order low-pass on the estimated tensions
        before F1 (0: none, F1' then uses the observer's rate estimate). The load sharing
        settles over seconds; the filter keeps measurement noise that passes through the
        observer out of the desired accelerations.
    approach_speed_m_s : steady cruise speed towards the target (sets V_tar's gain).
    target_knee_m : distance from the target inside which the pull becomes linear (V_tar).
    spacing_min_m, spacing_max_m : the band [d_min, d_max] of UAV distances where V_ij = 0,
        the same for every pair; ``None`` gives each pair its own band around its distance
        in the start formation, ``spacing_min_fraction`` and ``spacing_max_fraction`` of it
        (so the formation can shrink and stretch, but a squeezed formation opens up again).
    spacing_push_m_s : |grad| of the inner wall of V_ij halfway between contact and d_min, m/s.
    spacing_spring_per_s : stiffness of V_ij beyond d_max (|grad| per metre of stretch), 1/s.
    obstacle_range_m : clearance at which V_obs activates, m.
    obstacle_push_m_s : |grad V_obs| at half that clearance, m/s.
    share_speed_m_s : the largest steady speed F1 alone may ask of a UAV (it caps |F1| at
        ``share_speed (k2 + k1 k3) / k1``): a slack cable's UAV then tightens it gently
        instead of snapping it taut under a heavy payload. ``None``: no cap, as in (7).
    max_speed_m_s, max_accel_m_s2 : limits on |p_i^d'| and |p_i^d''| (a planner must not ask
        more than the team can fly; the admittance model alone would turn a large tension
        imbalance into metres per second squared).
    plan_every : planning period in control steps (1: every step).
    """

    k1: float = 1.4
    k2: float = 15.0
    k3: float = 1.0
    c: float = 0.5
    tension_sharing_sign: int = 1
    slack_blend: float = 0.05
    tension_filter_s: float = 0.1
    approach_speed_m_s: float = 1.5
    target_knee_m: float = 3.0
    spacing_min_m: float | None = None
    spacing_max_m: float | None = None
    spacing_min_fraction: float = 0.5
    spacing_max_fraction: float = 1.25
    spacing_push_m_s: float = 40.0
    spacing_spring_per_s: float = 2.0
    obstacle_range_m: float = 3.0
    obstacle_push_m_s: float = 40.0
    share_speed_m_s: float | None = 0.5
    max_speed_m_s: float = 3.0
    max_accel_m_s2: float = 1.5
    plan_every: int = 1

    def __post_init__(self) -> None:
        for name in (
            "k1",
            "k2",
            "k3",
            "approach_speed_m_s",
            "target_knee_m",
            "spacing_push_m_s",
            "spacing_spring_per_s",
            "obstacle_range_m",
            "obstacle_push_m_s",
            "max_speed_m_s",
            "max_accel_m_s2",
        ):
            field = f"planner.{name}"
            require_positive(field, as_array(field, getattr(self, name), ()))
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
        field = "planner.tension_filter_s"
        require_non_negative(field, as_array(field, self.tension_filter_s, ()))
        if not 0.0 < self.slack_blend < 1.0:
            raise ConfigError(f"planner.slack_blend: must be in (0, 1), got {self.slack_blend!r}")
        if self.share_speed_m_s is not None:
            field = "planner.share_speed_m_s"
            require_positive(field, as_array(field, self.share_speed_m_s, ()))
        if int(self.plan_every) != self.plan_every or self.plan_every < 1:
            raise ConfigError(f"planner.plan_every: must be an integer >= 1, got {self.plan_every}")
        lo, hi = self.spacing_min_m, self.spacing_max_m
        if lo is not None and hi is not None and not 0.0 < lo < hi:
            raise ConfigError(
                f"planner.spacing_min_m: must be > 0 and below spacing_max_m ({hi}), got {lo}"
            )

    @property
    def target_gain_m_s(self) -> float:
        """|grad V_tar| far from the target, m/s (from the cruise speed, see the module)."""
        return (
            self.approach_speed_m_s * (self.k2 + self.k1 * self.k3) / (self.k1 * self.k3 * self.c)
        )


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
    obstacle_range: float  # m
    obstacle_gain: float  # m^3/s
    max_share: float  # N, cap on |F1_i|
    max_speed: float  # m/s
    max_accel: float  # m/s^2


def _repulsion_gain(push_m_s: float, range_m):
    """The gain k with |dV/drho| = push at rho = range / 2 (|dV/drho| = 4 k / range^3 there)."""
    return push_m_s * range_m**3 / 4.0


def spacing_bands(gains: PlannerGains, start_positions) -> tuple[np.ndarray, np.ndarray]:
    """Each pair's band edges (n, n) m: the configured ones, or fractions of the start
    distances."""
    p = np.asarray(start_positions, dtype=float)
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    lo = gains.spacing_min_fraction * d if gains.spacing_min_m is None else gains.spacing_min_m
    hi = gains.spacing_max_fraction * d if gains.spacing_max_m is None else gains.spacing_max_m
    lo = np.broadcast_to(np.asarray(lo, dtype=float), d.shape).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=float), d.shape).copy()
    return lo, hi


def make_planner_params(
    gains: PlannerGains, body_radius, start_positions, dt: float
) -> PlannerParams:
    """Pack the gains for a team with these body radii (n,) m starting at ``start_positions``."""
    radius = np.asarray(body_radius, dtype=float).copy()
    lo, hi = spacing_bands(gains, start_positions)
    contact = radius[:, None] + radius[None, :]
    off = ~np.eye(len(radius), dtype=bool)
    if np.any(lo[off] >= hi[off]):
        raise ConfigError("planner.spacing_min_m: must be below spacing_max_m")
    if np.any(lo[off] <= contact[off]):
        i, j = np.argwhere((lo <= contact) & off)[0]
        raise ConfigError(
            f"planner.spacing_min_m: the band of UAVs {i} and {j} starts at {lo[i, j]:.3f} m, "
            f"not above the contact distance of their bodies ({contact[i, j]:.3f} m); the start "
            "formation is too tight for spacing_min_fraction, or spacing_min_m is too small"
        )
    if gains.k2 * dt * gains.plan_every >= 1.0:
        raise ConfigError(
            f"planner.plan_every: k2 x planning period = {gains.k2 * dt * gains.plan_every:.2f}"
            " must stay below 1 for the admittance model to integrate stably"
        )
    wall = np.where(off, lo - contact, 1.0)
    return PlannerParams(
        dt=float(dt),
        plan_every=int(gains.plan_every),
        k1=float(gains.k1),
        k2=float(gains.k2),
        k3=float(gains.k3),
        c=float(gains.c),
        sign=float(gains.tension_sharing_sign),
        slack_blend=float(gains.slack_blend),
        tension_filter=float(gains.tension_filter_s),
        target_gain=gains.target_gain_m_s,
        target_knee=float(gains.target_knee_m),
        body_radius=radius,
        spacing_min=lo,
        spacing_max=hi,
        spacing_gain=_repulsion_gain(gains.spacing_push_m_s, wall),
        spacing_spring=float(gains.spacing_spring_per_s),
        obstacle_range=float(gains.obstacle_range_m),
        obstacle_gain=_repulsion_gain(gains.obstacle_push_m_s, gains.obstacle_range_m),
        max_share=math.inf
        if gains.share_speed_m_s is None
        else gains.share_speed_m_s * (gains.k2 + gains.k1 * gains.k3) / gains.k1,
        max_speed=float(gains.max_speed_m_s),
        max_accel=float(gains.max_accel_m_s2),
    )
