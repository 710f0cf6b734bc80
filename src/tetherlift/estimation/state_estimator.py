"""Each UAV's state from its own motion capture and IMU: an error-state Kalman filter.

What a flight stack such as PX4's EKF2 does, for every UAV of the team in one compiled call
per control step (:func:`estimate_states`). It reads the
:class:`~tetherlift.contracts.SensorReadings` of the step (the UAV's own gyro, accelerometer
and motion-capture frames) and writes the team's view of each UAV into the
:class:`~tetherlift.contracts.ObservationArrays` (position, velocity, attitude, rates) that the
tension observer, the controllers and the planner read. It reads nothing else: no truth, no
payload, no cable (the information boundary).

The filter, per UAV
-------------------
Nominal state: position ``p`` and velocity ``v`` (world frame, m and m/s), attitude ``q``
(unit quaternion, body to world), the accelerometer's bias ``b_a`` (held in the world frame,
m/s^2) and the gyro's bias ``b_g`` (body frame, rad/s). Every step the IMU sample drives it::

    q <- q exp((w_m - b_g) dt / 2)
    a  = R(q) f_m + g - b_a,     g = (0, 0, -9.81) m/s^2
    p <- p + v dt + a dt^2 / 2,  v <- v + a dt

The error state is, per axis c, ``(dp_c, dv_c, db_a,c)`` and ``(dtheta_c, db_g,c)``
(``dtheta`` a body-frame rotation vector): with the products of small errors and the turn of
the error over one frame period dropped (|w| / rate < 0.01 at 200 Hz), each axis is a double
integrator with a bias, ``dp' = dv``, ``dv' = -db_a + n_a``, ``db_a' = n_ba``, and a
gyro-driven angle with a bias, ``dtheta' = -db_g + n_g``, ``db_g' = n_bg``. Those are linear
and time-invariant, so the covariance is advanced exactly, in closed form, over the time since
the last frame (``F(t) = exp(A t)``, ``Q(t) = integral of F Q_c F^T``; see
:func:`_predict_translation`), and a frame updates each axis by a scalar measurement. The
white-noise densities and bias walks are the IMU's (continuous-time, squared).

Motion capture arrives ``latency`` late. As in EKF2, the filter runs on the delayed time
horizon: it is driven by the IMU sample of ``latency`` steps ago, so that a frame arriving now
meets the state of its own exposure time. An output predictor driven by the newest sample
carries the estimate to now; whenever a frame changes the delayed state, the output is
propagated again from it through the samples of the latency (a few steps, once a frame).

Gating and health
-----------------
A frame's normalised innovation squared (NIS, six degrees of freedom: position and attitude)
is compared with the chi-square quantile of ``gate_probability``; a frame that fails is
rejected whole (a marker swap corrupts both) and counted. Through lost or rejected frames the
filter coasts on the IMU, its covariance growing, so the gate widens by itself. A UAV whose
frames have all been rejected for ``reset_after_s`` is re-initialised on the next frame
(position and attitude, their covariances reset): a real jump must not be gated out forever.
:class:`~tetherlift.contracts.EstimatorHealth` reports, per UAV, the time since the last
accepted frame and the frames accepted, rejected and reset on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.stats import chi2

from tetherlift import datasheets
from tetherlift.contracts import BoxArrays, EstimatorHealth, make_estimator_health
from tetherlift.errors import ConfigError
from tetherlift.jit import inline_kernel, kernel
from tetherlift.rotations import (
    euler_and_rates_from_quat,
    quat_multiply,
    rotate_quat,
    rotate_vector,
)
from tetherlift.validation import as_array, require_non_negative

GRAVITY_M_S2 = 9.81
# the IMU's figures the filter takes from the sensors' specification as they are
CALIBRATION = (
    "gyro_noise_density",
    "gyro_bias_walk",
    "accel_noise_density",
    "accel_bias_walk",
    "gyro_bias_rad_s",
    "accel_bias_m_s2",
)
FRAME_DOF = 6  # a frame measures position (3) and attitude (3)
# The per-axis filter leaves out the cross-covariance of attitude and translation: a tilt
# error reads as a horizontal acceleration error. _tilt_psd covers it with extra horizontal
# process noise; with it the NEES on simulated flights lies within the chi-square bounds,
# without it the filter is overconfident (tests/estimation/test_state_estimator.py).
TILT_TAU_MAX_S = 2.0  # the longest correlation time a tilt error is given (a gyro without noise)


@dataclass(frozen=True)
class StateEstimator:
    """What the team knows of its own sensors, and how it fuses them (team side).

    ``enabled`` False is the ideal kind of sensors, whose measurements are already the
    observation. The other fields are the team's calibration of its motion capture and IMU
    (as in :class:`~tetherlift.sim.sensors.LabSensors`, whose values
    :meth:`for_sensors` takes) and the filter's own settings.

    Attributes
    ----------
    mocap_latency_s : s, from a frame's exposure to its arrival.
    position_noise_m, attitude_noise_rad : a frame's noise per axis (standard deviations).
    gyro_noise_density, gyro_bias_walk : rad/s/sqrt(Hz), rad/s^2/sqrt(Hz)
    accel_noise_density, accel_bias_walk : m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
    gyro_bias_rad_s, accel_bias_m_s2 : the starting biases' standard deviations.
    gate_probability : in (0, 1), the chi-square gate of a frame's NIS (6 degrees of freedom).
    reset_after_s : s, frames rejected this long re-initialise the UAV's filter.
    tilt_coupling : the attitude error's share of the horizontal acceleration error as
        process noise (off: each axis the plain linear filter).
    """

    enabled: bool = True
    mocap_latency_s: float = datasheets.MOCAP_LATENCY_S
    position_noise_m: float = datasheets.MOCAP_POSITION_NOISE_M
    attitude_noise_rad: float = datasheets.MOCAP_ATTITUDE_NOISE_RAD
    gyro_noise_density: float = datasheets.GYRO_NOISE_DENSITY
    gyro_bias_walk: float = datasheets.GYRO_BIAS_WALK
    accel_noise_density: float = datasheets.ACCEL_NOISE_DENSITY
    accel_bias_walk: float = datasheets.ACCEL_BIAS_WALK
    gyro_bias_rad_s: float = datasheets.GYRO_BIAS_RAD_S
    accel_bias_m_s2: float = datasheets.ACCEL_BIAS_M_S2
    gate_probability: float = 0.9999
    reset_after_s: float = 0.5
    tilt_coupling: bool = True

    def __post_init__(self) -> None:
        for name in (
            "mocap_latency_s",
            "gyro_noise_density",
            "gyro_bias_walk",
            "accel_noise_density",
            "accel_bias_walk",
            "gyro_bias_rad_s",
            "accel_bias_m_s2",
        ):
            value = as_array(f"estimator.{name}", getattr(self, name), ())
            require_non_negative(f"estimator.{name}", value)
        for name in ("position_noise_m", "attitude_noise_rad", "reset_after_s"):
            if not float(getattr(self, name)) > 0.0:
                raise ConfigError(f"estimator.{name}: must be > 0, got {getattr(self, name)}")
        if not 0.0 < float(self.gate_probability) < 1.0:
            raise ConfigError(
                f"estimator.gate_probability: must be in (0, 1), got {self.gate_probability}"
            )

    @classmethod
    def for_sensors(cls, sensors) -> StateEstimator:
        """The estimator matched to ``sensors``: disabled for the ideal kind, else calibrated
        with the lab sensors' own figures, read by name (floored at a tenth of a millimetre
        and of a milliradian, since a filter must not trust a frame without bound). The
        team knows the specifications of its own sensors, as a lab does."""
        if getattr(sensors, "kind", "ideal") != "lab":
            return cls(enabled=False)
        return cls(
            mocap_latency_s=sensors.mocap_latency_s,
            position_noise_m=max(sensors.position_noise_m, 1e-4),
            attitude_noise_rad=max(sensors.attitude_noise_rad, 1e-4),
            **{name: getattr(sensors, name) for name in CALIBRATION},
        )

    def build(self, n: int, dt: float) -> BoxArrays:
        """The filter's parameters and a fresh state for n UAVs at the control step ``dt``."""
        latency = round(float(self.mocap_latency_s) / dt)
        params = EstimatorParams(
            enabled=bool(self.enabled),
            dt=float(dt),
            latency_steps=int(latency),
            position_var=float(self.position_noise_m) ** 2,
            attitude_var=float(self.attitude_noise_rad) ** 2,
            accel_psd=float(self.accel_noise_density) ** 2,
            accel_bias_psd=float(self.accel_bias_walk) ** 2,
            gyro_psd=float(self.gyro_noise_density) ** 2,
            gyro_bias_psd=float(self.gyro_bias_walk) ** 2,
            accel_bias_var=max(float(self.accel_bias_m_s2), 1e-3) ** 2,
            gyro_bias_var=max(float(self.gyro_bias_rad_s), 1e-4) ** 2,
            gate_nis=float(chi2.ppf(self.gate_probability, FRAME_DOF)),
            reset_after_s=float(self.reset_after_s),
            tilt_coupling=bool(self.tilt_coupling),
        )
        f = np.zeros
        state = EstimatorState(
            started=np.zeros(1, dtype=np.bool_),
            steps=np.zeros(1, dtype=np.int64),
            pos=f((n, 3)),
            vel=f((n, 3)),
            accel_bias=f((n, 3)),
            quat=f((n, 4)),
            gyro_bias=f((n, 3)),
            cov_translation=f((n, 3, 3, 3)),
            cov_attitude=f((n, 3, 2, 2)),
            cov_age_s=f(n),
            out_pos=f((n, 3)),
            out_vel=f((n, 3)),
            out_quat=f((n, 4)),
            imu=f((latency + 1, n, 6)),
            last_fix_s=f(n),
            nis=f(n),
            scratch=f((3, 3)),
            health=make_estimator_health(n),
        )
        return BoxArrays(params, state)


