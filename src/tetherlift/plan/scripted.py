"""Scripted references: motions fixed in advance, for take-off and for tracking benchmarks.

A scripted reference moves every UAV from its start ``base_i`` as
``p_i(t) = base_i + s(t) delta_i``: one scalar profile s(t) (with its derivatives up to the
third) shared by the team, and one displacement ``delta_i`` per UAV. Each change of speed
follows the quintic smoothstep ``sigma(x) = 10 x^3 - 15 x^4 + 6 x^5``, so velocity,
acceleration and jerk are continuous and the position law gets exact feed-forward up to jerk.

* :class:`FormationTranslation`: a rigid translation that accelerates, cruises and stops.
* :class:`FormationTransition`: every UAV moves to its own end position (take-off into a
  formation), starting and ending at rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.jit import kernel
from tetherlift.validation import as_array, require_non_negative, require_positive


def _ramp(x: np.ndarray, ramp_s: float):
    """Integral, value, first and second derivative (in time) of the unit smoothstep ramp at
    ``x = (t - t0) / ramp_s``; after the ramp the value stays 1 and the integral grows."""
    after = np.maximum(x - 1.0, 0.0)
    x = np.clip(x, 0.0, 1.0)
    integral = ramp_s * (2.5 * x**4 - 3.0 * x**5 + x**6 + after)
    value = 10 * x**3 - 15 * x**4 + 6 * x**5
    rate = (30 * x**2 - 60 * x**3 + 30 * x**4) / ramp_s
    rate2 = (60 * x - 180 * x**2 + 120 * x**3) / ramp_s**2
    return integral, value, rate, rate2


def _check_start(start_s: float) -> None:
    require_non_negative("reference.start_s", as_array("reference.start_s", start_s, ()))


@dataclass(frozen=True)
class FormationTranslation:
    """Translate the formation by ``distance_m`` along ``direction`` at ``speed_m_s``.

    ``start_s``: when the motion starts; ``ramp_s``: duration of the speed-up and the slow-down.
    """

    direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
    distance_m: float = 10.0
    speed_m_s: float = 1.0
    ramp_s: float = 3.0
    start_s: float = 2.0

    def __post_init__(self) -> None:
        d = as_array("reference.direction", self.direction, (3,))
        norm = float(np.linalg.norm(d))
        if norm == 0.0:
            raise ConfigError("reference.direction: must not be the zero vector")
        object.__setattr__(self, "direction", tuple(float(x) for x in d / norm))
        for name in ("distance_m", "speed_m_s", "ramp_s"):
            require_positive(
                f"reference.{name}", as_array(f"reference.{name}", getattr(self, name), ())
            )
        _check_start(self.start_s)
        if self.speed_m_s * self.ramp_s > self.distance_m:
            raise ConfigError(
                "reference.distance_m: too short to reach speed_m_s and stop within two ramps "
                f"(needs at least {self.speed_m_s * self.ramp_s} m)"
            )

    @property
    def end_s(self) -> float:
        """When the formation comes to rest, s."""
        return self.start_s + self.ramp_s + self.distance_m / self.speed_m_s

    def profile(self, dt: float, n_steps: int) -> np.ndarray:
        """Distance travelled at steps 0..n_steps: (n_steps + 1, 4) m, m/s, m/s^2, m/s^3."""
        t = np.arange(n_steps + 1) * dt
        v, ta = self.speed_m_s, self.ramp_s
        cruise_s = self.distance_m / v - ta
        i1, s1, r1, q1 = _ramp((t - self.start_s) / ta, ta)
        i2, s2, r2, q2 = _ramp((t - self.start_s - ta - cruise_s) / ta, ta)
        return np.stack([v * (i1 - i2), v * (s1 - s2), v * (r1 - r2), v * (q1 - q2)], axis=1)

    def delta(self, base: np.ndarray) -> np.ndarray:
        """The unit direction for every UAV, (n, 3)."""
        return np.broadcast_to(np.array(self.direction), np.shape(base)).copy()


@dataclass(frozen=True)
class FormationTransition:
    """Move every UAV to ``end_positions`` (n, 3) m in ``duration_s``, starting at ``start_s``."""

    end_positions: np.ndarray
    duration_s: float = 5.0
    start_s: float = 0.0

    def __post_init__(self) -> None:
        end = np.asarray(self.end_positions, dtype=float)
        if end.ndim != 2 or end.shape[1] != 3:
            raise ConfigError(f"reference.end_positions: must be (n, 3), got shape {end.shape}")
        as_array("reference.end_positions", end, end.shape)
        object.__setattr__(self, "end_positions", end)
        require_positive(
            "reference.duration_s", as_array("reference.duration_s", self.duration_s, ())
        )
        _check_start(self.start_s)

    @property
    def end_s(self) -> float:
        """When the formation comes to rest, s."""
        return self.start_s + self.duration_s

    def profile(self, dt: float, n_steps: int) -> np.ndarray:
        """The fraction of the way done at steps 0..n_steps, with its time derivatives
        (n_steps + 1, 4)."""
        return self.profile_at(np.arange(n_steps + 1) * dt)

    def profile_at(self, times_s) -> np.ndarray:
        """The fraction of the way done at ``times_s`` (k,) s, with its time derivatives
        (k, 4) (a flight on the wall clock reads it at its own times)."""
        t = np.asarray(times_s, dtype=float)
        x = (t - self.start_s) / self.duration_s
        _, s, r, q = _ramp(x, self.duration_s)
        inside = (x > 0.0) & (x < 1.0)
        ta = self.duration_s
        jerk = np.where(inside, (60.0 - 360.0 * x + 360.0 * x**2) / ta**3, 0.0)
        return np.stack([s, r, q, jerk], axis=1)

    def delta(self, base: np.ndarray) -> np.ndarray:
        """Each UAV's displacement from its start, (n, 3) m."""
        if self.end_positions.shape != np.shape(base):
            raise ConfigError(
                f"reference.end_positions: {self.end_positions.shape[0]} positions for "
                f"{np.shape(base)[0]} UAVs"
            )
        return self.end_positions - base


