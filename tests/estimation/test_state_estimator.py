"""The state estimator: the same numbers as filterpy's Kalman filter on linear data, consistent
(NEES within chi-square bounds) on simulated flights, outlier bursts gated out, dropouts
coasted through."""

from dataclasses import replace

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter
from scipy.stats import chi2

from tests.conftest import ring
from tetherlift.contracts import (
    EstimatorSignals,
    SensorSignals,
    make_observation_arrays,
    make_sensor_readings,
)
from tetherlift.estimation.state_estimator import (
    StateEstimator,
    estimate_states,
    position_velocity_covariance,
)
from tetherlift.loop import ClosedLoop
from tetherlift.plan.scripted import FormationTranslation
from tetherlift.sim import Cables, Payload, Simulator, UavTeam
from tetherlift.sim.sensors import LabSensors, observe

G = 9.81
DT = 1e-3


def _translation_model(t, qa, qb):
    """F, Q of one axis's (p, v, b) over t s, written out independently of the kernel."""
    F = np.array([[1.0, t, -0.5 * t * t], [0.0, 1.0, -t], [0.0, 0.0, 1.0]])
    Qa = qa * np.array([[t**3 / 3, t**2 / 2, 0.0], [t**2 / 2, t, 0.0], [0.0, 0.0, 0.0]])
    Qb = qb * np.array(
        [
            [t**5 / 20, t**4 / 8, -(t**3) / 6],
            [t**4 / 8, t**3 / 3, -(t**2) / 2],
            [-(t**3) / 6, -(t**2) / 2, t],
        ]
    )
    return F, Qa + Qb


def test_on_linear_data_the_filter_is_filterpys_kalman_filter_to_1e_9():
    # one UAV that never turns (gyro zero, attitude level: the translation is linear), its
    # accelerometer reading a known acceleration plus a bias, frames at 200 Hz, no latency
    estimator = StateEstimator(
        mocap_latency_s=0.0,
        position_noise_m=0.002,
        accel_noise_density=0.02,
        accel_bias_walk=0.01,
        tilt_coupling=False,
    )
    params, state = estimator.build(1, DT)
    readings, obs = make_sensor_readings(1), make_observation_arrays(1, 0)
    rng = np.random.default_rng(7)
    steps, every = 1500, 5
    t = np.arange(steps + 1) * DT
    true_acc = np.stack([np.sin(t), 0.5 * np.cos(2 * t), 0.2 * np.sin(3 * t)], axis=1)
    bias = np.array([0.1, -0.05, 0.08])
    truth = np.zeros((steps + 1, 2, 3))  # position and velocity, driven as the filter is
    truth[0, 0] = (0.5, -0.2, 1.0)
    for k in range(1, steps + 1):
        p, v = truth[k - 1]
        truth[k] = (p + v * DT + 0.5 * true_acc[k] * DT * DT, v + true_acc[k] * DT)
    frames = truth[:, 0] + rng.normal(0.0, 0.002, (steps + 1, 3))
    filters = []
    for c in range(3):
        kf = KalmanFilter(dim_x=3, dim_z=1)
        kf.x = np.array([[frames[0, c]], [0.0], [0.0]])
        kf.P = np.diag([params.position_var, 0.01, params.accel_bias_var])
        kf.F, kf.Q = _translation_model(DT, params.accel_psd, params.accel_bias_psd)
        kf.B = np.array([[0.5 * DT * DT], [DT], [0.0]])
        kf.H = np.array([[1.0, 0.0, 0.0]])
        kf.R = np.array([[params.position_var]])
        filters.append(kf)
    worst_x = worst_p = 0.0
    for k in range(steps + 1):
        readings.time[0] = t[k]
        readings.gyro[0] = 0.0
        readings.accel[0] = true_acc[k] + bias + np.array([0.0, 0.0, G])
        readings.frame_new[0] = k % every == 0
        readings.frame_time[0] = t[k]
        readings.frame_pos[0] = frames[k]
        readings.frame_quat[0] = (1.0, 0.0, 0.0, 0.0)
        estimate_states(params, state, EstimatorSignals(readings, obs))
        if k == 0:
            continue
        for c, kf in enumerate(filters):
            kf.predict(u=np.array([[true_acc[k, c] + bias[c]]]))
            if k % every == 0:
                kf.update(np.array([[frames[k, c]]]))
                P = state.cov_translation[0, c]
                worst_p = max(worst_p, np.abs(P - kf.P).max())
            x = (state.pos[0, c], state.vel[0, c], state.accel_bias[0, c])
            worst_x = max(worst_x, np.abs(np.array(x) - kf.x.ravel()).max())
    assert worst_x < 1e-9 and worst_p < 1e-9
    # and the filter found the bias it was not told, and the motion
    np.testing.assert_allclose(state.accel_bias[0], bias, atol=0.02)
    np.testing.assert_allclose(state.vel[0], truth[-1, 1], atol=0.01)
    assert state.health.frames_accepted[0] == steps // every
    assert state.health.frames_rejected[0] == 0


def _flying_loop(sensors: LabSensors, estimator: StateEstimator | None = None) -> ClosedLoop:
    n = 3
    sim = Simulator(
        UavTeam.build(n),
        Payload(1.5),
        Cables.build(np.full(n, 3.0)),
        uav_positions=ring(n, 1.5, 6.0),
        payload_position=(0.0, 0.0, 6.0 - np.sqrt(3.0**2 - 1.5**2)),
    )
    reference = FormationTranslation(
        direction=(2.0, 1.0, 0.5), distance_m=3.0, ramp_s=1.0, start_s=0.5
    )
    return ClosedLoop(sim, sensors=sensors, reference=reference, estimator=estimator)