class EstimatorParams(NamedTuple):
    """The filter's fixed numbers (variances and densities squared, SI units)."""

    enabled: bool
    dt: float  # s
    latency_steps: int  # motion capture's latency in control steps
    position_var: float  # m^2, per axis
    attitude_var: float  # rad^2, per axis
    accel_psd: float  # (m/s^2)^2 / Hz
    accel_bias_psd: float  # (m/s^3)^2 / Hz
    gyro_psd: float  # (rad/s)^2 / Hz
    gyro_bias_psd: float  # (rad/s^2)^2 / Hz
    accel_bias_var: float  # (m/s^2)^2, at the start
    gyro_bias_var: float  # (rad/s)^2, at the start
    gate_nis: float  # the NIS above which a frame is rejected
    reset_after_s: float  # s
    tilt_coupling: bool


class EstimatorState(NamedTuple):
    """Everything the filter remembers: the delayed state and covariance, the output state
    now, the IMU samples in between, and the health it reports."""

    started: np.ndarray  # (1,) bool
    steps: np.ndarray  # (1,) int64, IMU samples taken
    pos: np.ndarray  # (n, 3) m, delayed horizon
    vel: np.ndarray  # (n, 3) m/s
    accel_bias: np.ndarray  # (n, 3) m/s^2, world frame
    quat: np.ndarray  # (n, 4) body to world
    gyro_bias: np.ndarray  # (n, 3) rad/s, body frame
    cov_translation: np.ndarray  # (n, 3 axes, 3, 3): (dp, dv, db_a) of each world axis
    cov_attitude: np.ndarray  # (n, 3 axes, 2, 2): (dtheta, db_g) of each body axis
    cov_age_s: np.ndarray  # (n,) s since the covariance was last advanced
    out_pos: np.ndarray  # (n, 3) m, now (the output predictor)
    out_vel: np.ndarray  # (n, 3) m/s
    out_quat: np.ndarray  # (n, 4)
    imu: np.ndarray  # (latency + 1, n, 6) ring of samples: gyro (rad/s), accel (m/s^2)
    last_fix_s: np.ndarray  # (n,) s, exposure time of the last accepted frame
    nis: np.ndarray  # (n,) the last frame's NIS
    scratch: np.ndarray  # (3, 3)
    health: EstimatorHealth


