"""The loss monitor: a cable that stops carrying among carrying ones, and a UAV that asks for
all its thrust and still falls behind, are called lost within their windows; a team-wide
transient and a slow UAV are not."""

import numpy as np
import pytest

from tests.conftest import ring
from tetherlift.contracts import MonitorSignals, make_estimate_arrays, make_observation_arrays
from tetherlift.control.reference import hold_reference
from tetherlift.estimation.loss_monitor import LossCause, LossMonitor, watch_losses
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
    monitor = LossMonitor(settle_s=1.0)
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
