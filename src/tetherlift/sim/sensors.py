"""Motion capture: the only way the flying team sees the simulated world.

:func:`observe` turns the true state into an :class:`~tetherlift.observation.ObservationArrays`
with what a motion-capture system and the team's own radios provide: each UAV's position,
velocity, attitude and rates, delayed by a whole number of steps and with white Gaussian noise,
and the obstacles' centres and velocities (exact, undelayed: the obstacles' motion is the
planner's input, not a quantity under test). Nothing about the payload or the cables is
copied. The commands and the target in the observation are the team's own; the loop writes
them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from tetherlift.contracts import make_observation_arrays
from tetherlift.errors import ConfigError
from tetherlift.jit import kernel
from tetherlift.observation import Observation
from tetherlift.sim.obstacles import obstacle_velocities
from tetherlift.validation import as_array, require_non_negative

# Where each measured quantity sits in a history slot (3 numbers each).
POSITION, VELOCITY, EULER, EULER_RATE, BODY_RATE = 0, 3, 6, 9, 12
_MEASURED = 15


@dataclass(frozen=True)
class MotionCapture:
    """Noise (standard deviations, per axis) and delay of the UAV state measurements.

    Attributes
    ----------
    position_noise_m, velocity_noise_m_s, attitude_noise_rad, rate_noise_rad_s : >= 0
        White Gaussian noise added to positions, velocities, Euler angles, and both kinds of
        rates, independently per UAV, axis and step.
    delay_steps : int >= 0
        The observation at step k is the measurement taken at step ``k - delay_steps``
        (the first measurement is repeated until enough steps have passed).
    dropout_rate : in [0, 1)
        The probability that a UAV's measurement of a step is lost: the team keeps what it
        saw of that UAV last.
    outlier_rate : in [0, 1); outlier_m : m
        The probability that a UAV's position of a step is off by ``outlier_m`` in a random
        direction (a mis-tracked marker).
    seed : int
        Seeds numba's random generator when the sensor is built; runs with the same seed and
        the same inputs are identical.
    """

    position_noise_m: float = 0.0
    velocity_noise_m_s: float = 0.0
    attitude_noise_rad: float = 0.0
    rate_noise_rad_s: float = 0.0
    delay_steps: int = 0
    dropout_rate: float = 0.0
    outlier_rate: float = 0.0
    outlier_m: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in (
            "position_noise_m",
            "velocity_noise_m_s",
            "attitude_noise_rad",
            "rate_noise_rad_s",
        ):
            value = as_array(f"sensors.{name}", getattr(self, name), ())
            require_non_negative(f"sensors.{name}", value)
        if isinstance(self.delay_steps, bool) or not isinstance(
            self.delay_steps, (int, np.integer)
        ):
            raise ConfigError(f"sensors.delay_steps: expected an integer, got {self.delay_steps!r}")
        if self.delay_steps < 0:
            raise ConfigError(f"sensors.delay_steps: must be >= 0, got {self.delay_steps}")
        for name in ("dropout_rate", "outlier_rate"):
            value = float(as_array(f"sensors.{name}", getattr(self, name), ()))
            if not 0.0 <= value < 1.0:
                raise ConfigError(f"sensors.{name}: must be in [0, 1), got {value}")
        require_non_negative("sensors.outlier_m", as_array("sensors.outlier_m", self.outlier_m, ()))

    def build(self, n: int) -> SensorArrays:
        """Allocate the sensor's buffers for n UAVs and seed the generator."""
        _seed(int(self.seed))
        d = int(self.delay_steps)
        noise = np.array(
            [
                self.position_noise_m,
                self.velocity_noise_m_s,
                self.attitude_noise_rad,
                self.rate_noise_rad_s,
                self.rate_noise_rad_s,
            ],
            dtype=float,
        )
        return SensorArrays(
            noise_std=noise,
            faults=np.array([self.dropout_rate, self.outlier_rate, self.outlier_m], dtype=float),
            history=np.zeros((d + 1, n, _MEASURED)),
            history_time=np.zeros(d + 1),
            head=np.zeros(1, dtype=np.int64),
            count=np.zeros(1, dtype=np.int64),
        )