@kernel
def _predict_translation(P, scratch, t, accel_psd, bias_psd):
    """Advance one axis's (dp, dv, db_a) covariance ``P`` (3, 3) by ``t`` s, in closed form:
    ``F = [[1, t, -t^2/2], [0, 1, -t], [0, 0, 1]]``, white acceleration noise of density
    ``accel_psd`` and a bias walk of density ``bias_psd``."""
    t2 = t * t
    f01, f02, f12 = t, -0.5 * t2, -t
    for c in range(3):  # scratch = F P
        scratch[0, c] = P[0, c] + f01 * P[1, c] + f02 * P[2, c]
        scratch[1, c] = P[1, c] + f12 * P[2, c]
        scratch[2, c] = P[2, c]
    for r in range(3):  # P = scratch F^T
        P[r, 0] = scratch[r, 0] + f01 * scratch[r, 1] + f02 * scratch[r, 2]
        P[r, 1] = scratch[r, 1] + f12 * scratch[r, 2]
        P[r, 2] = scratch[r, 2]
    t3, t4, t5 = t2 * t, t2 * t2, t2 * t2 * t
    qa, qb = accel_psd, bias_psd
    P[0, 0] += qa * t3 / 3.0 + qb * t5 / 20.0
    P[0, 1] += qa * t2 / 2.0 + qb * t4 / 8.0
    P[1, 0] += qa * t2 / 2.0 + qb * t4 / 8.0
    P[1, 1] += qa * t + qb * t3 / 3.0
    P[0, 2] += -qb * t3 / 6.0
    P[2, 0] += -qb * t3 / 6.0
    P[1, 2] += -qb * t2 / 2.0
    P[2, 1] += -qb * t2 / 2.0
    P[2, 2] += qb * t


