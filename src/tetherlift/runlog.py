"""The run log: the truth and the loop's signals, one row per logged step.

The log records the simulator's true state next to the signal contracts of
:mod:`tetherlift.contracts` (observation, estimates, reference, commands and the plug-ins'
reports), never a planner's or a controller's internals, so every planner and controller gets
the same log, metrics and figures. True quantities are for analysis only: nothing in the log
flows back into the loop.

:class:`LogArrays` is the preallocated form the compiled loop writes; :class:`RunLog` the
trimmed, immutable one the analysis reads. The two are mapped field by field name.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from tetherlift.contracts import PLANNER_COST_TERMS
from tetherlift.jit import kernel


class LogArrays(NamedTuple):
    """Preallocated time series, one row per logged step (``count`` rows written).

    A row is written after step k: true quantities are those at its end (``time``), the
    signals (reference, estimates, commands, reports) those of the step.
    """

    count: np.ndarray  # (1,) int64
    time: np.ndarray  # (K,) s
    uav_pos: np.ndarray  # (K, n, 3) m, true
    uav_vel: np.ndarray  # (K, n, 3) m/s, true
    pos_est: np.ndarray  # (K, n, 3) m, the team's estimate (the observation's position)
    fix_age: np.ndarray  # (K, n) s, since the state estimator last accepted a frame
    frames_rejected: np.ndarray  # (K, n) int64, frames the state estimator's gate rejected
    loss_cause: np.ndarray  # (K, n) int64, why the team called the UAV lost (LossCause; 0:
    # it has not, and flies it)
    ref_pos: np.ndarray  # (K, n, 3) m
    ref_vel: np.ndarray  # (K, n, 3) m/s
    euler: np.ndarray  # (K, n, 3) rad, true
    euler_d: np.ndarray  # (K, n, 3) rad
    euler_rate_d: np.ndarray  # (K, n, 3) rad/s, desired attitude rates
    tension: np.ndarray  # (K, n, 3) N, true (step mean)
    tension_est: np.ndarray  # (K, n, 3) N, the team's estimate of the cables' T (the air's
    # push separated from the controller's T^) in that step
    thrust: np.ndarray  # (K, n) N, commanded
    torque: np.ndarray  # (K, n, 3) N m, commanded, body frame
    payload_pos: np.ndarray  # (K, 3) m, true
    payload_vel: np.ndarray  # (K, 3) m/s, true
    payload_quat: np.ndarray  # (K, 4) (w, x, y, z), true attitude of a rigid payload
    payload_omega: np.ndarray  # (K, 3) rad/s, its body rates (body frame)
    cable_anchor: np.ndarray  # (K, n, 3) m, where each cable holds the payload, true
    taut: np.ndarray  # (K, n) bool
    cable_cut: np.ndarray  # (K, n) bool, the cable has snapped or been released (a fault)
    impulse: np.ndarray  # (K, n) N s, slack-to-taut impulse at the end of the step
    saturated: np.ndarray  # (K, n, 3) bool: thrust, tilt, torque limit active
    obstacle_center: np.ndarray  # (K, m, 2) m, as observed
    cost: np.ndarray  # (K, 5) the planner's costs, PLANNER_COST_TERMS
    planning: np.ndarray  # (K,) bool, the planner (not a scripted reference) was in charge
    payload_est: np.ndarray  # (K, 3) m, the planner's estimate of the payload's position
    route_index: np.ndarray  # (K,) int64, the waypoint the planner flies to (count: target)
    stalls: np.ndarray  # (K,) int64, stalls the planner has noticed so far


def make_log(rows: int, n: int, m: int) -> LogArrays:
    """Allocate a log of ``rows`` rows for n UAVs and m obstacles."""
    f = np.zeros
    return LogArrays(
        count=np.zeros(1, dtype=np.int64),
        time=f(rows),
        uav_pos=f((rows, n, 3)),
        uav_vel=f((rows, n, 3)),
        pos_est=f((rows, n, 3)),
        fix_age=f((rows, n)),
        frames_rejected=np.zeros((rows, n), dtype=np.int64),
        loss_cause=np.zeros((rows, n), dtype=np.int64),
        ref_pos=f((rows, n, 3)),
        ref_vel=f((rows, n, 3)),
        euler=f((rows, n, 3)),
        euler_d=f((rows, n, 3)),
        euler_rate_d=f((rows, n, 3)),
        tension=f((rows, n, 3)),
        tension_est=f((rows, n, 3)),
        thrust=f((rows, n)),
        torque=f((rows, n, 3)),
        payload_pos=f((rows, 3)),
        payload_vel=f((rows, 3)),
        payload_quat=f((rows, 4)),
        payload_omega=f((rows, 3)),
        cable_anchor=f((rows, n, 3)),
        taut=np.zeros((rows, n), dtype=np.bool_),
        cable_cut=np.zeros((rows, n), dtype=np.bool_),
        impulse=f((rows, n)),
        saturated=np.zeros((rows, n, 3), dtype=np.bool_),
        obstacle_center=f((rows, m, 2)),
        cost=f((rows, len(PLANNER_COST_TERMS))),
        planning=np.zeros(rows, dtype=np.bool_),
        payload_est=f((rows, 3)),
        route_index=np.zeros(rows, dtype=np.int64),
        stalls=np.zeros(rows, dtype=np.int64),
    )


@kernel
def write_log_row(log, st, signals, planning):
    """Append one row: the true state ``st`` and the loop's ``signals``
    (:class:`~tetherlift.contracts.Signals`); a full log is left as it is."""
    row = log.count[0]
    if row >= log.time.shape[0]:
        return
    health, losses, obs, cable = signals.health, signals.losses, signals.obs, signals.cable
    ref, cmd, plan, ctrl = signals.ref, signals.cmd, signals.planner, signals.controller
    log.time[row] = st.time[0]
    for i in range(st.uav_pos.shape[0]):
        for c in range(3):
            log.uav_pos[row, i, c] = st.uav_pos[i, c]
            log.uav_vel[row, i, c] = st.uav_vel[i, c]
            log.pos_est[row, i, c] = obs.uav_pos[i, c]
            log.ref_pos[row, i, c] = ref.pos[i, c]
            log.ref_vel[row, i, c] = ref.vel[i, c]
            log.euler[row, i, c] = st.euler[i, c]
            log.euler_d[row, i, c] = ctrl.euler_d[i, c]
            log.euler_rate_d[row, i, c] = ctrl.euler_rate_d[i, c]
            log.torque[row, i, c] = cmd.torque[i, c]
            log.tension[row, i, c] = st.tension[i, c]
            log.tension_est[row, i, c] = cable.tension[i, c]
            log.cable_anchor[row, i, c] = st.cable_anchor[i, c]
            log.saturated[row, i, c] = ctrl.saturated[i, c]
        log.thrust[row, i] = cmd.thrust[i]
        log.fix_age[row, i] = health.fix_age_s[i]
        log.frames_rejected[row, i] = health.frames_rejected[i]
        log.loss_cause[row, i] = losses.cause[i]
        log.taut[row, i] = st.taut[i]
        log.cable_cut[row, i] = st.cable_cut[i]
        log.impulse[row, i] = st.impulse[i]
    for c in range(3):
        log.payload_pos[row, c] = st.payload_pos[c]
        log.payload_vel[row, c] = st.payload_vel[c]
        log.payload_est[row, c] = plan.payload_est[c]
        log.payload_omega[row, c] = st.payload_omega[c]
    for c in range(4):
        log.payload_quat[row, c] = st.payload_quat[c]
    for k in range(obs.obstacle_center.shape[0]):
        log.obstacle_center[row, k, 0] = obs.obstacle_center[k, 0]
        log.obstacle_center[row, k, 1] = obs.obstacle_center[k, 1]
    for k in range(plan.cost.shape[0]):
        log.cost[row, k] = plan.cost[k]
    log.planning[row] = planning
    log.route_index[row] = plan.route_index[0]
    log.stalls[row] = plan.stalls[0]
    log.count[0] = row + 1


class LogRowArguments(NamedTuple):
    """What :func:`write_log_row` reads, by name, to bind once (:func:`write_bound_row`)."""

    log: LogArrays
    st: Any  # the simulator's StateArrays
    signals: Any  # the Signals the row records
    planning: bool


@njit(cache=True)  # a structref needs numba's runtime
def write_bound_row(bound) -> None:
    """:func:`write_log_row` on :class:`LogRowArguments` bound by
    :func:`tetherlift.binding.bind` (one pointer from Python: a row costs no unboxing)."""
    a = bound.args
    write_log_row(a.log, a.st, a.signals, a.planning)


@dataclass(frozen=True)
class RunLog:
    """The logged time series of one run (fields as in :class:`LogArrays`, trimmed to the
    rows written)."""

    time: np.ndarray
    uav_pos: np.ndarray
    uav_vel: np.ndarray
    pos_est: np.ndarray
    fix_age: np.ndarray
    frames_rejected: np.ndarray
    loss_cause: np.ndarray
    ref_pos: np.ndarray
    ref_vel: np.ndarray
    euler: np.ndarray
    euler_d: np.ndarray
    euler_rate_d: np.ndarray
    tension: np.ndarray
    tension_est: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    payload_pos: np.ndarray
    payload_vel: np.ndarray
    payload_quat: np.ndarray
    payload_omega: np.ndarray
    cable_anchor: np.ndarray
    taut: np.ndarray
    cable_cut: np.ndarray
    impulse: np.ndarray
    saturated: np.ndarray
    obstacle_center: np.ndarray
    cost: np.ndarray
    planning: np.ndarray
    payload_est: np.ndarray
    route_index: np.ndarray
    stalls: np.ndarray

    @property
    def lost(self) -> np.ndarray:
        """(K, n) bool: the team has called the UAV lost."""
        return self.loss_cause != 0

    @classmethod
    def from_arrays(cls, log: LogArrays) -> RunLog:
        """The rows written so far, copied field by field name."""
        k = int(log.count[0])
        return cls(**{f.name: np.array(getattr(log, f.name)[:k]) for f in fields(cls)})

    @classmethod
    def concatenate(cls, logs: list[RunLog]) -> RunLog:
        """Join the logs of consecutive runs."""
        return cls(
            **{f.name: np.concatenate([getattr(g, f.name) for g in logs]) for f in fields(cls)}
        )
