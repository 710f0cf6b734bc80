"""A geometric tracking controller on SE(3) (Lee, Leok and McClamroch, CDC 2010), with the
paper's tension observer and tension feed-forward: the ``geometric`` controller kind.

Per UAV i (mass m, inertia J), from the observation and the reference, world frame:

    e_x = p - p_d,   e_v = v - v_d
    F = m (-k_x e_x - k_v e_v + p_d'') + m g e3 + T^          (N; T^ from the observer (15))

``F`` is kept at or above ``0.2 m g`` vertically and within ``max_tilt`` of vertical, as in the
sliding-mode stack. The thrust is ``f = F . R e3`` clipped to the UAV's limits; the desired
attitude ``R_d = [b1d, b2d, b3d]`` has ``b3d = F / |F|`` and heads along the reference yaw
(``b2d = b3d x b1c / |.|``, ``b1c = (cos yaw_d, sin yaw_d, 0)``, ``b1d = b2d x b3d``). Its rate
``Omega_d`` is the backward difference of ``R_d`` over one step (``vee(R_d,prev^T R_d -
R_d^T R_d,prev) / (2 dt)``), the attitude errors

    e_R = vee(R_d^T R - R^T R_d) / 2,   e_W = Omega - R^T R_d Omega_d

and the desired body angular acceleration ``alpha = -k_R e_R - k_W e_W`` (1/s^2). The torque
realises ``alpha`` on the airframe model the stack assumes: the rigid body (``tau = J alpha +
Omega x J Omega``) or the paper's Euler-angle model (1d)-(1f) (``tau = J a - h`` with the Euler
accelerations ``a = W^-1 alpha`` and the gyroscopic terms h), clipped to the UAV's limits.

The gains are per unit mass and inertia (stiffness 1/s^2, damping 1/s); the defaults match
the stiffness and damping of the sliding-mode defaults on each axis (``C R`` and ``C + R``),
so a comparison of the two measures the structure of the laws, not their bandwidth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import (
    STATUS_CONTROL_NONFINITE,
    CommandArrays,
    ControllerReport,
    EstimateArrays,
)
from tetherlift.control.attitude import command_torques, euler_model_torque
from tetherlift.control.gains import ControlGains, check_gains, gain_notices
from tetherlift.control.observer import estimate_tension, propagate_observer, start_observer
from tetherlift.control.position import (
    THRUST_SATURATED,
    TILT_SATURATED,
    VERTICAL_FORCE_FLOOR,
)
from tetherlift.control.stack import inputs_finite
from tetherlift.jit import kernel
from tetherlift.rotations import (
    euler_from_rotation,
    euler_rates_from_body_rates,
    rotation_from_euler,
)
from tetherlift.validation import as_array, require_positive
from tetherlift.vehicles import GRAVITY_M_S2


@dataclass(frozen=True)
class GeometricGains:
    """Gains of the geometric controller (per axis x, y, z or body x, y, z).

    Attributes
    ----------
    position_k, velocity_k : (3,) k_x (1/s^2) and k_v (1/s), per unit mass
    attitude_k, rate_k : (3,) k_R (1/s^2) and k_W (1/s), per unit inertia
    observer_l1_per_s, observer_l2_per_s2 : (3,) the tension observer's gains
    max_tilt_rad : the thrust vector is kept within this angle of vertical
    rigid_body_torque : realise the angular acceleration on the rigid body (True) or on the
        paper's Euler-angle model (False, default: the simulator's default airframe)
    """

    position_k: tuple[float, float, float] = (2.0, 1.6, 1.6)
    velocity_k: tuple[float, float, float] = (3.0, 2.8, 2.8)
    attitude_k: tuple[float, float, float] = (10.0, 10.0, 10.0)
    rate_k: tuple[float, float, float] = (7.0, 7.0, 7.0)
    observer_l1_per_s: tuple[float, float, float] = ControlGains.observer_l1_per_s
    observer_l2_per_s2: tuple[float, float, float] = ControlGains.observer_l2_per_s2
    max_tilt_rad: float = ControlGains.max_tilt_rad
    rigid_body_torque: bool = False

    def __post_init__(self) -> None:
        for name in ("position_k", "velocity_k", "attitude_k", "rate_k"):
            field = f"controller.{name}"
            values = as_array(field, getattr(self, name), (3,))
            require_positive(field, values)
            object.__setattr__(self, name, tuple(float(x) for x in values))


class GeometricParams(NamedTuple):
    """Fixed parameters of the geometric controller, SI units."""

    dt: float
    gravity: float
    mass: np.ndarray  # (n,) kg
    inertia: np.ndarray  # (n, 3) kg m^2
    thrust_min: np.ndarray  # (n,) N
    thrust_max: np.ndarray  # (n,) N
    torque_max: np.ndarray  # (n, 3) N m
    kx: np.ndarray  # (3,) 1/s^2
    kv: np.ndarray  # (3,) 1/s
    kr: np.ndarray  # (3,) 1/s^2
    kw: np.ndarray  # (3,) 1/s
    observer_l1: np.ndarray  # (3,) 1/s
    observer_l2: np.ndarray  # (3,) 1/s^2
    tan_max_tilt: float
    rigid_body_torque: bool


class GeometricState(NamedTuple):
    """The observer's states, the outputs of the last step and the last desired attitude."""

    started: np.ndarray  # (1,) bool
    xi1: np.ndarray  # (n, 3) N
    xi2: np.ndarray  # (n, 3) N/s
    tension_est: np.ndarray  # (n, 3) N
    tension_rate_est: np.ndarray  # (n, 3) N/s
    known_force: np.ndarray  # (n, 3) N, thrust plus weight under the last command
    thrust_cmd: np.ndarray  # (n,) N
    torque_cmd: np.ndarray  # (n, 3) N m, body frame
    euler_d: np.ndarray  # (n, 3) rad
    euler_rate_d: np.ndarray  # (n, 3) rad/s
    saturated: np.ndarray  # (n, 3) bool
    rotation: np.ndarray  # (n, 3, 3) R, scratch
    rotation_d: np.ndarray  # (n, 3, 3) R_d of this step
    rotation_d_prev: np.ndarray  # (n, 3, 3) R_d of the step before