@inline_kernel
def _predict_attitude(P, t, gyro_psd, bias_psd):
    """Advance one axis's (dtheta, db_g) covariance ``P`` (2, 2) by ``t`` s:
    ``F = [[1, -t], [0, 1]]``, gyro noise of density ``gyro_psd``, a bias walk of
    ``bias_psd``."""
    p00, p01, p11 = P[0, 0], P[0, 1], P[1, 1]
    a00 = p00 - 2.0 * t * p01 + t * t * p11
    a01 = p01 - t * p11
    t2 = t * t
    P[0, 0] = a00 + gyro_psd * t + bias_psd * t2 * t / 3.0
    P[0, 1] = a01 - bias_psd * t2 / 2.0
    P[1, 0] = P[0, 1]
    P[1, 1] = p11 + bias_psd * t


@inline_kernel
def _propagate(pos, vel, quat, i, gyro_bias, accel_bias, sample, dt):
    """Drive UAV ``i``'s nominal state (rows of ``pos``, ``vel``, ``quat``) over ``dt`` s by
    one IMU ``sample`` (6,) with the biases of the filter."""
    w, x, y, z = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
    f0, f1, f2 = sample[3], sample[4], sample[5]
    a0, a1, a2 = rotate_vector(w, x, y, z, f0, f1, f2)  # a = R(q) f + g - b_a
    a2 -= GRAVITY_M_S2
    for c in range(3):
        acc = (a0 if c == 0 else (a1 if c == 1 else a2)) - accel_bias[i, c]
        pos[i, c] += vel[i, c] * dt + 0.5 * acc * dt * dt
        vel[i, c] += acc * dt
    rotate_quat(
        quat,
        i,
        (sample[0] - gyro_bias[i, 0]) * dt,
        (sample[1] - gyro_bias[i, 1]) * dt,
        (sample[2] - gyro_bias[i, 2]) * dt,
    )


@kernel
def _start(params, es, readings):
    """Every filter from the first frames (the UAVs at rest, biases unknown)."""
    n = readings.frame_pos.shape[0]
    for i in range(n):
        for c in range(3):
            es.pos[i, c] = readings.frame_pos[i, c]
            es.vel[i, c] = 0.0
            es.accel_bias[i, c] = 0.0
            es.gyro_bias[i, c] = 0.0
        for c in range(4):
            es.quat[i, c] = readings.frame_quat[i, c]
        _reset_covariance(params, es, i, True)
        es.last_fix_s[i] = readings.frame_time[i]
        _copy_output(es, i)
    es.started[0] = True


@kernel
def _reset_covariance(params, es, i, biases):
    """UAV ``i``'s covariance as at a fresh start (its position and attitude those of a
    frame); ``biases``: the bias and velocity blocks too."""
    for c in range(3):
        P = es.cov_translation[i, c]
        A = es.cov_attitude[i, c]
        for r in range(3):
            for k in range(3):
                if r == 0 or k == 0 or biases:
                    P[r, k] = 0.0
        P[0, 0] = params.position_var
        for r in range(2):
            for k in range(2):
                if r == 0 or k == 0 or biases:
                    A[r, k] = 0.0
        A[0, 0] = params.attitude_var
        if biases:
            P[1, 1] = 0.01  # (0.1 m/s)^2: at rest, to within what the first frames show
            P[2, 2] = params.accel_bias_var
            A[1, 1] = params.gyro_bias_var
    es.cov_age_s[i] = 0.0


