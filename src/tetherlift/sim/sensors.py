"""The team's sensors: the only way the flying team sees the simulated world.

Two kinds, built into the same :class:`SensorParams` and :class:`SensorState` and read by one
kernel, :func:`observe` (the sensors' box of the loop):

* :class:`MotionCapture` (``kind: ideal``): every UAV's position, velocity, attitude and rates
  at every step, delayed by a whole number of steps and with white Gaussian noise, written
  straight into the :class:`~tetherlift.contracts.ObservationArrays`. No real system measures
  velocity or runs at 1 kHz; this is the paper's full-state feedback, kept to reproduce it.
* :class:`LabSensors` (``kind: lab``): what a lab team has. Motion
  capture of position and attitude at its own rate (100-300 Hz) with latency, noise, lost
  frames and outliers that last a few frames (a marker swap), and an onboard IMU at the
  control rate (gyro and accelerometer, white noise and a bias random walk). They are written
  into the :class:`~tetherlift.contracts.SensorReadings`; the team's state estimator
  (:mod:`tetherlift.estimation.state_estimator`) turns them into the observation. No sensor
  of this kind hands out velocity.

Both give the obstacles' centres and velocities (exact, undelayed: the obstacles' motion is
the planner's input, not a quantity under test). Nothing about the payload or the cables is
copied. The commands and the target in the observation are the team's own; the loop writes
them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift import datasheets
from tetherlift.contracts import (
    BoxArrays,
)
from tetherlift.cylinders import obstacle_velocities
from tetherlift.errors import ConfigError
from tetherlift.jit import inline_kernel, kernel
from tetherlift.rotations import quat_from_euler
from tetherlift.sim.random_stream import normal, shift_along, stream_state, uniform
from tetherlift.validation import as_array, require_non_negative

# Where each measured quantity sits in a history slot (3 numbers each).
POSITION, VELOCITY, EULER, EULER_RATE, BODY_RATE = 0, 3, 6, 9, 12
_MEASURED = 15


def _check_rate(name: str, value) -> None:
    value = float(as_array(f"sensors.{name}", value, ()))
    if not 0.0 <= value < 1.0:
        raise ConfigError(f"sensors.{name}: must be in [0, 1), got {value}")


@dataclass(frozen=True)
class MotionCapture:
    """Ideal full-state measurements: noise (standard deviations, per axis) and delay.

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

    kind = "ideal"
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
            _check_rate(name, getattr(self, name))
        require_non_negative("sensors.outlier_m", as_array("sensors.outlier_m", self.outlier_m, ()))

    def build(self, n: int, dt: float) -> BoxArrays:
        """Allocate the sensor's buffers for n UAVs at the control step ``dt`` (s) and seed
        the generator."""
        params = SensorParams(
            lab=False,
            dt=float(dt),
            position_std_m=float(self.position_noise_m),
            velocity_std_m_s=float(self.velocity_noise_m_s),
            attitude_std_rad=float(self.attitude_noise_rad),
            euler_rate_std_rad_s=float(self.rate_noise_rad_s),
            body_rate_std_rad_s=float(self.rate_noise_rad_s),
            dropout_rate=float(self.dropout_rate),
            outlier_rate=float(self.outlier_rate),
            outlier_m=float(self.outlier_m),
            outlier_frames=1.0,
            gyro_std_rad_s=0.0,
            accel_std_m_s2=0.0,
            gyro_walk_rad_s=0.0,
            accel_walk_m_s2=0.0,
            frame_every=1,
        )
        return _build(n, params, int(self.delay_steps), 0.0, 0.0, self.seed)