@kernel
def _limit_force(f0, f1, f2, floor, tan_max):
    limited = False
    if f2 < floor:
        f2, limited = floor, True
    horizontal = math.hypot(f0, f1)
    if horizontal > f2 * tan_max:
        f0 *= f2 * tan_max / horizontal
        f1 *= f2 * tan_max / horizontal
        limited = True
    return f0, f1, f2, limited


@kernel
def _force_axis(params, obs, ref, cs, i, c, m):
    """Axis c of m (-k_x e_x - k_v e_v + p_d'') + T^ for UAV i, N."""
    ex = obs.uav_pos[i, c] - ref.pos[i, c]
    ev = obs.uav_vel[i, c] - ref.vel[i, c]
    return m * (-params.kx[c] * ex - params.kv[c] * ev + ref.acc[i, c]) + cs.tension_est[i, c]


@kernel
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def _unit(a):
    norm = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return (a[0] / norm, a[1] / norm, a[2] / norm)


@kernel
def _desired_attitude(f0, f1, f2, yaw, rd):
    """Write R_d (body to world) for the force direction and heading into ``rd``."""
    b3 = _unit((f0, f1, f2))
    c1 = (math.cos(yaw), math.sin(yaw), 0.0)
    b2 = (
        b3[1] * c1[2] - b3[2] * c1[1],
        b3[2] * c1[0] - b3[0] * c1[2],
        b3[0] * c1[1] - b3[1] * c1[0],
    )
    n2 = math.sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2])
    b2 = (b2[0] / n2, b2[1] / n2, b2[2] / n2)
    b1 = (
        b2[1] * b3[2] - b2[2] * b3[1],
        b2[2] * b3[0] - b2[0] * b3[2],
        b2[0] * b3[1] - b2[1] * b3[0],
    )
    for r in range(3):
        rd[r, 0] = b1[r]
        rd[r, 1] = b2[r]
        rd[r, 2] = b3[r]


