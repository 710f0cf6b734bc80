"""The flight stack on the truth simulator: hold, track, unknown payloads and cables."""

import numpy as np
import pytest

from tests.conftest import PAPER_UAVS, paper_simulator, ring
from tetherlift.control import ControlGains
from tetherlift.loop import ClosedLoop
from tetherlift.plan.scripted import FormationTranslation
from tetherlift.runlog import RunLog
from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam
from tetherlift.sim.sensors import MotionCapture

CABLE_MODELS = ["inextensible", "elastic"]
PAYLOAD_KG = 6.0
WEIGHT_N = PAYLOAD_KG * GRAVITY_M_S2


def position_error(log: RunLog) -> np.ndarray:
    """(k, n) m, distance of each UAV from its reference."""
    return np.linalg.norm(log.uav_pos - log.ref_pos, axis=2)


def estimate_rms(log: RunLog, after_s: float) -> float:
    """RMS of T^ - T over UAVs and axes after ``after_s`` s, N."""
    err = log.tension_est - log.tension
    return float(np.sqrt(np.mean(err[log.time > after_s] ** 2)))


@pytest.mark.parametrize("cable_model", CABLE_MODELS)
def test_hold_paper_team(cable_model):
    log = ClosedLoop(paper_simulator(cable_model)).run(20.0)
    t = log.time
    assert estimate_rms(log, 3.0) < 0.02 * WEIGHT_N
    err = position_error(log)
    assert err[t > 12.0].max() < 0.05
    assert err[-1].max() < 0.01
    attitude = np.abs(log.euler - log.euler_d)
    assert attitude[t > 12.0].max() < 2e-3
    assert attitude[t > 12.0].max() < 0.1 * attitude[t < 2.0].max()
    assert not log.saturated.any(), "a thrust, tilt or torque limit was hit"
    assert log.thrust.max() < UavTeam.build(4, mass=4.0).thrust_max[0]


@pytest.mark.parametrize("cable_model", CABLE_MODELS)
def test_track_a_formation_translation(cable_model):
    motion = FormationTranslation(
        direction=(0.3, 1.0, 0.1), distance_m=20.0, speed_m_s=1.5, ramp_s=4.0, start_s=5.0
    )
    log = ClosedLoop(paper_simulator(cable_model), reference=motion).run(motion.end_s + 5.0)
    err = position_error(log)
    moving = log.time >= motion.start_s
    assert np.sqrt(np.mean(err[moving] ** 2)) < 0.10
    # the team really moved, and stopped on the shifted formation
    shift = log.uav_pos[-1] - PAPER_UAVS
    assert np.allclose(shift, 20.0 * np.array(motion.direction), atol=0.05)
    assert np.abs(log.uav_vel[-1]).max() < 0.05


@pytest.mark.parametrize("cable_model", CABLE_MODELS)
@pytest.mark.parametrize(
    ("lift_fraction", "cable_m"), [(0.002, 0.5), (0.3, 2.0), (0.8, 5.0), (0.8, 0.5), (0.5, 12.0)]
)
def test_unknown_payloads_and_cables_same_gains(cable_model, lift_fraction, cable_m):
    """Nearly nothing to 80 % of the team's spare lift, cables from 0.5 m to 12 m."""
    team = UavTeam.build(4, mass=4.0)
    spare_n = float(np.sum(team.thrust_max - team.mass * GRAVITY_M_S2))
    mass = lift_fraction * spare_n / GRAVITY_M_S2
    radius = 0.4 * cable_m
    sim = Simulator(
        team,
        Payload(mass),
        Cables.build([cable_m] * 4, model=cable_model),
        uav_positions=ring(4, radius, 10.0, phase=0.3),
        payload_position=[0.0, 0.0, 10.0 - np.sqrt(cable_m**2 - radius**2)],
    )
    log = ClosedLoop(sim, ControlGains()).run(20.0)
    err = position_error(log)
    # Four cables on a point mass share the load through the UAVs' position errors only; with
    # a heavy payload on short cables the sharing drifts slowly, and the team holds within a
    # few centimetres rather than settling exactly.
    assert err[log.time > 15.0].max() < 0.075
    assert np.median(err[log.time > 15.0]) < 0.05
    assert estimate_rms(log, 3.0) < 0.02 * mass * GRAVITY_M_S2
    # the estimate recovers the (never given) payload weight
    lift = log.tension_est[-1, :, 2].sum()
    assert lift == pytest.approx(mass * GRAVITY_M_S2, rel=0.01)


