"""A rigid translation of the whole formation: the simplest plan, and the tracking benchmark.

Every UAV's reference is its start position plus a common displacement ``c(t)`` that
accelerates to ``speed`` along ``direction``, cruises, and decelerates to rest after
``distance_m``. Each speed change follows the quintic smoothstep
``sigma(x) = 10 x^3 - 15 x^4 + 6 x^5`` over ``ramp_s`` seconds, so velocity, acceleration and
jerk are continuous and the position law gets exact feed-forward up to jerk.
"""

from __future__ import annotations

from dataclasses import dataclass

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
        require_non_negative("reference.start_s", as_array("reference.start_s", self.start_s, ()))
        if self.speed_m_s * self.ramp_s > self.distance_m:
            raise ConfigError(
                "reference.distance_m: too short to reach speed_m_s and stop within two ramps "
                f"(needs at least {self.speed_m_s * self.ramp_s} m)"
            )

    @property
    def end_s(self) -> float:
        """When the formation comes to rest, s."""
        return self.start_s + self.ramp_s + self.distance_m / self.speed_m_s

    def table(self, dt: float, n_steps: int) -> np.ndarray:
        """Common displacement at steps 0..n_steps: (n_steps + 1, 4, 3) position, velocity,
        acceleration, jerk (m, m/s, m/s^2, m/s^3)."""
        t = np.arange(n_steps + 1) * dt
        v, ta = self.speed_m_s, self.ramp_s
        cruise_s = self.distance_m / v - ta
        i1, s1, r1, q1 = _ramp((t - self.start_s) / ta, ta)
        i2, s2, r2, q2 = _ramp((t - self.start_s - ta - cruise_s) / ta, ta)
        scalar = np.stack([v * (i1 - i2), v * (s1 - s2), v * (r1 - r2), v * (q1 - q2)], axis=1)
        return scalar[:, :, None] * np.array(self.direction)[None, None, :]


def hold_table() -> np.ndarray:
    """A table that keeps the formation where it started."""
    return np.zeros((1, 4, 3))


@kernel
def reference_from_table(base, table, step, ref):
    """Write the reference at ``step``: ``base`` (n, 3) m plus the table's common motion (the
    last row is held after the table ends)."""
    k = min(step, table.shape[0] - 1)
    for i in range(base.shape[0]):
        for c in range(3):
            ref.pos[i, c] = base[i, c] + table[k, 0, c]
            ref.vel[i, c] = table[k, 1, c]
            ref.acc[i, c] = table[k, 2, c]
            ref.jerk[i, c] = table[k, 3, c]