@kernel
def _vee_antisym(a, b):
    """``vee(a^T b - b^T a) / 2`` for 3x3 arrays a, b (a rotation error or increment)."""
    m01 = m02 = m12 = 0.0
    for k in range(3):
        m01 += a[k, 0] * b[k, 1] - b[k, 0] * a[k, 1]
        m02 += a[k, 0] * b[k, 2] - b[k, 0] * a[k, 2]
        m12 += a[k, 1] * b[k, 2] - b[k, 1] * a[k, 2]
    return -0.5 * m12, 0.5 * m02, -0.5 * m01


@kernel
def geometric_step(params, cs, signals):
    """One control step for the whole team (the :class:`~tetherlift.plugins.Controller`
    step; ``signals`` a :class:`~tetherlift.contracts.ControllerSignals` whose ``est``,
    ``cmd`` and ``report`` are views of ``cs``). Returns CONTROL_NONFINITE, changing nothing,
    if the inputs are not finite, and CONTROL_NONFINITE if a command came out non-finite;
    else 0."""
    obs, ref = signals.obs, signals.ref
    if not inputs_finite(obs, ref):
        return STATUS_CONTROL_NONFINITE
    n = obs.uav_pos.shape[0]
    l1, l2 = params.observer_l1, params.observer_l2
    first = not cs.started[0]
    if first:
        start_observer(l1, l2, params.mass, obs.uav_vel, cs.xi1, cs.xi2)
    estimate_tension(
        l1, l2, params.mass, obs.uav_vel, cs.xi1, cs.xi2, cs.tension_est, cs.tension_rate_est
    )
    g = params.gravity
    finite = True
    for i in range(n):
        m = params.mass[i]
        f0 = _force_axis(params, obs, ref, cs, i, 0, m)
        f1 = _force_axis(params, obs, ref, cs, i, 1, m)
        f2 = _force_axis(params, obs, ref, cs, i, 2, m) + m * g
        f0, f1, f2, limited = _limit_force(
            f0, f1, f2, VERTICAL_FORCE_FLOOR * m * g, params.tan_max_tilt
        )
        cs.saturated[i, TILT_SATURATED] = limited
        roll, pitch, yaw = obs.euler[i, 0], obs.euler[i, 1], obs.euler[i, 2]
        r = cs.rotation[i]
        rotation_from_euler(roll, pitch, yaw, r)
        thrust = f0 * r[0, 2] + f1 * r[1, 2] + f2 * r[2, 2]
        clipped = min(params.thrust_max[i], max(params.thrust_min[i], thrust))
        cs.saturated[i, THRUST_SATURATED] = clipped != thrust
        cs.thrust_cmd[i] = clipped
        rd, previous = cs.rotation_d[i], cs.rotation_d_prev[i]
        for a in range(3):
            for b in range(3):
                previous[a, b] = rd[a, b]
        _desired_attitude(f0, f1, f2, ref.yaw[i], rd)
        if first:
            for a in range(3):
                for b in range(3):
                    previous[a, b] = rd[a, b]
        step = _vee_antisym(previous, rd)  # R_d's increment over the step, rad
        wd = (step[0] / params.dt, step[1] / params.dt, step[2] / params.dt)
        er = _vee_antisym(rd, r)
        # q = R^T R_d Omega_d, the desired rate in the body frame
        q0 = q1 = q2 = 0.0
        for a in range(3):
            rd_w = rd[a, 0] * wd[0] + rd[a, 1] * wd[1] + rd[a, 2] * wd[2]
            q0 += r[a, 0] * rd_w
            q1 += r[a, 1] * rd_w
            q2 += r[a, 2] * rd_w
        q = (q0, q1, q2)
        w = (obs.body_rate[i, 0], obs.body_rate[i, 1], obs.body_rate[i, 2])
        alpha = (
            -params.kr[0] * er[0] - params.kw[0] * (w[0] - q[0]),
            -params.kr[1] * er[1] - params.kw[1] * (w[1] - q[1]),
            -params.kr[2] * er[2] - params.kw[2] * (w[2] - q[2]),
        )
        ix, iy, iz = params.inertia[i, 0], params.inertia[i, 1], params.inertia[i, 2]
        if params.rigid_body_torque:
            t0 = ix * alpha[0] + (iz - iy) * w[1] * w[2]
            t1 = iy * alpha[1] + (ix - iz) * w[2] * w[0]
            t2 = iz * alpha[2] + (iy - ix) * w[0] * w[1]
        else:
            a0, a1, a2 = euler_rates_from_body_rates(roll, pitch, alpha[0], alpha[1], alpha[2])
            dr, dp, dy = obs.euler_rate[i, 0], obs.euler_rate[i, 1], obs.euler_rate[i, 2]
            t0, t1, t2 = euler_model_torque(params.inertia[i], a0, a1, a2, dr, dp, dy)
        command_torques(params, cs, i, t0, t1, t2)
        for c in range(3):
            if not math.isfinite(cs.torque_cmd[i, c]):
                finite = False
        if not math.isfinite(clipped):
            finite = False
        rd_roll, rd_pitch, _ = euler_from_rotation(rd)
        cs.euler_d[i, 0] = rd_roll
        cs.euler_d[i, 1] = rd_pitch
        cs.euler_d[i, 2] = ref.yaw[i]
        rates = euler_rates_from_body_rates(rd_roll, rd_pitch, q0, q1, q2)
        cs.euler_rate_d[i, 0] = rates[0]
        cs.euler_rate_d[i, 1] = rates[1]
        cs.euler_rate_d[i, 2] = rates[2]
        cs.known_force[i, 0] = clipped * r[0, 2]
        cs.known_force[i, 1] = clipped * r[1, 2]
        cs.known_force[i, 2] = clipped * r[2, 2] - m * g
    cs.started[0] = True
    propagate_observer(
        l1, l2, params.dt, cs.known_force, cs.tension_est, cs.tension_rate_est, cs.xi1, cs.xi2
    )
    return 0 if finite else STATUS_CONTROL_NONFINITE