@dataclass(frozen=True)
class LabSensors:
    """Motion capture at its own rate and an onboard IMU at the control rate, per UAV.

    The defaults are those of a typical lab: an optical motion-capture system (sub-millimetre
    noise, 200 Hz, 5 ms from exposure to the team) and a MEMS IMU with the noise densities
    and bias random walks of the EuRoC data set's ADIS16448.

    Attributes
    ----------
    mocap_rate_hz : Hz, frames per second (each UAV gets one frame per period).
    mocap_latency_s : s, from a frame's exposure to its arrival (rounded to whole steps).
    position_noise_m : m, white noise per axis on a frame's position.
    attitude_noise_rad : rad, white noise on each of a frame's Euler angles.
    dropout_rate : in [0, 1), the probability that a UAV's frame is lost.
    outlier_rate : in [0, 1), the probability that a frame starts an outlier burst: the
        UAV's position is off by ``outlier_m`` (m) in one random direction for a number of
        frames drawn geometrically with mean ``outlier_frames`` (a marker swap).
    gyro_noise_density, gyro_bias_walk : rad/s/sqrt(Hz), rad/s^2/sqrt(Hz)
    accel_noise_density, accel_bias_walk : m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
    gyro_bias_rad_s, accel_bias_m_s2 : the standard deviation of each axis's starting bias.
    seed : int, seeds the sensors' own generator (each set of sensors draws from its own
        stream: runs with the same seed and inputs are identical).

    The gyro measures the body rates; the accelerometer the specific force in the body
    frame, ``R^T (a - g)`` with ``a`` the UAV's mean acceleration over the last step.
    """

    kind = "lab"
    mocap_rate_hz: float = datasheets.MOCAP_RATE_HZ
    mocap_latency_s: float = datasheets.MOCAP_LATENCY_S
    position_noise_m: float = datasheets.MOCAP_POSITION_NOISE_M
    attitude_noise_rad: float = datasheets.MOCAP_ATTITUDE_NOISE_RAD
    dropout_rate: float = 0.0
    outlier_rate: float = 0.0
    outlier_m: float = 0.05
    outlier_frames: float = 3.0
    gyro_noise_density: float = datasheets.GYRO_NOISE_DENSITY
    gyro_bias_walk: float = datasheets.GYRO_BIAS_WALK
    accel_noise_density: float = datasheets.ACCEL_NOISE_DENSITY
    accel_bias_walk: float = datasheets.ACCEL_BIAS_WALK
    gyro_bias_rad_s: float = datasheets.GYRO_BIAS_RAD_S
    accel_bias_m_s2: float = datasheets.ACCEL_BIAS_M_S2
    seed: int = 0

    def __post_init__(self) -> None:
        for name in (
            "mocap_latency_s",
            "position_noise_m",
            "attitude_noise_rad",
            "outlier_m",
            "gyro_noise_density",
            "gyro_bias_walk",
            "accel_noise_density",
            "accel_bias_walk",
            "gyro_bias_rad_s",
            "accel_bias_m_s2",
        ):
            require_non_negative(
                f"sensors.{name}", as_array(f"sensors.{name}", getattr(self, name), ())
            )
        for name in ("dropout_rate", "outlier_rate"):
            _check_rate(name, getattr(self, name))
        if not float(self.mocap_rate_hz) > 0.0:
            raise ConfigError(f"sensors.mocap_rate_hz: must be > 0, got {self.mocap_rate_hz}")
        if not float(self.outlier_frames) >= 1.0:
            raise ConfigError(f"sensors.outlier_frames: must be >= 1, got {self.outlier_frames}")

    def frame_steps(self, dt: float) -> int:
        """Control steps between two frames (at least 1)."""
        return max(1, round(1.0 / (float(self.mocap_rate_hz) * dt)))

    def latency_steps(self, dt: float) -> int:
        """The latency in whole control steps."""
        return round(float(self.mocap_latency_s) / dt)

    def build(self, n: int, dt: float) -> BoxArrays:
        """Allocate the sensors' buffers for n UAVs at the control step ``dt`` (s), draw the
        starting biases and seed the generator."""
        root = 1.0 / math.sqrt(dt)  # per-sample std of white noise of a given density
        # the biases take one step of their random walk per frame period (drawn per control
        # step, the walks cost as much as the rest of the sensors; a frame period is far
        # shorter than any time over which a bias matters)
        walk = math.sqrt(self.frame_steps(dt) * dt)
        params = SensorParams(
            lab=True,
            dt=float(dt),
            position_std_m=float(self.position_noise_m),
            velocity_std_m_s=0.0,
            attitude_std_rad=float(self.attitude_noise_rad),
            euler_rate_std_rad_s=0.0,
            body_rate_std_rad_s=0.0,
            dropout_rate=float(self.dropout_rate),
            outlier_rate=float(self.outlier_rate),
            outlier_m=float(self.outlier_m),
            outlier_frames=float(self.outlier_frames),
            gyro_std_rad_s=float(self.gyro_noise_density * root),
            accel_std_m_s2=float(self.accel_noise_density * root),
            gyro_walk_rad_s=float(self.gyro_bias_walk * walk),
            accel_walk_m_s2=float(self.accel_bias_walk * walk),
            frame_every=int(self.frame_steps(dt)),
        )
        history = self.latency_steps(dt)
        return _build(n, params, history, self.gyro_bias_rad_s, self.accel_bias_m_s2, self.seed)