def hold_profile() -> np.ndarray:
    """A profile that keeps the formation where it started."""
    return np.zeros((1, 4))


class ScriptParams(NamedTuple):
    """A scripted reference as a planner phase's params: ``base`` (n, 3) m plus
    ``profile[k]`` times ``delta`` (n, 3) at step k, the last row held after it ends."""

    base: np.ndarray  # (n, 3) m, where the formation starts
    delta: np.ndarray  # (n, 3) m, each UAV's displacement over the whole script
    profile: np.ndarray  # (k, 4) the fraction of the way done and its three derivatives


@kernel
def scripted_step(params, clock, signals):
    """The scripted phase of the reference (a take-off, or a hold) as a planner's step
    (``signals`` a :class:`~tetherlift.contracts.PlannerSignals`): writes ``signals.ref`` at
    the step ``clock[0]`` (its state: (1,) int64, the control steps since the flight began)
    and advances the clock. Returns 0."""
    profile, ref = params.profile, signals.ref
    k = min(clock[0], profile.shape[0] - 1)
    for i in range(params.base.shape[0]):
        for c in range(3):
            d = params.delta[i, c]
            ref.pos[i, c] = params.base[i, c] + profile[k, 0] * d
            ref.vel[i, c] = profile[k, 1] * d
            ref.acc[i, c] = profile[k, 2] * d
            ref.jerk[i, c] = profile[k, 3] * d
    clock[0] += 1
    return 0


def regular_polygon_formation(start_positions, height_m: float, side_m: float) -> np.ndarray:
    """End positions (n, 3) m of a take-off into a regular n-gon with sides ``side_m``.

    The polygon is horizontal at ``height_m``, centred above the start positions' xy centroid;
    each UAV keeps its angular order around that centroid, and the polygon is turned so the
    first UAV keeps its bearing.
    """
    start = np.asarray(start_positions, dtype=float)
    n = start.shape[0]
    centre = start[:, :2].mean(axis=0)
    offset = start[:, :2] - centre
    bearing = np.arctan2(offset[:, 1], offset[:, 0])
    order = np.argsort(bearing)
    radius = side_m / (2.0 * np.sin(np.pi / n))
    end = np.empty((n, 3))
    first = bearing[order[0]]
    for rank, i in enumerate(order):
        angle = first + 2.0 * np.pi * rank / n
        end[i] = (centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle), height_m)
    return end


@kernel
def hold_step(pp, ps, signals):
    """Keep the reference the planner took over (nothing to plan); returns 0."""
    return 0


class HoldPlanner:
    """A :class:`~tetherlift.plugins.Planner` that holds the reference it takes over: the
    loop's planner when a flight is scripted only."""

    step = staticmethod(hold_step)
    params = ()
    state = ()
    notices: list[str] = []  # noqa: RUF012 (never changed)

    def replan(self, observation) -> None:
        """Never asked: the hold planner never stalls."""

    def waypoints_flown(self) -> list[list[float]]:
        """None."""
        return []
