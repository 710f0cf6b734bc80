"""Gains of the tension observer and the two sliding-mode laws, and the conditions the
paper's theorems put on them.

Units
-----
The paper writes the observer gains as functions ``K1(v) = K2(v) = 20 v`` of the UAV velocity
and leaves their units open. Here they are rates: the observer (see
:mod:`tetherlift.control.observer`) is ``T^ = xi1 - m L1 v`` and ``Td^ = xi2 - m L2 v``, so
``K1(v) = -m L1 v``, ``K2(v) = -m L2 v``, with ``L1`` in 1/s and ``L2`` in 1/s^2; the paper's
literal values would be ``L1 = L2 = 20``. The default here is ``L1 = 20``, ``L2 = 100``: a
critically damped observer with a double pole at 10/s. The literal ``L2 = 20`` puts one pole
at 1.05/s, so an estimate takes seconds to settle. Every
built-in still reaches its target on it, but on paper-experiment-3uav the estimator's RMS
error grows from 0.066 N to 0.31 N, 8 % of the payload's weight, and fails the 2 % bound of
``tests/scenarios/test_scenarios.py::test_built_in_scenarios_meet_the_papers_claims``.
With these units the estimation errors ``e1 = T - T^`` and
``e2 = T' - Td^`` obey ``e1' = -L1 e1 + e2``, ``e2' = T'' - L2 e1`` whatever the UAV's mass.

Conditions
----------
(17) The printed condition ``-L - 0.5 ||gamma|| I > 0`` with ``L = [[-L1, I], [-L2, 0]]`` can
hold for no gains at all (the lower-right block of the symmetric part of ``-L`` is zero). Its
proof in Appendix A goes through with the weighted Lyapunov function ``V_T = rho^T P rho``,
``L^T P + P L = -I``: then ``V_T' <= -(1 - ||P gamma||_2) |rho|^2 + ||P gamma||_2 sigma_3^2``.
So (17) here is: ``L`` is Hurwitz (``L1, L2 > 0`` per axis) and ``1 - ||P gamma||_2 > 0``.

(19) Appendix B adds ``V_p = s^T s / 2``. With ``s' = -R_p s + e1 / m`` and Young's inequality
``s^T e1 / m <= (eps / 2) |s|^2 + |e1|^2 / (2 eps m^2)`` the sum ``V_p + V_T`` decays outside a
bounded set if ``R_p - (eps / 2) I > 0`` and ``1 - ||P gamma||_2 - 1 / (2 eps m^2) > 0``. The
paper takes ``eps = 1`` (hence its ``R_p - 0.5 I > 0``; its ``1 / (2 m)`` is not the same term
dimensionally). The best ``eps`` (just below ``2 min R_p``) gives the condition checked here:
``C_p > 0``, ``R_p > 0`` and ``1 - ||P gamma||_2 > 1 / (4 min(R_p) m^2)`` for the lightest UAV.
Any gains that meet the paper's form meet this one. Both conditions are sufficient, not
necessary, and depend on the units (SI here); the attitude law needs only ``C_a, R_a > 0``
(Theorem 3).

Teams smaller than the paper's
------------------------------
The paper's rates are for its own teams, the smallest of which (Section VI) flies a 0.9 m
triangle, R = 0.52 m about its centroid. A cable-suspended load swings on the time scale
sqrt(L / g), and a smaller team is a faster system: in its first second, before the
observer has found the tensions, the unknown pull of the payload moves each UAV by about the
same share of its cable's length whatever the scale, and a 0.4 m team of 0.12 kg UAVs
carrying 0.26 kg closes on itself by 0.26 m (its bodies touch) on the paper's rates. So by
default (``rate_scale=None``) every rate of the stack (L1, C_p, R_p, C_a, R_a; L2 by its
square) is multiplied by ``max(1, sqrt(LAB_RADIUS_M / R))``, R the RMS horizontal distance of
the start formation from its centroid (Froude's scaling, as in the planner's defaults), at
most :data:`MAX_RATE_SCALE`. Teams of the paper's lab size and larger fly the paper's rates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from tetherlift.errors import ConfigError
from tetherlift.validation import as_array, require_positive
from tetherlift.vehicles import formation_radius_m

AXES = ("x", "y", "z")
LAB_RADIUS_M = 0.5  # the paper's smallest team (Section VI): R = 0.52 m
MAX_RATE_SCALE = 3.0  # the fastest a small team's rates are made (L1 60/s at dt 1 ms)
RATE_FIELDS = ("observer_l1_per_s", "position_c", "position_r", "attitude_c", "attitude_r")


class GainConditionError(ConfigError):
    """The configured gains are certainly unstable; the message says which and why."""


@dataclass(frozen=True)
class ControlGains:
    """Gains of the flight stack, the same for every UAV (each entry per axis x, y, z or
    roll, pitch, yaw). Defaults are the paper's (Section V-A), except L2 (see above).

    Attributes
    ----------
    observer_l1_per_s, observer_l2_per_s2 : (3,) observer gains L1 (1/s) and L2 (1/s^2)
    position_c, position_r : (3,) C_p and R_p of the position law (18), 1/s
    attitude_c, attitude_r : (3,) C_a and R_a of the attitude law (20), 1/s
    max_tilt_rad : the commanded thrust vector is kept within this angle of vertical, and
        the thrust magnitude ``F_z / (cos(roll) cos(pitch))`` uses at least ``cos`` of it
    attitude_acc_filter_s : time constant (s) of the filter that differentiates the analytic
        desired attitude rates into desired attitude accelerations
    rigid_body_torque : if True, map the desired Euler accelerations to body torques through
        the full rigid-body model (``I (W a + W' chi') + w x I w``), for airframes whose
        attitude follows Euler's equation; if False (default), the paper's (20) for the
        Euler-angle model (1d)-(1f)
    rate_scale : the factor on every rate above (L2 by its square) when the stack is built
        (:meth:`for_team`); ``None`` (default): :func:`formation_rate_scale` of the team's
        start, 1 for a team of the paper's lab size or larger; ``1``: the rates as given
    """

    observer_l1_per_s: tuple[float, float, float] = (20.0, 20.0, 20.0)
    observer_l2_per_s2: tuple[float, float, float] = (100.0, 100.0, 100.0)
    position_c: tuple[float, float, float] = (2.0, 2.0, 2.0)
    position_r: tuple[float, float, float] = (1.0, 0.8, 0.8)
    attitude_c: tuple[float, float, float] = (2.0, 2.0, 2.0)
    attitude_r: tuple[float, float, float] = (5.0, 5.0, 5.0)
    max_tilt_rad: float = 0.7
    attitude_acc_filter_s: float = 0.02
    rigid_body_torque: bool = False
    rate_scale: float | None = None

    def __post_init__(self) -> None:
        for name in (
            "observer_l1_per_s",
            "observer_l2_per_s2",
            "position_c",
            "position_r",
            "attitude_c",
            "attitude_r",
        ):
            arr = as_array(f"controller.{name}", getattr(self, name), (3,))
            object.__setattr__(self, name, tuple(float(x) for x in arr))
        tilt = float(as_array("controller.max_tilt_rad", self.max_tilt_rad, ()))
        if not 0.0 < tilt < 0.5 * math.pi - 0.05:
            raise ConfigError(
                f"controller.max_tilt_rad: must be in (0, {0.5 * math.pi - 0.05:.3f}), got {tilt}"
            )
        tau = as_array("controller.attitude_acc_filter_s", self.attitude_acc_filter_s, ())
        require_positive("controller.attitude_acc_filter_s", tau)
        object.__setattr__(self, "max_tilt_rad", tilt)
        object.__setattr__(self, "attitude_acc_filter_s", float(tau))
        if self.rate_scale is not None:
            scale = as_array("controller.rate_scale", self.rate_scale, ())
            require_positive("controller.rate_scale", scale)
            object.__setattr__(self, "rate_scale", float(scale))

    def for_team(self, start_positions=None) -> ControlGains:
        """The gains a team starting at ``start_positions`` ((n, 3) m, its own) flies: every
        rate multiplied by ``rate_scale`` (or, when it is None, by
        :func:`formation_rate_scale` of the start; 1 without one), L2 by its square, and
        ``rate_scale`` then 1."""
        if self.rate_scale is not None:
            scale = self.rate_scale
        else:
            scale = 1.0 if start_positions is None else formation_rate_scale(start_positions)
        scaled = {name: tuple(scale * x for x in getattr(self, name)) for name in RATE_FIELDS}
        l2 = tuple(scale * scale * x for x in self.observer_l2_per_s2)
        return replace(self, **scaled, observer_l2_per_s2=l2, rate_scale=1.0)


def formation_rate_scale(start_positions) -> float:
    """``max(1, sqrt(LAB_RADIUS_M / R))``, at most :data:`MAX_RATE_SCALE`: the factor on the
    paper's rates for a team whose start ``start_positions`` (n, 3) m has the RMS horizontal
    distance R (m) from its centroid (see the module's docstring)."""
    radius = max(formation_radius_m(start_positions), 1e-12)
    return min(MAX_RATE_SCALE, max(1.0, math.sqrt(LAB_RADIUS_M / radius)))


class ConditionMargins(NamedTuple):
    """How far the gains are inside the conditions (positive means satisfied)."""

    observer_eigenvalues: np.ndarray  # (6,) complex, eigenvalues of L
    observer_margin: float  # 1 - ||P gamma||_2, condition (17); -inf if L is not Hurwitz
    # observer_margin - 1 / (4 min(R_p) m^2), lightest UAV, (19); None for a controller
    # without the sliding-mode position law that (19) is a condition of
    combined_margin: float | None


def observer_error_matrix(gains: ControlGains) -> np.ndarray:
    """``L = [[-L1, I], [-L2, 0]]`` (6 x 6): ``rho' = L rho + gamma T''`` for
    ``rho = (T - T^, T' - Td^)``."""
    L = np.zeros((6, 6))
    L[:3, :3] = -np.diag(gains.observer_l1_per_s)
    L[:3, 3:] = np.eye(3)
    L[3:, :3] = -np.diag(gains.observer_l2_per_s2)
    return L


def condition_margins(gains: ControlGains, uav_mass) -> ConditionMargins:
    """Margins of (17) and (19) for UAVs of mass ``uav_mass`` (kg, scalar or per UAV)."""
    L = observer_error_matrix(gains)
    eig = np.linalg.eigvals(L)
    m_min = float(np.min(np.asarray(uav_mass, dtype=float)))
    if np.max(eig.real) >= 0.0:
        return ConditionMargins(eig, -math.inf, -math.inf)
    P = solve_continuous_lyapunov(L.T, -np.eye(6))
    margin = 1.0 - float(np.linalg.norm(P[:, 3:], 2))
    r_min = float(np.min(gains.position_r))
    coupling = math.inf if r_min <= 0.0 else 1.0 / (4.0 * r_min * m_min * m_min)
    return ConditionMargins(eig, margin, margin - coupling)


def _require_positive_gains(gains: ControlGains, names: tuple[str, ...], why: str) -> None:
    """Raise naming the first gain entry among ``names`` that is not > 0."""
    for name in names:
        arr = np.array(getattr(gains, name))
        bad = np.flatnonzero(arr <= 0.0)
        if bad.size:
            k = int(bad[0])
            raise GainConditionError(
                f"controller.{name}[{k}]: {why} needs it > 0, got {arr[k]} on axis {AXES[k]}"
            )


def check_gains(gains: ControlGains, uav_mass, dt: float | None = None) -> ConditionMargins:
    """Refuse gains that are certainly unstable, naming the field; return the margins of the
    sufficient conditions (17) and (19), which :func:`gain_notices` reports but never enforces.

    Refused: an observer matrix L that is not Hurwitz (L1 or L2 <= 0 on an axis), a
    non-positive C_p, R_p, C_a or R_a (Theorems 2 and 3 need them positive), and, with the
    control step ``dt`` (s), observer gains too fast for it (the forward-Euler observer's error
    matrix ``I + dt L`` must have spectral radius below 1).
    """
    l1 = np.array(gains.observer_l1_per_s)
    l2 = np.array(gains.observer_l2_per_s2)
    margins = condition_margins(gains, uav_mass)
    for name, arr in (("observer_l1_per_s", l1), ("observer_l2_per_s2", l2)):
        bad = np.flatnonzero(arr <= 0.0)
        if bad.size:
            k = int(bad[0])
            raise GainConditionError(
                f"controller.{name}[{k}]: the observer error matrix L = [[-L1, I], [-L2, 0]] is "
                f"not Hurwitz on axis {AXES[k]} (needs L1 > 0 and L2 > 0, got L1 = {l1[k]}, "
                f"L2 = {l2[k]}; max Re(eig L) = {np.max(margins.observer_eigenvalues.real):.3g})"
            )
    if dt is not None:
        radius = float(np.max(np.abs(1.0 + dt * margins.observer_eigenvalues)))
        if radius >= 1.0:
            raise GainConditionError(
                f"controller.observer gains: too fast for the control step dt = {dt} s: the "
                f"discrete observer's error matrix I + dt L has spectral radius {radius:.3f} "
                ">= 1 (keep dt * L1 well below 2)"
            )
    _require_positive_gains(gains, ("position_c", "position_r"), "Theorem 2")
    _require_positive_gains(gains, ("attitude_c", "attitude_r"), "Theorem 3")
    return margins


def gain_notices(margins: ConditionMargins, uav_mass) -> list[str]:
    """Warnings for the sufficient conditions (17) and (19) that the gains do not meet, each
    with its margin (flying on is allowed: neither condition is necessary)."""
    notices = []
    if margins.observer_margin <= 0.0:
        notices.append(
            "warning: condition (17) is not met: 1 - ||P gamma||_2 = "
            f"{margins.observer_margin:.3f} <= 0 (a sufficient condition; flying anyway)"
        )
    if margins.combined_margin is not None and margins.combined_margin <= 0.0:
        m_min = float(np.min(np.asarray(uav_mass, dtype=float)))
        notices.append(
            f"warning: condition (19) is not met for a UAV of {m_min:g} kg: margin "
            f"{margins.combined_margin:.3g} (1 - ||P gamma||_2 - 1/(4 min(R_p) m^2); a "
            "sufficient condition in SI units, not a necessary one; flying anyway)"
        )
    return notices