def _build(n, params, history_steps, gyro_bias_std, accel_bias_std, seed) -> BoxArrays:
    """The sensors' buffers for ``params``: a history of ``history_steps`` steps (the delay,
    or the latency), the IMU's starting biases drawn with these standard deviations (rad/s,
    m/s^2), the generator seeded."""
    d = int(history_steps)
    gyro_bias = np.random.default_rng(int(seed)).normal(0.0, gyro_bias_std, (n, 3))
    accel_bias = np.random.default_rng(int(seed) + 1).normal(0.0, accel_bias_std, (n, 3))
    state = SensorState(
        history=np.zeros((d + 1, n, _MEASURED)),
        history_time=np.zeros(d + 1),
        head=np.zeros(1, dtype=np.int64),
        count=np.zeros(1, dtype=np.int64),
        gyro_bias=gyro_bias,
        accel_bias=accel_bias,
        last_vel=np.zeros((n, 3)),
        outlier_left=np.zeros(n, dtype=np.int64),
        outlier_offset=np.zeros((n, 3)),
        rng=np.array([stream_state(int(seed))], dtype=np.uint64),
        spare_normal=np.zeros(2),
    )
    return BoxArrays(params, state)


class SensorParams(NamedTuple):
    """The fixed numbers of one set of sensors (either kind)."""

    lab: bool  # LabSensors (frames at a rate plus an IMU into the readings), else ideal
    dt: float  # s, the control step
    # the standard deviations of the measurements' white noise, per axis and sample
    position_std_m: float
    velocity_std_m_s: float
    attitude_std_rad: float  # of each Euler angle
    euler_rate_std_rad_s: float
    body_rate_std_rad_s: float
    dropout_rate: float  # the chance a UAV's measurement (a frame) is lost
    outlier_rate: float  # the chance a measurement is an outlier (lab: starts a burst)
    outlier_m: float  # m, how far off an outlier is
    outlier_frames: float  # the mean length of an outlier burst, frames (ideal: 1)
    gyro_std_rad_s: float  # the IMU's noise per sample
    accel_std_m_s2: float
    gyro_walk_rad_s: float  # its biases' random walk per frame period
    accel_walk_m_s2: float
    frame_every: int  # control steps between two frames


class SensorState(NamedTuple):
    """What one set of sensors keeps from step to step."""

    history: np.ndarray  # (d + 1, n, 15) ring buffer of true measurements (d: delay, latency)
    history_time: np.ndarray  # (d + 1,) s, when each buffered measurement was taken
    head: np.ndarray  # (1,) int64, the slot the next measurement goes into
    count: np.ndarray  # (1,) int64, measurements taken so far
    gyro_bias: np.ndarray  # (n, 3) rad/s, body frame, the IMU's true biases now
    accel_bias: np.ndarray  # (n, 3) m/s^2, body frame
    last_vel: np.ndarray  # (n, 3) m/s, the true velocity a step ago (for the accelerometer)
    outlier_left: np.ndarray  # (n,) int64, frames left in each UAV's outlier burst
    outlier_offset: np.ndarray  # (n, 3) m, the burst's offset
    rng: np.ndarray  # (1,) uint64, the sensors' own stream (tetherlift.sim.random_stream)
    spare_normal: np.ndarray  # (2,) whether a second Box-Muller normal is kept, and its value


@kernel
def observe(params, sensor, signals):
    """Measure the truth (``signals``: a :class:`~tetherlift.contracts.SensorSignals`): the
    ideal kind writes the team's view into ``signals.obs``, the lab kind the readings of this
    step into ``signals.readings``; both write the obstacles. ``sensor`` is the
    :class:`SensorState`. Returns 0 (LoopStatus.OK)."""
    model, st, readings, obs = signals.model, signals.truth, signals.readings, signals.obs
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
    if params.lab:
        _lab_readings(params, sensor, st, readings, model.gravity)
    else:
        _ideal_observation(params, sensor, obs)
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
    return 0


@inline_kernel
def _ideal_observation(params, sensor, obs):
    """The delayed full state, with noise, lost frames and one-step outliers, into ``obs``."""
    n = obs.uav_pos.shape[0]
    slots = sensor.history.shape[0]
    lag = min(slots - 1, sensor.count[0])
    slot = (sensor.head[0] - lag) % slots
    obs.time[0] = sensor.history_time[slot]
    dropout, outlier_rate, outlier_m = params.dropout_rate, params.outlier_rate, params.outlier_m
    for i in range(n):
        if dropout > 0.0 and sensor.count[0] > 0 and uniform(sensor) < dropout:
            continue  # this UAV's frame is lost: the team keeps its last view of it
        for c in range(3):
            measured = sensor.history[slot, i]
            obs.uav_pos[i, c] = measured[POSITION + c] + normal(sensor, params.position_std_m)
            obs.uav_vel[i, c] = measured[VELOCITY + c] + normal(sensor, params.velocity_std_m_s)
            obs.euler[i, c] = measured[EULER + c] + normal(sensor, params.attitude_std_rad)
            obs.euler_rate[i, c] = measured[EULER_RATE + c] + normal(
                sensor, params.euler_rate_std_rad_s
            )
            obs.body_rate[i, c] = measured[BODY_RATE + c] + normal(
                sensor, params.body_rate_std_rad_s
            )
        if outlier_rate > 0.0 and uniform(sensor) < outlier_rate:
            _displace(sensor, obs.uav_pos[i], outlier_m)


