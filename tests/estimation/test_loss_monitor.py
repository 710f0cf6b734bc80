"""The loss monitor: a cable that stops carrying among carrying ones, and a UAV that asks for
all its thrust and still falls behind, are called lost within their windows; a team-wide
transient and a slow UAV are not."""

from types import SimpleNamespace

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tests.conftest import ring
from tetherlift.contracts import MonitorSignals, make_estimate_arrays, make_observation_arrays
from tetherlift.control.observer import estimate_tension, propagate_observer, start_observer
from tetherlift.control.reference import hold_reference
from tetherlift.estimation.loss_monitor import (
    CHECK_S,
    LossCause,
    LossMonitor,
    lines_spread,
    watch_losses,
)
from tetherlift.vehicles import UavTeam

DT = 1e-3
N = 5


def _team_hovering():
    team = UavTeam.build(N, mass=2.0)
    start = ring(N, 2.0, 5.0)
    obs, est = make_observation_arrays(N, 0), make_estimate_arrays(N)
    obs.uav_pos[:] = start
    obs.thrust_cmd[:] = team.weight * 1.2
    est.tension[:] = (0.0, 0.0, 8.0)
    return team, start, obs, est, hold_reference(start)


def _watch(monitor, team, start, obs, est, ref, seconds, change=None):
    """Run the monitor for ``seconds``; ``change(t)`` edits the signals at time t. Returns
    the params, the state and the time the first loss was called (None)."""
    mp, ms = monitor.build(team, start, DT)
    called = None
    for k in range(round(seconds / DT)):
        t = k * DT
        obs.time[0] = t
        if change is not None:
            change(t)
        looks = k % mp.check_steps == 0  # as the loop calls it
        if looks and watch_losses(mp, ms, MonitorSignals(obs, est, ref)) and called is None:
            called = t
    return mp, ms, called


def test_a_released_cable_is_called_lost_one_window_after_it_stops_carrying():
    team, start, obs, est, ref = _team_hovering()
    monitor = LossMonitor(settle_s=1.0)

    def release(t):
        if t >= 2.0:
            est.tension[3] = (0.0, 0.0, 0.02)  # noise, nothing carried

    _, ms, called = _watch(monitor, team, start, obs, est, ref, 8.0, release)
    assert called == pytest.approx(2.0 + monitor.cable_window_s, abs=0.02)
    assert ms.report.lost.tolist() == [False, False, False, True, False]
    assert ms.report.cause[3] == LossCause.CABLE
    assert ms.report.detected_at_s[3] == pytest.approx(called)


def _team_over_payload():
    """The hovering team with its cables meeting at a payload 4 m below the ring's centre
    (each estimate along the UAV's line to it: the geometry can tell where it hangs)."""
    team, start, obs, est, ref = _team_hovering()
    payload = np.array([0.0, 0.0, 1.0])
    away = start - payload
    est.tension[:] = 8.0 * away / np.linalg.norm(away, axis=1, keepdims=True)
    return team, start, obs, est, ref, payload


def test_a_released_cable_whose_uav_drifts_beyond_its_reach_is_called_within_two_seconds():
    team, start, obs, est, ref, payload = _team_over_payload()
    monitor = LossMonitor(settle_s=1.0)
    outward = (start[3] - payload) / np.linalg.norm(start[3] - payload)

    def release(t):  # nothing carried; the UAV drifts away from the payload at 0.3 m/s
        if t >= 2.0:
            est.tension[3] = 0.02 * outward
            obs.uav_pos[3] = start[3] + 0.3 * (t - 2.0) * outward

    _, ms, called = _watch(monitor, team, start, obs, est, ref, 8.0, release)
    assert 2.0 + monitor.confirm_s - CHECK_S <= called <= 2.0 + 2.0
    assert ms.report.lost.tolist() == [False, False, False, True, False]
    assert ms.report.cause[3] == LossCause.CABLE
    # the reach it learned while its cable carried is its distance from where the lines meet
    assert ms.reach_m[3] == pytest.approx(np.linalg.norm(start[3] - payload), rel=0.01)


def test_a_slack_cable_whose_uav_stays_within_its_reach_is_never_called():
    # a statically indeterminate team lets one cable go slack for good: its UAV is nearer
    # the payload than the cable is long, so the cable may still be tied; no call, however
    # long (the rule without the geometry calls it one window after the drop)
    team, start, obs, est, ref, payload = _team_over_payload()
    inward = (payload - start[3]) / np.linalg.norm(payload - start[3])

    def slackens(t):
        if t >= 2.0:
            est.tension[3] = 0.0
            obs.uav_pos[3] = start[3] + 0.3 * min(1.0, t - 2.0) * inward

    monitor = LossMonitor(settle_s=1.0)
    _, ms, called = _watch(
        monitor, team, start, obs, est, ref, 4.0 + monitor.cable_window_s, slackens
    )
    assert called is None and ms.slack_checks[3] > 0  # slack since a drop all along