@inline_kernel
def _copy_output(es, i):
    for c in range(3):
        es.out_pos[i, c] = es.pos[i, c]
        es.out_vel[i, c] = es.vel[i, c]
    for c in range(4):
        es.out_quat[i, c] = es.quat[i, c]


@inline_kernel
def _attitude_innovation(quat, i, mw, mx, my, mz):
    """The body-frame rotation vector (rad) from UAV ``i``'s attitude to a measured one."""
    w, x, y, z = quat_multiply(quat[i, 0], -quat[i, 1], -quat[i, 2], -quat[i, 3], mw, mx, my, mz)
    sign = 1.0 if w >= 0.0 else -1.0
    return 2.0 * sign * x, 2.0 * sign * y, 2.0 * sign * z


@inline_kernel
def _tilt_psd(params, es, i, age):
    """(m/s^2)^2/Hz: the share of UAV ``i``'s horizontal acceleration error that its attitude
    error gives, as white noise. The accelerometer's specific force (about g) is turned into
    the world frame with the estimated attitude, so a tilt error ``dtheta`` reads as a
    horizontal acceleration ``g dtheta``; with the tilt error's variance ``P`` and its
    correlation time ``tau = P / q_g`` (the attitude filter's own time constant, between one
    frame period and TILT_TAU_MAX_S), that is a noise of density ``2 g^2 P tau``."""
    if not params.tilt_coupling:
        return 0.0
    tilt_var = 0.5 * (es.cov_attitude[i, 0, 0, 0] + es.cov_attitude[i, 1, 0, 0])
    tau = max(age, min(TILT_TAU_MAX_S, tilt_var / max(params.gyro_psd, 1e-30)))
    return 2.0 * GRAVITY_M_S2 * GRAVITY_M_S2 * tilt_var * tau


@inline_kernel
def _fuse(params, es, readings, i):
    """Fuse UAV ``i``'s arriving frame into the delayed state, or reject it; returns whether
    the state changed."""
    age = es.cov_age_s[i]
    tilt_psd = _tilt_psd(params, es, i, age)
    for c in range(3):
        accel_psd = params.accel_psd + (tilt_psd if c < 2 else 0.0)
        _predict_translation(
            es.cov_translation[i, c], es.scratch, age, accel_psd, params.accel_bias_psd
        )
        _predict_attitude(es.cov_attitude[i, c], age, params.gyro_psd, params.gyro_bias_psd)
    es.cov_age_s[i] = 0.0
    mq = readings.frame_quat[i]
    d0, d1, d2 = _attitude_innovation(es.quat, i, mq[0], mq[1], mq[2], mq[3])
    nis = 0.0
    for c in range(3):
        nu = readings.frame_pos[i, c] - es.pos[i, c]
        nis += nu * nu / (es.cov_translation[i, c, 0, 0] + params.position_var)
        d = d0 if c == 0 else (d1 if c == 1 else d2)
        nis += d * d / (es.cov_attitude[i, c, 0, 0] + params.attitude_var)
    es.nis[i] = nis
    health = es.health
    if nis > params.gate_nis:
        if readings.frame_time[i] - es.last_fix_s[i] < params.reset_after_s:
            health.frames_rejected[i] += 1
            return False
        # rejected for too long: the filter, not the frame, is wrong; start over on it
        health.resets[i] += 1
        for c in range(3):
            es.pos[i, c] = readings.frame_pos[i, c]
        rotate_quat(es.quat, i, d0, d1, d2)
        _reset_covariance(params, es, i, False)
        es.last_fix_s[i] = readings.frame_time[i]
        return True
    for c in range(3):
        P = es.cov_translation[i, c]
        s = P[0, 0] + params.position_var
        nu = readings.frame_pos[i, c] - es.pos[i, c]
        k0, k1, k2 = P[0, 0] / s, P[1, 0] / s, P[2, 0] / s
        for r in range(3):
            kr = k0 if r == 0 else (k1 if r == 1 else k2)
            for k in range(3):
                kk = k0 if k == 0 else (k1 if k == 1 else k2)
                P[r, k] -= kr * kk * s
        dp, dv, db = k0 * nu, k1 * nu, k2 * nu
        es.pos[i, c] += dp
        es.vel[i, c] += dv
        es.accel_bias[i, c] += db
    fix0 = fix1 = fix2 = 0.0  # the attitude's correction (body frame, rad)
    for c in range(3):
        A = es.cov_attitude[i, c]
        s = A[0, 0] + params.attitude_var
        d = d0 if c == 0 else (d1 if c == 1 else d2)
        k0, k1 = A[0, 0] / s, A[1, 0] / s
        A[0, 0] -= k0 * k0 * s
        A[0, 1] -= k0 * k1 * s
        A[1, 0] = A[0, 1]
        A[1, 1] -= k1 * k1 * s
        es.gyro_bias[i, c] += k1 * d
        if c == 0:
            fix0 = k0 * d
        elif c == 1:
            fix1 = k0 * d
        else:
            fix2 = k0 * d
    rotate_quat(es.quat, i, fix0, fix1, fix2)
    health.frames_accepted[i] += 1
    es.last_fix_s[i] = readings.frame_time[i]
    return True


