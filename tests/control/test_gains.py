"""Conditions (17) and (19) on the gains: the paper's pass, violations are refused by name."""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from tetherlift.control import (
    ControlGains,
    FlightStack,
    GainConditionError,
    check_gains,
    condition_margins,
)
from tetherlift.control.gains import MAX_RATE_SCALE, formation_rate_scale, gain_notices
from tetherlift.errors import ConfigError
from tetherlift.vehicles import UavTeam

# The paper's K1 = K2 = 20 p' read literally (the default L2 is 100, see control.gains).
LITERAL_PAPER_GAINS = ControlGains(observer_l2_per_s2=(20.0, 20.0, 20.0))


@pytest.mark.parametrize(
    ("gains", "l2", "roots"),
    [
        # s^2 + 20 s + 20: roots -10 +- sqrt(80)
        (LITERAL_PAPER_GAINS, 20.0, [-10.0 - np.sqrt(80.0), -10.0 + np.sqrt(80.0)]),
        # s^2 + 20 s + 100: a double root at -10
        (ControlGains(), 100.0, [-10.0]),
    ],
)
def test_paper_gains_satisfy_both_conditions(gains, l2, roots):
    margins = check_gains(gains, 4.0)
    # Independent check of the margin: per-axis 2x2 Lyapunov equation.
    A = np.array([[-20.0, 1.0], [-l2, 0.0]])
    P = solve_continuous_lyapunov(A.T, -np.eye(2))
    assert margins.observer_margin == pytest.approx(1.0 - np.linalg.norm(P[:, 1]), rel=1e-9)
    # 1 / (4 min(R_p) m^2) with min(R_p) = 0.8, m = 4 kg
    assert margins.combined_margin == pytest.approx(margins.observer_margin - 1.0 / 51.2)
    assert np.all(margins.observer_eigenvalues.real < 0.0)
    found = sorted(set(np.round(margins.observer_eigenvalues.real, 4)))
    assert found == pytest.approx(roots, abs=1e-3)


@pytest.mark.parametrize(
    ("gains", "reason", "field"),
    [
        (ControlGains(observer_l1_per_s=(20.0, -1.0, 20.0)), "not Hurwitz", "observer_l1_per_s[1]"),
        (
            ControlGains(observer_l2_per_s2=(20.0, 20.0, 0.0)),
            "not Hurwitz",
            "observer_l2_per_s2[2]",
        ),
        (ControlGains(position_r=(1.0, 0.0, 0.8)), "Theorem 2", "position_r[1]"),
        (ControlGains(position_c=(2.0, 2.0, 0.0)), "Theorem 2", "position_c[2]"),
        (ControlGains(attitude_r=(5.0, 5.0, -1.0)), "Theorem 3", "attitude_r[2]"),
    ],
)
def test_certainly_unstable_gains_are_refused_by_name(gains, reason, field):
    with pytest.raises(GainConditionError) as err:
        check_gains(gains, 4.0)
    assert reason in str(err.value)
    assert field in str(err.value)


@pytest.mark.parametrize(
    ("gains", "condition"),
    [
        (ControlGains(observer_l1_per_s=0.1, observer_l2_per_s2=1.0), "(17)"),
        (ControlGains(position_r=(1.0, 0.01, 0.8)), "(19)"),
    ],
)
def test_unmet_sufficient_conditions_warn_with_their_margin(gains, condition):
    margins = check_gains(gains, 4.0)  # not refused
    notices = gain_notices(margins, 4.0)
    assert any(condition in n and "warning" in n for n in notices)
    assert gain_notices(check_gains(ControlGains(), 4.0), 4.0) == []


def test_condition_19_depends_on_the_uav_mass():
    # (17) holds for the paper's observer gains, but 1 - ||P gamma|| = 0.274 is less than
    # 1 / (4 * 0.8 * m^2) = 0.3125 for a 1 kg UAV: (19) fails; faster observer gains restore it,
    # and at 0.5 kg (1.25 > 1) no observer gains can.
    assert condition_margins(LITERAL_PAPER_GAINS, 1.0).observer_margin > 0.0
    assert condition_margins(LITERAL_PAPER_GAINS, 1.0).combined_margin < 0.0
    notices = gain_notices(check_gains(LITERAL_PAPER_GAINS, 1.0), 1.0)
    assert len(notices) == 1 and "(19)" in notices[0] and "1 kg" in notices[0]
    fast = ControlGains(observer_l1_per_s=40.0, observer_l2_per_s2=400.0)
    assert condition_margins(fast, 1.0).combined_margin > 0.0
    assert condition_margins(fast, 0.5).combined_margin < 0.0


def test_the_flight_stack_refuses_unstable_gains_and_flies_a_40_g_team_with_a_warning():
    with pytest.raises(GainConditionError, match="not Hurwitz"):
        FlightStack(UavTeam.build(4), ControlGains(observer_l1_per_s=-5.0))
    stack = FlightStack(UavTeam.build(4, mass=0.04, inertia=(1.4e-5, 1.4e-5, 2.2e-5)))
    assert stack.margins.combined_margin < 0.0
    assert any("(19)" in n for n in stack.notices)


def _ring(radius_m: float, n: int = 4) -> np.ndarray:
    angle = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([radius_m * np.cos(angle), radius_m * np.sin(angle), np.ones(n)])


def test_a_team_smaller_than_the_papers_lab_team_flies_faster_rates():
    assert formation_rate_scale(_ring(0.52)) == 1.0  # the paper's lab triangle
    assert formation_rate_scale(_ring(6.9)) == 1.0  # the paper's simulation
    assert formation_rate_scale(_ring(0.125)) == pytest.approx(2.0)  # sqrt(0.5 / 0.125)
    assert formation_rate_scale(_ring(0.001)) == MAX_RATE_SCALE
    small = ControlGains().for_team(_ring(0.125))
    assert small.position_c == pytest.approx((4.0,) * 3)
    assert small.position_r == pytest.approx((2.0, 1.6, 1.6))
    assert small.attitude_r == pytest.approx((10.0,) * 3)
    assert small.observer_l1_per_s == pytest.approx((40.0,) * 3)
    assert small.observer_l2_per_s2 == pytest.approx((400.0,) * 3)  # still critically damped
    assert small.rate_scale == 1.0 and small.for_team(_ring(0.125)) == small
    assert ControlGains(rate_scale=1.0).for_team(_ring(0.125)).position_c == (2.0, 2.0, 2.0)
    assert ControlGains().for_team(None) == ControlGains(rate_scale=1.0)
    stack = FlightStack(UavTeam.build(4, mass=0.1), dt=1e-3, start_positions=_ring(0.125))
    assert stack.params.position_c == pytest.approx([4.0, 4.0, 4.0])
    with pytest.raises(ConfigError, match=r"controller\.rate_scale"):
        ControlGains(rate_scale=0.0)