@given(
    directions=hnp.arrays(np.float64, (6, 3), elements=st.floats(-1.0, 1.0)),
    weights=hnp.arrays(np.float64, 6, elements=st.floats(0.5, 10.0)),
    parallel=st.booleans(),
)
@settings(max_examples=200, deadline=None)
def test_the_lines_spread_is_one_less_the_largest_eigenvalue_of_their_mean_outer_product(
    directions, weights, parallel
):
    assume(np.linalg.norm(directions, axis=1).min() > 1e-3)
    if parallel:
        directions = np.outer(np.sign(directions[:, 0]) + 0.5, directions[0])
    tension = weights[:, None] * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    gamma = np.linalg.norm(tension, axis=1)
    unit = tension / gamma[:, None]
    mean = np.einsum("i,ij,ik->jk", gamma, unit, unit) / gamma.sum()
    report = SimpleNamespace(lost=np.zeros(6, dtype=bool))
    spread = lines_spread.py_func(
        SimpleNamespace(gamma=gamma, report=report), SimpleNamespace(tension=tension), 0.0
    )
    assert spread == pytest.approx(1.0 - np.linalg.eigvalsh(mean).max(), abs=1e-9)


def test_a_slack_spell_shorter_than_the_window_a_cable_never_loaded_and_no_load_are_no_loss():
    team, start, obs, est, ref = _team_hovering()

    def slack_then_taut(t):
        est.tension[1] = (0.0, 0.0, 0.0 if 2.0 <= t < 4.0 else 8.0)  # 2 s < the 3 s window

    assert (
        _watch(LossMonitor(settle_s=1.0), team, start, obs, est, ref, 8.0, slack_then_taut)[2]
        is None
    )
    # a cable slack from the start (a formation of five is statically indeterminate) fades
    # rather than drops: it is no loss however long it stays slack
    team, start, obs, est, ref = _team_hovering()
    est.tension[4] = 0.0
    assert _watch(LossMonitor(settle_s=1.0), team, start, obs, est, ref, 10.0)[2] is None
    est.tension[:] = 0.0  # nothing to carry (the payload on the ground): nobody is lost
    assert _watch(LossMonitor(settle_s=1.0), team, start, obs, est, ref, 8.0)[2] is None


def test_a_uav_at_full_thrust_falling_behind_is_lost_and_a_slow_one_is_not():
    team, start, obs, est, ref = _team_hovering()
    # the rule alone: these signals hold no velocities, so the thrust-loss CUSUM (which reads
    # them) is put out of reach
    monitor = LossMonitor(settle_s=1.0, thrust_trip=1e9)
    limit = monitor.follow_error_for(start)

    def rotors_stop(t):
        if t >= 2.0:  # falls at g below its reference, its controller asking for all
            obs.uav_pos[2, 2] = start[2, 2] - 0.5 * 9.81 * (t - 2.0) ** 2
            obs.thrust_cmd[2] = team.thrust_max[2]

    _, ms, called = _watch(monitor, team, start, obs, est, ref, 6.0, rotors_stop)
    off_at = 2.0 + np.sqrt(2.0 * limit / 9.81)
    assert called == pytest.approx(off_at + monitor.follow_window_s, abs=0.02)
    assert ms.report.cause[2] == LossCause.NOT_FOLLOWING and ms.report.lost.sum() == 1
    # the same error without the thrust at its limit (squeezing past a cylinder) is no loss
    team, start, obs, est, ref = _team_hovering()

    def lagging(t):
        if t >= 2.0:
            obs.uav_pos[2, 0] = start[2, 0] + 3.0 * limit

    assert _watch(monitor, team, start, obs, est, ref, 6.0, lagging)[2] is None
    # nor is an error the whole team shares (a transient of the formation)
    team, start, obs, est, ref = _team_hovering()
    obs.thrust_cmd[:] = team.thrust_max

    def all_behind(t):
        obs.uav_pos[:, 0] = start[:, 0] + (3.0 * limit if t >= 2.0 else 0.0)

    assert _watch(monitor, team, start, obs, est, ref, 6.0, all_behind)[2] is None