def _estimate_now(loop: ClosedLoop):
    """One more sensing and estimation step on the simulator's current state: the estimate
    and its covariance at the same instant as the truth."""
    model, st = loop.sim.arrays
    readings, obs = loop.signals.readings, loop.signals.obs
    observe(*loop.sensor, SensorSignals(model, st, readings, obs))
    estimate_states(*loop.estimator, EstimatorSignals(readings, obs))
    cov = position_velocity_covariance(*loop.estimator)
    truth = np.stack([st.uav_pos, st.uav_vel], axis=2)  # (n, 3, 2)
    estimate = np.stack([obs.uav_pos, obs.uav_vel], axis=2)
    return estimate - truth, cov


def _mean_nees(runs: int, estimator: StateEstimator | None = None):
    """The mean NEES of (position, velocity) over ``runs`` flights with independent sensor
    noise, at t = 2 s (moving, with a latency of 5 steps), every UAV and axis, and the
    chi-square bounds (99 %) it should lie within."""
    nees = []
    for seed in range(runs):
        loop = _flying_loop(LabSensors(seed=seed), estimator)
        loop.run(2.0, log_every=100)
        error, cov = _estimate_now(loop)
        for i in range(error.shape[0]):
            for c in range(3):
                e = error[i, c]
                nees.append(e @ np.linalg.solve(cov[i, c], e))
    samples, dof = len(nees), 2
    low = chi2.ppf(0.005, samples * dof) / samples
    high = chi2.ppf(0.995, samples * dof) / samples
    return low, float(np.mean(nees)), high


def test_nees_on_simulated_flights_lies_within_chi_square_bounds():
    low, nees, high = _mean_nees(30)
    assert low <= nees <= high, (low, nees, high)
    # without the attitude error's share of the acceleration error it is overconfident
    uncoupled = StateEstimator.for_sensors(LabSensors())
    _, nees, high = _mean_nees(30, replace(uncoupled, tilt_coupling=False))
    assert nees > high


def test_outlier_bursts_are_gated_out_and_dropouts_coasted_through():
    faulty = LabSensors(outlier_rate=0.02, outlier_m=0.05, outlier_frames=3.0, seed=3)
    loop = _flying_loop(faulty)
    log = loop.run(3.0, log_every=1)
    error = np.linalg.norm(log.pos_est[1:] - log.uav_pos[:-1], axis=2)  # same instants
    health = loop.estimator.state.health
    # about 2 % of 600 frames per UAV start a burst of 3 on average: all of them rejected,
    # and the estimate never jumps toward an outlier
    assert np.all(health.frames_rejected >= 10) and np.all(health.resets == 0)
    assert error.max() < 0.005
    # without the gate, the same frames pull the estimate centimetres off
    ungated = _flying_loop(faulty)
    params, state = ungated.estimator
    ungated.estimator = (params._replace(gate_nis=np.inf), state)
    log = ungated.run(3.0, log_every=1)
    assert np.linalg.norm(log.pos_est[1:] - log.uav_pos[:-1], axis=2).max() > 0.01
    # a quarter of the frames lost: the IMU carries the estimate through the gaps
    lossy = _flying_loop(LabSensors(dropout_rate=0.25, seed=5))
    log = lossy.run(3.0, log_every=1)
    assert log.fix_age.max() > 0.012  # gaps of several frame periods happened
    assert np.linalg.norm(log.pos_est[1:] - log.uav_pos[:-1], axis=2).max() < 0.005


@pytest.mark.parametrize("latency_s", [0.0, 0.02])
def test_a_latency_the_filter_knows_costs_it_no_accuracy(latency_s):
    loop = _flying_loop(LabSensors(mocap_latency_s=latency_s, seed=11))
    log = loop.run(3.0, log_every=1)
    error = np.linalg.norm(log.pos_est[1:] - log.uav_pos[:-1], axis=2)
    assert np.sqrt(np.mean(error[500:] ** 2)) < 0.002


def test_the_attitude_written_out_is_that_of_the_quaternion_and_the_gyro():
    """The estimator's one-call Euler angles and rates agree with the angles' own
    definitions (scipy's ZYX angles, and the rates that rebuild the body rates)."""
    from scipy.spatial.transform import Rotation

    from tetherlift.rotations import euler_and_rates_from_quat

    rng = np.random.default_rng(3)
    for _ in range(200):
        angles = rng.uniform((-3.0, -1.4, -3.0), (3.0, 1.4, 3.0))
        x, y, z, w = Rotation.from_euler("ZYX", angles[::-1]).as_quat()
        rates = rng.normal(size=3)
        roll, pitch, yaw, *euler_rates = euler_and_rates_from_quat(w, x, y, z, *rates)
        assert np.allclose((roll, pitch, yaw), angles, atol=1e-9)
        # body rates from ZYX angle rates: w = (r' - s_p y', c_r p' + s_r c_p y',
        # -s_r p' + c_r c_p y')
        dr, dp, dy = euler_rates
        cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
        body = (dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy)
        assert np.allclose(body, rates, atol=1e-9)
