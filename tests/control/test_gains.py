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
    ("gains", "condition", "field"),
    [
        (ControlGains(observer_l1_per_s=(20.0, -1.0, 20.0)), "(17)", "observer_l1_per_s[1]"),
        (ControlGains(observer_l2_per_s2=(20.0, 20.0, 0.0)), "(17)", "observer_l2_per_s2[2]"),
        (ControlGains(observer_l1_per_s=0.1, observer_l2_per_s2=1.0), "(17)", "observer gains"),
        (ControlGains(position_r=(1.0, 0.0, 0.8)), "(19)", "position_r[1]"),
        (ControlGains(position_r=(1.0, 0.01, 0.8)), "(19)", "min(R_p)"),
        (ControlGains(position_c=(2.0, 2.0, 0.0)), "(19)", "position_c[2]"),
        (ControlGains(attitude_r=(5.0, 5.0, -1.0)), "Theorem 3", "attitude_r[2]"),
    ],
)
def test_violations_are_refused_naming_the_condition(gains, condition, field):
    with pytest.raises(GainConditionError) as err:
        check_gains(gains, 4.0)
    assert condition in str(err.value)
    assert field in str(err.value)


def test_condition_19_depends_on_the_uav_mass():
    # (17) holds for the paper's observer gains, but 1 - ||P gamma|| = 0.274 is less than
    # 1 / (4 * 0.8 * m^2) = 0.3125 for a 1 kg UAV: (19) fails; faster observer gains restore it,
    # and at 0.5 kg (1.25 > 1) no observer gains can.
    assert condition_margins(LITERAL_PAPER_GAINS, 1.0).observer_margin > 0.0
    with pytest.raises(GainConditionError, match=r"\(19\).*1\.0 kg"):
        check_gains(LITERAL_PAPER_GAINS, 1.0)
    fast = ControlGains(observer_l1_per_s=40.0, observer_l2_per_s2=400.0)
    check_gains(fast, 1.0)
    with pytest.raises(GainConditionError, match=r"\(19\)"):
        check_gains(fast, 0.5)


def test_the_flight_stack_checks_its_gains():
    with pytest.raises(GainConditionError, match=r"\(17\)"):
        FlightStack(UavTeam.build(4), ControlGains(observer_l1_per_s=-5.0))