@pytest.mark.parametrize("cable_model", CABLE_MODELS)
def test_payload_mass_jump_mid_run(cable_model):
    sim = paper_simulator(cable_model)
    loop = ClosedLoop(sim)
    first = loop.run(10.0)
    sim.set_payload_mass(2.0 * PAYLOAD_KG)
    second = loop.run(15.0)
    log = RunLog.concatenate([first, second])
    assert log.time[-1] == pytest.approx(25.0)
    assert np.all(np.diff(log.time) > 0)
    lift = second.tension_est[-1, :, 2].sum()
    assert lift == pytest.approx(2.0 * WEIGHT_N, rel=0.01)
    assert position_error(second)[second.time > 22.0].max() < 0.05
    assert estimate_rms(second, 13.0) < 0.02 * 2.0 * WEIGHT_N


@pytest.mark.parametrize(
    ("l2", "rms_share", "correlation"),
    [(20.0, 0.35, 0.9), (100.0, 0.7, 0.75)],
)
def test_desired_attitude_rates_follow_the_derivative_of_the_desired_attitude(
    l2, rms_share, correlation
):
    """In closed loop the analytic rates rest on the model-based acceleration estimate
    (exact in ``test_position_law``); its error ``(C_p + R_p + L1) (T^ - T)`` leaves them
    within a third of the true derivative under the literal paper gains (L2 = 20), and within
    70 % under the faster default observer (measured: 30 % and 61 %), with no
    differentiation noise."""
    motion = FormationTranslation(distance_m=10.0, speed_m_s=1.5, ramp_s=3.0, start_s=4.0)
    gains = ControlGains(observer_l2_per_s2=l2)
    log = ClosedLoop(paper_simulator("inextensible"), gains, reference=motion).run(
        motion.end_s, log_every=1
    )
    # A slack-to-taut snap steps T^ and so the desired attitude: no rate describes a step, so
    # the 20 ms around each snap are left out.
    snap = np.convolve(log.impulse.max(axis=1) > 1e-6, np.ones(41), mode="same") > 0
    k = (log.time > 4.0) & ~snap
    numeric = np.gradient(log.euler_d[:, :, :2], log.time, axis=0)[k].ravel()
    analytic = log.euler_rate_d[:, :, :2][k].ravel()
    assert np.abs(analytic).max() > 0.05  # the motion tilts the team
    rms_error = np.sqrt(np.mean((numeric - analytic) ** 2))
    assert rms_error < rms_share * np.sqrt(np.mean(numeric**2))
    assert np.corrcoef(numeric, analytic)[0, 1] > correlation


def test_rigid_body_torques_fly_an_so3_airframe():
    sim = paper_simulator("inextensible", attitude_model="so3")
    log = ClosedLoop(sim, ControlGains(rigid_body_torque=True)).run(20.0)
    assert position_error(log)[log.time > 12.0].max() < 0.05
    assert estimate_rms(log, 3.0) < 0.02 * WEIGHT_N


def test_hold_with_noisy_delayed_motion_capture():
    sensors = MotionCapture(
        position_noise_m=1e-3,
        velocity_noise_m_s=5e-3,
        attitude_noise_rad=1e-3,
        rate_noise_rad_s=5e-3,
        delay_steps=5,
        seed=3,
    )
    log = ClosedLoop(paper_simulator("inextensible"), sensors=sensors).run(20.0)
    assert position_error(log)[log.time > 12.0].max() < 0.05
    assert estimate_rms(log, 3.0) < 0.05 * WEIGHT_N