def _fly_with_observer(monitor, thrust_share, cable_force, seconds):
    """Five UAVs held level by their commands (thrust ``m g + 8`` N against a cable pulling
    8 N down), flown by ``m v' = s u e3 + m g - T`` with ``thrust_share(t)`` (n,) the share
    ``s`` of the command the rotors give and ``cable_force(t)`` the cables' true tensions
    ``T`` (n, 3) N, or (n,) N pulling straight down; each UAV's tension estimate from the
    tension observer on its commands. Returns the monitor's state and when it first called a
    loss (None)."""
    team, start, obs, est, ref = _team_hovering()
    mass, weight = team.mass, team.weight
    command = weight + 8.0
    obs.thrust_cmd[:] = command
    l1, l2 = np.full(3, 20.0), np.full(3, 100.0)
    xi1, xi2, rate = np.zeros((N, 3)), np.zeros((N, 3)), np.zeros((N, 3))
    start_observer(l1, l2, mass, obs.uav_vel, xi1, xi2)
    known = np.zeros((N, 3))
    known[:, 2] = command - weight
    est.tension[:] = (0.0, 0.0, 8.0)
    xi1[:, 2] += 8.0  # the estimate starts converged
    mp, ms = monitor.build(team, start, DT)
    called = None
    for k in range(round(seconds / DT)):
        t = k * DT
        obs.time[0] = t
        estimate_tension(l1, l2, mass, obs.uav_vel, xi1, xi2, est.tension, rate)
        looks = k % mp.check_steps == 0
        if looks and watch_losses(mp, ms, MonitorSignals(obs, est, ref)) and called is None:
            called = t
        propagate_observer(l1, l2, DT, known, est.tension, rate, xi1, xi2)
        tension = np.asarray(cable_force(t), dtype=float)
        if tension.ndim == 1:
            tension = np.column_stack([np.zeros(N), np.zeros(N), tension])
        force = -tension
        force[:, 2] += thrust_share(t) * command - weight
        obs.uav_vel[:] += force / mass[:, None] * DT
        obs.uav_pos[:] += obs.uav_vel * DT
    return ms, called


def test_a_uav_whose_rotors_stop_is_called_within_a_tenth_of_a_second_and_only_it():
    monitor = LossMonitor(settle_s=1.0)
    healthy, taut = np.ones(N), np.full(N, 8.0)

    def rotors_stop(t):
        share = healthy.copy()
        share[2] = 0.0 if t >= 2.0 else 1.0
        return share

    ms, called = _fly_with_observer(monitor, rotors_stop, lambda t: taut, 4.0)
    assert called is not None and 2.0 < called <= 2.0 + 0.1
    assert ms.report.lost.tolist() == [False, False, True, False, False]
    assert ms.report.cause[2] == LossCause.THRUST_LOST
    # rotors left with a tenth of their thrust are caught too; with 70 % the deficit stays
    # within the allowance until the tension estimate holds it (the not-following rule's)
    for share_left, lost in ((0.1, True), (0.7, False)):
        ms, called = _fly_with_observer(
            monitor,
            lambda t, s=share_left: np.where(np.arange(N) == 2, s if t >= 2.0 else 1.0, 1.0),
            lambda t: taut,
            4.0,
        )
        assert (called is not None) == lost and ms.report.lost.sum() == int(lost)


def test_a_cable_caught_taut_is_no_thrust_loss():
    # UAV 3's cable suddenly takes 45 % of its thrust more (a slack cable caught taut): its
    # tension estimate takes it up within a tenth of a second, and nobody is called lost
    thrust = 2.0 * 9.81 + 8.0

    def caught(t):
        pull = np.full(N, 8.0)
        pull[3] += 0.45 * thrust if t >= 2.0 else 0.0
        return pull

    ms, called = _fly_with_observer(LossMonitor(settle_s=1.0), lambda t: np.ones(N), caught, 4.0)
    assert called is None and ms.deficit_sum.max() < LossMonitor().thrust_trip
    # a cable caught at 45 degrees with as much as the whole thrust pulls from aside as much
    # as from below: no call; the same pull from straight below is one (the UAV falls at g)
    for angle, lost in ((np.pi / 4, False), (0.0, True)):

        def aside(t, angle=angle):
            pull = np.tile([0.0, 0.0, 8.0], (N, 1))
            if t >= 2.0:
                pull[3] += thrust * np.array([np.sin(angle), 0.0, np.cos(angle)])
            return pull

        ms, called = _fly_with_observer(LossMonitor(settle_s=1.0), lambda t: np.ones(N), aside, 4.0)
        assert (called is not None) == lost and ms.report.lost[3] == lost
