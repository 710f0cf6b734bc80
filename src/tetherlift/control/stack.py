"""The flight stack of the whole team: tension observer, position law, attitude law.

:func:`smc_step` is one compiled call per control step for all UAVs; it reads an
:class:`~tetherlift.contracts.ObservationArrays`, a
:class:`~tetherlift.contracts.ReferenceArrays` and its own state, and writes the tension
estimates, thrust and torque commands. :class:`FlightStack` is the Python face of the same
code, which refuses anything but an :class:`~tetherlift.observation.Observation`.

The stack knows each UAV's own mass, inertia and actuator limits (a
:class:`~tetherlift.vehicles.UavTeam`), never the payload or the cables.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import (
    STATUS_CONTROL_NONFINITE,
    CommandArrays,
    ControllerReport,
    ControllerSignals,
    EstimateArrays,
    ReferenceArrays,
)
from tetherlift.control.attitude import attitude_law
from tetherlift.control.gains import ControlGains, check_gains, gain_notices
from tetherlift.control.observer import estimate_tension, propagate_observer, start_observer
from tetherlift.control.position import position_law
from tetherlift.errors import ConfigError
from tetherlift.jit import inline_kernel, kernel
from tetherlift.observation import Observation
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam


class ControlParams(NamedTuple):
    """Fixed parameters of the stack (gains per axis, vehicles per UAV), SI units."""

    dt: float  # s, control step
    gravity: float  # m/s^2, magnitude
    mass: np.ndarray  # (n,) kg
    inertia: np.ndarray  # (n, 3) kg m^2
    thrust_min: np.ndarray  # (n,) N
    thrust_max: np.ndarray  # (n,) N
    torque_max: np.ndarray  # (n, 3) N m
    observer_l1: np.ndarray  # (3,) 1/s
    observer_l2: np.ndarray  # (3,) 1/s^2
    position_c: np.ndarray  # (3,) 1/s
    position_r: np.ndarray  # (3,) 1/s
    attitude_c: np.ndarray  # (3,) 1/s
    attitude_r: np.ndarray  # (3,) 1/s
    tan_max_tilt: float  # tan of the largest tilt of the thrust vector from vertical
    cos_max_tilt: float
    acc_filter_s: float  # s
    rigid_body_torque: bool


class ControlState(NamedTuple):
    """Everything the stack remembers between steps, and what it produced last."""

    started: np.ndarray  # (1,) bool, the observer has been initialised
    xi1: np.ndarray  # (n, 3) N, observer auxiliary state
    xi2: np.ndarray  # (n, 3) N/s
    tension_est: np.ndarray  # (n, 3) N, T^ (payload towards UAV i)
    tension_rate_est: np.ndarray  # (n, 3) N/s, Td^
    thrust_vector: np.ndarray  # (n, 3) N, F of (18) after saturation, world frame
    thrust_vector_rate: np.ndarray  # (n, 3) N/s, the model-based estimate of F'
    known_force: np.ndarray  # (n, 3) N, thrust plus weight under the last command
    thrust_cmd: np.ndarray  # (n,) N
    torque_cmd: np.ndarray  # (n, 3) N m, body frame
    euler_d: np.ndarray  # (n, 3) rad
    euler_rate_d: np.ndarray  # (n, 3) rad/s
    euler_acc_d: np.ndarray  # (n, 3) rad/s^2
    rate_filter: np.ndarray  # (n, 3) rad/s, state of the filter that gives euler_acc_d
    saturated: np.ndarray  # (n, 3) bool, last step: thrust, tilt, torque limit active
    saturation_steps: np.ndarray  # (n, 3) int64, steps with each limit active


def make_params(team: UavTeam, gains: ControlGains, dt: float) -> ControlParams:
    """Pack the vehicles and the gains for the kernels."""
    return ControlParams(
        dt=float(dt),
        gravity=GRAVITY_M_S2,
        mass=team.mass.copy(),
        inertia=team.inertia.copy(),
        thrust_min=team.thrust_min.copy(),
        thrust_max=team.thrust_max.copy(),
        torque_max=team.torque_max.copy(),
        observer_l1=np.array(gains.observer_l1_per_s),
        observer_l2=np.array(gains.observer_l2_per_s2),
        position_c=np.array(gains.position_c),
        position_r=np.array(gains.position_r),
        attitude_c=np.array(gains.attitude_c),
        attitude_r=np.array(gains.attitude_r),
        tan_max_tilt=math.tan(gains.max_tilt_rad),
        cos_max_tilt=math.cos(gains.max_tilt_rad),
        acc_filter_s=gains.attitude_acc_filter_s,
        rigid_body_torque=bool(gains.rigid_body_torque),
    )


def make_control_state(n: int) -> ControlState:
    """A fresh stack state for n UAVs (the observer starts at T^ = 0 on the first update)."""
    f = np.zeros
    return ControlState(
        started=np.zeros(1, dtype=np.bool_),
        xi1=f((n, 3)),
        xi2=f((n, 3)),
        tension_est=f((n, 3)),
        tension_rate_est=f((n, 3)),
        thrust_vector=f((n, 3)),
        thrust_vector_rate=f((n, 3)),
        known_force=f((n, 3)),
        thrust_cmd=f(n),
        torque_cmd=f((n, 3)),
        euler_d=f((n, 3)),
        euler_rate_d=f((n, 3)),
        euler_acc_d=f((n, 3)),
        rate_filter=f((n, 3)),
        saturated=np.zeros((n, 3), dtype=np.bool_),
        saturation_steps=np.zeros((n, 3), dtype=np.int64),
    )


@kernel
def inputs_finite(obs, ref):
    """Whether the observed UAV states and the reference are all finite."""
    for i in range(obs.uav_pos.shape[0]):
        for c in range(3):
            for x in (
                obs.uav_pos[i, c],
                obs.uav_vel[i, c],
                obs.euler[i, c],
                obs.euler_rate[i, c],
                obs.body_rate[i, c],
                ref.pos[i, c],
                ref.vel[i, c],
                ref.acc[i, c],
                ref.jerk[i, c],
            ):
                if not math.isfinite(x):
                    return False
        if not math.isfinite(ref.yaw[i]):
            return False
    return True


def stack_signals(cs: ControlState) -> tuple[EstimateArrays, CommandArrays, ControllerReport]:
    """The stack's estimates, commands and report: views of its state (its step writes
    them there)."""
    return (
        EstimateArrays(cs.tension_est, cs.tension_rate_est),
        CommandArrays(cs.thrust_cmd, cs.torque_cmd),
        ControllerReport(cs.euler_d, cs.euler_rate_d, cs.saturated),
    )


@kernel
def smc_step(params, cs, signals):
    """One control step for the whole team: estimate, position law, attitude law, commands
    (the :class:`~tetherlift.plugins.Controller` step; ``signals`` a
    :class:`~tetherlift.contracts.ControllerSignals` whose ``est``, ``cmd`` and ``report``
    are :func:`stack_signals` of ``cs``, written through the state).

    Returns CONTROL_NONFINITE, leaving the state and the last commands untouched, if the
    observation or the reference is not finite, and CONTROL_NONFINITE if a command came out
    non-finite; else 0.
    """
    obs, ref = signals.obs, signals.ref
    if not inputs_finite(obs, ref):
        return STATUS_CONTROL_NONFINITE
    first = read_observer(params, cs, obs)
    finite = True
    for i in range(obs.uav_pos.shape[0]):
        position_law(i, params, obs, ref, cs)
        finite = attitude_stage(i, params, obs, cs, first) and finite
    advance_observer(params, cs)
    return 0 if finite else STATUS_CONTROL_NONFINITE


@inline_kernel
def advance_observer(params, cs):
    """The tension observer's states advanced one step under the step's known forces."""
    propagate_observer(
        params.observer_l1,
        params.observer_l2,
        params.dt,
        cs.known_force,
        cs.tension_est,
        cs.tension_rate_est,
        cs.xi1,
        cs.xi2,
    )


@inline_kernel
def read_observer(params, cs, obs):
    """The tension observer's estimates of this step into ``cs`` (started from the measured
    velocities, the commands at hover, on the first call); whether this is the first."""
    l1, l2 = params.observer_l1, params.observer_l2
    first = not cs.started[0]
    if first:
        start_observer(l1, l2, params.mass, obs.uav_vel, cs.xi1, cs.xi2)
        for i in range(obs.uav_pos.shape[0]):
            cs.thrust_cmd[i] = params.mass[i] * params.gravity
        cs.started[0] = True
    estimate_tension(
        l1, l2, params.mass, obs.uav_vel, cs.xi1, cs.xi2, cs.tension_est, cs.tension_rate_est
    )
    return first


@inline_kernel
def attitude_stage(i, params, obs, cs, first):
    """UAV ``i``'s torques from the desired attitude and rates in ``cs``: the filtered
    derivative of the rates, the attitude law (20), the saturation counters; whether its
    commands are finite."""
    for c in range(3):
        rate = cs.euler_rate_d[i, c]
        if first:
            cs.rate_filter[i, c] = rate
        acc = (rate - cs.rate_filter[i, c]) / params.acc_filter_s
        cs.euler_acc_d[i, c] = acc
        cs.rate_filter[i, c] += params.dt * acc
    attitude_law(i, params, obs, cs)
    finite = math.isfinite(cs.thrust_cmd[i])
    for c in range(3):
        if cs.saturated[i, c]:
            cs.saturation_steps[i, c] += 1
        if not math.isfinite(cs.torque_cmd[i, c]):
            finite = False
    return finite


class FlightStack:
    """The team's flight stack (the paper's sliding-mode laws), a
    :class:`~tetherlift.plugins.Controller`, called once per control step.

    Parameters
    ----------
    team : the UAVs' own parameters (mass, inertia, actuator limits).
    gains : :class:`ControlGains`; refused if certainly unstable; ``margins`` holds those of
        the sufficient conditions (17) and (19), ``notices`` warns of those not met.
    dt : s, the control step.

    Notes
    -----
    ``update(observation, reference)`` returns ``(thrust (n,) N, torque (n, 3) N m)``; the
    estimates and desired attitudes of the last step are in :attr:`state`.
    """

    def __init__(
        self,
        team: UavTeam,
        gains: ControlGains | None = None,
        dt: float = 1e-3,
        start_positions=None,
    ):
        if not isinstance(team, UavTeam):
            raise ConfigError(f"team: expected a UavTeam, got {type(team).__name__}")
        self.gains = (ControlGains() if gains is None else gains).for_team(start_positions)
        self.margins = check_gains(self.gains, team.mass, dt)
        self.notices = gain_notices(self.margins, team.mass)
        self.n = team.n
        self.params = make_params(team, self.gains, dt)
        self.state = make_control_state(team.n)
        self.estimates, self.commands, self.report = stack_signals(self.state)

    step = staticmethod(smc_step)

    @classmethod
    def from_context(cls, context, gains: ControlGains | None = None) -> FlightStack:
        """Built from a :class:`~tetherlift.plugins.ControllerContext`."""
        return cls(context.team, gains, context.dt, context.start)

    def update(self, observation: Observation, reference: ReferenceArrays):
        """Commands for this step from an observation and a reference (both for n UAVs)."""
        if not isinstance(observation, Observation):
            raise TypeError(
                "FlightStack.update reads an Observation (what the team can know), got "
                f"{type(observation).__name__}"
            )
        if observation.n != self.n:
            raise ConfigError(f"observation: {observation.n} UAVs, the stack flies {self.n}")
        if not isinstance(reference, ReferenceArrays):
            raise TypeError(f"reference: expected ReferenceArrays, got {type(reference).__name__}")
        signals = ControllerSignals(
            observation.pack(), reference, self.estimates, self.commands, self.report
        )
        if smc_step(self.params, self.state, signals) != 0:
            raise ConfigError(
                f"observation at t = {observation.time:.3f} s (or the reference) is not "
                "finite: no commands computed"
            )
        return self.state.thrust_cmd.copy(), self.state.torque_cmd.copy()