class GeometricController:
    """The geometric SE(3) controller, a :class:`~tetherlift.plugins.Controller`.

    Parameters
    ----------
    context : :class:`~tetherlift.plugins.ControllerContext` (the UAVs' own airframes).
    gains : :class:`GeometricGains`.
    """

    step = staticmethod(geometric_step)

    def __init__(self, context, gains: GeometricGains | None = None):
        g = GeometricGains() if gains is None else gains
        team, n = context.team, context.team.n
        observer = ControlGains(
            observer_l1_per_s=g.observer_l1_per_s, observer_l2_per_s2=g.observer_l2_per_s2
        )
        self.gains = g
        # the paper's observer, so its condition (17); (19) is the sliding-mode law's
        self.margins = check_gains(observer, team.mass, context.dt)._replace(combined_margin=None)
        self.notices = gain_notices(self.margins, team.mass)
        self.params = GeometricParams(
            dt=float(context.dt),
            gravity=GRAVITY_M_S2,
            mass=team.mass.copy(),
            inertia=team.inertia.copy(),
            thrust_min=team.thrust_min.copy(),
            thrust_max=team.thrust_max.copy(),
            torque_max=team.torque_max.copy(),
            kx=np.array(g.position_k),
            kv=np.array(g.velocity_k),
            kr=np.array(g.attitude_k),
            kw=np.array(g.rate_k),
            observer_l1=np.array(g.observer_l1_per_s),
            observer_l2=np.array(g.observer_l2_per_s2),
            tan_max_tilt=math.tan(g.max_tilt_rad),
            rigid_body_torque=bool(g.rigid_body_torque),
        )
        f = np.zeros
        self.state = GeometricState(
            started=np.zeros(1, dtype=np.bool_),
            xi1=f((n, 3)),
            xi2=f((n, 3)),
            tension_est=f((n, 3)),
            tension_rate_est=f((n, 3)),
            known_force=f((n, 3)),
            thrust_cmd=f(n),
            torque_cmd=f((n, 3)),
            euler_d=f((n, 3)),
            euler_rate_d=f((n, 3)),
            saturated=np.zeros((n, 3), dtype=np.bool_),
            rotation=f((n, 3, 3)),
            rotation_d=f((n, 3, 3)),
            rotation_d_prev=f((n, 3, 3)),
        )
        cs = self.state
        self.estimates = EstimateArrays(cs.tension_est, cs.tension_rate_est)
        self.commands = CommandArrays(cs.thrust_cmd, cs.torque_cmd)
        self.report = ControllerReport(cs.euler_d, cs.euler_rate_d, cs.saturated)