class Sensor:
    """A motion-capture system attached to a simulator, for Python-level loops.

    ``observe()`` measures the simulator's current state and returns an
    :class:`~tetherlift.observation.Observation` whose command fields are the last ones given
    to :meth:`record_commands`.
    """

    def __init__(self, sim, config: MotionCapture | None = None, target=(0.0, 0.0, 0.0)):
        self.sim = sim
        self.arrays = (MotionCapture() if config is None else config).build(sim.n)
        self.obs = make_observation_arrays(sim.n, len(sim.obstacles))
        self.obs.target[:] = as_array("target", target, (3,))

    def record_commands(self, thrust, torque) -> None:
        """Remember the team's own commands, reported in the next observations."""
        self.obs.thrust_cmd[:] = thrust
        self.obs.torque_cmd[:] = torque

    def observe(self) -> Observation:
        """Measure now."""
        model, st = self.sim.arrays
        observe(model, st, self.arrays, self.obs)
        return Observation.snapshot(self.obs)


class SensorArrays(NamedTuple):
    """Buffers of one motion-capture system."""

    noise_std: np.ndarray  # (5,) std of position, velocity, angles, Euler rates, body rates
    faults: np.ndarray  # (3,) dropout rate, outlier rate, outlier size (m)
    history: np.ndarray  # (d + 1, n, 15) ring buffer of true measurements
    history_time: np.ndarray  # (d + 1,) s, when each buffered measurement was taken
    head: np.ndarray  # (1,) int64, the slot the next measurement goes into
    count: np.ndarray  # (1,) int64, measurements taken so far


@njit(cache=True)
def _seed(seed):
    np.random.seed(seed)


@kernel
def observe(model, st, sensor, obs):
    """Measure the true state ``st`` and write the team's view of it into ``obs``."""
    n = st.uav_pos.shape[0]
    slots = sensor.history.shape[0]
    head = sensor.head[0]
    for i in range(n):
        for c in range(3):
            sensor.history[head, i, POSITION + c] = st.uav_pos[i, c]
            sensor.history[head, i, VELOCITY + c] = st.uav_vel[i, c]
            sensor.history[head, i, EULER + c] = st.euler[i, c]
            sensor.history[head, i, EULER_RATE + c] = st.euler_rate[i, c]
            sensor.history[head, i, BODY_RATE + c] = st.body_rate[i, c]
    sensor.history_time[head] = st.time[0]
    lag = min(slots - 1, sensor.count[0])
    slot = (head - lag) % slots
    obs.time[0] = sensor.history_time[slot]
    dropout, outlier_rate, outlier_m = sensor.faults[0], sensor.faults[1], sensor.faults[2]
    for i in range(n):
        if dropout > 0.0 and sensor.count[0] > 0 and np.random.random() < dropout:
            continue  # this UAV's frame is lost: the team keeps its last view of it
        for c in range(3):
            measured = sensor.history[slot, i]
            obs.uav_pos[i, c] = measured[POSITION + c] + _noise(sensor.noise_std[0])
            obs.uav_vel[i, c] = measured[VELOCITY + c] + _noise(sensor.noise_std[1])
            obs.euler[i, c] = measured[EULER + c] + _noise(sensor.noise_std[2])
            obs.euler_rate[i, c] = measured[EULER_RATE + c] + _noise(sensor.noise_std[3])
            obs.body_rate[i, c] = measured[BODY_RATE + c] + _noise(sensor.noise_std[4])
        if outlier_rate > 0.0 and np.random.random() < outlier_rate:
            _displace(obs.uav_pos[i], outlier_m)
    sensor.head[0] = (head + 1) % slots
    sensor.count[0] += 1
    for k in range(st.obstacle_center.shape[0]):
        obs.obstacle_center[k, 0] = st.obstacle_center[k, 0]
        obs.obstacle_center[k, 1] = st.obstacle_center[k, 1]
        obs.obstacle_radius[k] = model.obstacle_radius[k]
    obstacle_velocities(
        st.time[0],
        model.obstacle_wp_start,
        model.obstacle_wp_time,
        model.obstacle_wp_xy,
        model.obstacle_velocity,
        obs.obstacle_velocity,
    )


@kernel
def _displace(point, distance):
    """Move ``point`` (3,) by ``distance`` in a uniformly random direction."""
    x, y, z = np.random.normal(), np.random.normal(), np.random.normal()
    norm = max(math.sqrt(x * x + y * y + z * z), 1e-12)
    point[0] += distance * x / norm
    point[1] += distance * y / norm
    point[2] += distance * z / norm


@kernel
def _noise(std):
    if std > 0.0:
        return np.random.normal(0.0, std)
    return 0.0