@kernel
def _lab_readings(params, sensor, st, readings, gravity):
    """This step's IMU samples, and the motion-capture frames that arrive now: those taken
    ``latency`` steps ago on the frame clock (the first step always brings one, taken now:
    the stream runs before the flight starts)."""
    n = st.uav_pos.shape[0]
    step = sensor.count[0]
    dt = params.dt
    readings.time[0] = st.time[0]
    gyro_std, accel_std = params.gyro_std_rad_s, params.accel_std_m_s2
    gyro_walk, accel_walk = params.gyro_walk_rad_s, params.accel_walk_m_s2
    for i in range(n):
        if step == 0:
            for c in range(3):
                sensor.last_vel[i, c] = st.uav_vel[i, c]
        # specific force in the world frame: mean acceleration over the last step minus g
        f0 = (st.uav_vel[i, 0] - sensor.last_vel[i, 0]) / dt
        f1 = (st.uav_vel[i, 1] - sensor.last_vel[i, 1]) / dt
        f2 = (st.uav_vel[i, 2] - sensor.last_vel[i, 2]) / dt + gravity
        walk = step % params.frame_every == 0  # the biases wander once a frame period
        for c in range(3):
            sensor.last_vel[i, c] = st.uav_vel[i, c]
            if walk:
                sensor.gyro_bias[i, c] += normal(sensor, gyro_walk)
                sensor.accel_bias[i, c] += normal(sensor, accel_walk)
        R = st.rotation[i]
        for c in range(3):  # body frame: R^T f
            body = R[0, c] * f0 + R[1, c] * f1 + R[2, c] * f2
            readings.accel[i, c] = body + sensor.accel_bias[i, c] + normal(sensor, accel_std)
            readings.gyro[i, c] = (
                st.body_rate[i, c] + sensor.gyro_bias[i, c] + normal(sensor, gyro_std)
            )
        readings.frame_new[i] = False
    slots = sensor.history.shape[0]
    latency = slots - 1
    taken = step - latency  # the step the arriving frame was exposed at
    if step == 0:
        taken, slot = 0, sensor.head[0]
    elif taken < 0 or taken % params.frame_every != 0:
        return
    else:
        slot = (sensor.head[0] - latency) % slots
    dropout = params.dropout_rate
    outlier_rate, outlier_m, burst = params.outlier_rate, params.outlier_m, params.outlier_frames
    for i in range(n):
        if step > 0 and dropout > 0.0 and uniform(sensor) < dropout:
            continue
        measured = sensor.history[slot, i]
        for c in range(3):
            readings.frame_pos[i, c] = measured[POSITION + c] + normal(
                sensor, params.position_std_m
            )
        roll = measured[EULER] + normal(sensor, params.attitude_std_rad)
        pitch = measured[EULER + 1] + normal(sensor, params.attitude_std_rad)
        yaw = measured[EULER + 2] + normal(sensor, params.attitude_std_rad)
        w, x, y, z = quat_from_euler(roll, pitch, yaw)
        readings.frame_quat[i, 0] = w
        readings.frame_quat[i, 1] = x
        readings.frame_quat[i, 2] = y
        readings.frame_quat[i, 3] = z
        starts = step > 0 and sensor.outlier_left[i] == 0 and outlier_rate > 0.0
        if starts and uniform(sensor) < outlier_rate:
            # a burst of 1, 2, ... frames, geometric with the given mean
            length = 1
            while uniform(sensor) > 1.0 / burst:
                length += 1
            sensor.outlier_left[i] = length
            for c in range(3):
                sensor.outlier_offset[i, c] = 0.0
            x, y, z = normal(sensor, 1.0), normal(sensor, 1.0), normal(sensor, 1.0)
            shift_along(sensor.outlier_offset[i], outlier_m, x, y, z)
        if sensor.outlier_left[i] > 0:
            sensor.outlier_left[i] -= 1
            for c in range(3):
                readings.frame_pos[i, c] += sensor.outlier_offset[i, c]
        readings.frame_time[i] = sensor.history_time[slot]
        readings.frame_new[i] = True


@inline_kernel
def _displace(sensor, point, distance):
    """Move ``point`` (3,) by ``distance`` in a uniformly random direction, drawn from the
    sensor's own stream."""
    x, y, z = normal(sensor, 1.0), normal(sensor, 1.0), normal(sensor, 1.0)
    shift_along(point, distance, x, y, z)