@inline_kernel
def estimate_states(params, es, signals):
    """One step of every UAV's filter (the state estimator's box of the loop; ``signals`` an
    :class:`~tetherlift.contracts.EstimatorSignals`): take the step's IMU samples and
    arriving frames from ``signals.readings``, write each UAV's state now into
    ``signals.obs`` (position, velocity, Euler angles and rates, body rates, and the time).
    A disabled estimator (ideal sensors) does nothing. Returns 0 (LoopStatus.OK)."""
    if not params.enabled:
        return 0
    readings, obs = signals.readings, signals.obs
    n = readings.gyro.shape[0]
    if not es.started[0]:
        _start(params, es, readings)
    slots = es.imu.shape[0]
    step = es.steps[0]
    head = step % slots
    for i in range(n):
        for c in range(3):
            es.imu[head, i, c] = readings.gyro[i, c]
            es.imu[head, i, 3 + c] = readings.accel[i, c]
    dt = params.dt
    delayed = step - params.latency_steps  # the sample that drives the delayed horizon
    for i in range(n):
        if delayed >= 1:
            _propagate(
                es.pos,
                es.vel,
                es.quat,
                i,
                es.gyro_bias,
                es.accel_bias,
                es.imu[delayed % slots, i],
                dt,
            )
            es.cov_age_s[i] += dt
        first = step  # the output takes the newest sample, or, when a frame changed the
        # delayed state, starts again from it through the samples since its horizon
        if readings.frame_new[i] and step >= 1 and _fuse(params, es, readings, i):
            _copy_output(es, i)
            first = delayed + 1
        for sample in range(max(first, 1), step + 1):
            _propagate(
                es.out_pos,
                es.out_vel,
                es.out_quat,
                i,
                es.gyro_bias,
                es.accel_bias,
                es.imu[sample % slots, i],
                dt,
            )
        es.health.fix_age_s[i] = readings.time[0] - es.last_fix_s[i]
        q = es.out_quat[i]
        wx = readings.gyro[i, 0] - es.gyro_bias[i, 0]
        wy = readings.gyro[i, 1] - es.gyro_bias[i, 1]
        wz = readings.gyro[i, 2] - es.gyro_bias[i, 2]
        roll, pitch, yaw, droll, dpitch, dyaw = euler_and_rates_from_quat(
            q[0], q[1], q[2], q[3], wx, wy, wz
        )
        for c in range(3):
            obs.uav_pos[i, c] = es.out_pos[i, c]
            obs.uav_vel[i, c] = es.out_vel[i, c]
        obs.euler[i, 0], obs.euler[i, 1], obs.euler[i, 2] = roll, pitch, yaw
        obs.euler_rate[i, 0], obs.euler_rate[i, 1], obs.euler_rate[i, 2] = droll, dpitch, dyaw
        obs.body_rate[i, 0], obs.body_rate[i, 1], obs.body_rate[i, 2] = wx, wy, wz
    obs.time[0] = readings.time[0]
    es.steps[0] = step + 1
    return 0


def position_velocity_covariance(params: EstimatorParams, es: EstimatorState) -> np.ndarray:
    """(n, 3, 2, 2): each UAV's and axis's covariance of (position, velocity) now, m and m/s
    (the delayed covariance advanced to the output's time; for consistency checks)."""
    out = np.empty((es.pos.shape[0], 3, 2, 2))
    scratch = np.zeros((3, 3))
    lead = params.latency_steps * params.dt
    for i in range(es.pos.shape[0]):
        for c in range(3):
            P = es.cov_translation[i, c].copy()
            _predict_translation(
                P, scratch, es.cov_age_s[i] + lead, params.accel_psd, params.accel_bias_psd
            )
            out[i, c] = P[:2, :2]
    return out
