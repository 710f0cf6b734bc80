"""The fixed-rate closed loop: truth simulator, motion capture, flight stack, reference.

This module is the only place where simulated time advances with the team in the loop. Each
step of ``dt`` (1 ms by default) runs, in one compiled call per batch of steps:

1. motion capture turns the true state into an observation (:mod:`tetherlift.sim.sensors`);
2. the reference for the step is written (:mod:`tetherlift.plan.translation`);
3. the flight stack computes thrust and torques from the observation and the reference only
   (:mod:`tetherlift.control.stack`);
4. the simulator advances one step under those commands (:mod:`tetherlift.sim.kernel`).

Every ``log_every`` steps a row of the log is written, with true quantities (tensions,
payload) next to the team's estimates, for analysis only: nothing in the log flows back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.control.gains import ControlGains
from tetherlift.control.reference import hold_reference
from tetherlift.control.stack import FlightStack, stack_update
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.jit import kernel
from tetherlift.observation import Observation, make_observation_arrays
from tetherlift.plan.translation import FormationTranslation, hold_table, reference_from_table
from tetherlift.sim.kernel import step_kernel
from tetherlift.sim.sensors import MotionCapture, observe
from tetherlift.sim.simulator import Simulator
from tetherlift.validation import as_array

STATUS_CONTROL_NONFINITE = 200


class LogArrays(NamedTuple):
    """Preallocated time series, one row per logged step (``count`` rows written).

    A row is written after step k: true quantities are those at its end (``time``), the
    stack's (reference, estimates, commands) those it used during the step.
    """

    count: np.ndarray  # (1,) int64
    time: np.ndarray  # (K,) s
    uav_pos: np.ndarray  # (K, n, 3) m, true
    uav_vel: np.ndarray  # (K, n, 3) m/s, true
    ref_pos: np.ndarray  # (K, n, 3) m
    euler: np.ndarray  # (K, n, 3) rad, true
    euler_d: np.ndarray  # (K, n, 3) rad
    euler_rate_d: np.ndarray  # (K, n, 3) rad/s, analytic desired attitude rates
    tension: np.ndarray  # (K, n, 3) N, true (step mean)
    tension_est: np.ndarray  # (K, n, 3) N, the observer's T^ used in that step
    thrust: np.ndarray  # (K, n) N, commanded
    torque: np.ndarray  # (K, n, 3) N m, commanded
    payload_pos: np.ndarray  # (K, 3) m, true
    taut: np.ndarray  # (K, n) bool
    impulse: np.ndarray  # (K, n) N s, slack-to-taut impulse at the end of the step
    saturated: np.ndarray  # (K, n, 3) bool: thrust, tilt, torque limit active


def make_log(rows: int, n: int) -> LogArrays:
    """Allocate a log of ``rows`` rows for n UAVs."""
    f = np.zeros
    return LogArrays(
        count=np.zeros(1, dtype=np.int64),
        time=f(rows),
        uav_pos=f((rows, n, 3)),
        uav_vel=f((rows, n, 3)),
        ref_pos=f((rows, n, 3)),
        euler=f((rows, n, 3)),
        euler_d=f((rows, n, 3)),
        euler_rate_d=f((rows, n, 3)),
        tension=f((rows, n, 3)),
        tension_est=f((rows, n, 3)),
        thrust=f((rows, n)),
        torque=f((rows, n, 3)),
        payload_pos=f((rows, 3)),
        taut=np.zeros((rows, n), dtype=np.bool_),
        impulse=f((rows, n)),
        saturated=np.zeros((rows, n, 3), dtype=np.bool_),
    )


@kernel
def _write_log(log, st, ref, cs):
    row = log.count[0]
    if row >= log.time.shape[0]:
        return
    log.time[row] = st.time[0]
    for i in range(st.uav_pos.shape[0]):
        for c in range(3):
            log.uav_pos[row, i, c] = st.uav_pos[i, c]
            log.uav_vel[row, i, c] = st.uav_vel[i, c]
            log.ref_pos[row, i, c] = ref.pos[i, c]
            log.euler[row, i, c] = st.euler[i, c]
            log.euler_d[row, i, c] = cs.euler_d[i, c]
            log.euler_rate_d[row, i, c] = cs.euler_rate_d[i, c]
            log.torque[row, i, c] = cs.torque_cmd[i, c]
            log.tension[row, i, c] = st.tension[i, c]
            log.tension_est[row, i, c] = cs.tension_est[i, c]
            log.saturated[row, i, c] = cs.saturated[i, c]
        log.thrust[row, i] = cs.thrust_cmd[i]
        log.taut[row, i] = st.taut[i]
        log.impulse[row, i] = st.impulse[i]
    for c in range(3):
        log.payload_pos[row, c] = st.payload_pos[c]
    log.count[0] = row + 1


@kernel
def run_steps(
    model, st, ws, sensor, obs, params, cs, base, table, ref, f_ext, log, log_every, n_steps
):
    """Run ``n_steps`` closed-loop steps. Returns 0, or the first non-zero status (a
    simulator status, or STATUS_CONTROL_NONFINITE when a command was not finite); the state
    stays at the last good step."""
    n = st.uav_pos.shape[0]
    for _ in range(n_steps):
        step = st.step[0]
        observe(model, st, sensor, obs)
        reference_from_table(base, table, step, ref)
        if not stack_update(params, obs, ref, cs):
            return STATUS_CONTROL_NONFINITE
        for i in range(n):
            obs.thrust_cmd[i] = cs.thrust_cmd[i]
            for c in range(3):
                obs.torque_cmd[i, c] = cs.torque_cmd[i, c]
        status = step_kernel(model, st, ws, cs.thrust_cmd, cs.torque_cmd, f_ext)
        if status != 0:
            return status
        if st.step[0] % log_every == 0:
            _write_log(log, st, ref, cs)
    return 0


@dataclass(frozen=True)
class RunLog:
    """The logged time series of one :meth:`ClosedLoop.run` (fields as in :class:`LogArrays`,
    trimmed to the rows written)."""

    time: np.ndarray
    uav_pos: np.ndarray
    uav_vel: np.ndarray
    ref_pos: np.ndarray
    euler: np.ndarray
    euler_d: np.ndarray
    euler_rate_d: np.ndarray
    tension: np.ndarray
    tension_est: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    payload_pos: np.ndarray
    taut: np.ndarray
    impulse: np.ndarray
    saturated: np.ndarray

    @classmethod
    def from_arrays(cls, log: LogArrays) -> RunLog:
        k = int(log.count[0])
        return cls(*(np.array(a[:k]) for a in log[1:]))

    @classmethod
    def concatenate(cls, logs: list[RunLog]) -> RunLog:
        """Join the logs of consecutive runs."""
        return cls(
            *(
                np.concatenate(parts)
                for parts in zip(*(tuple(vars(g).values()) for g in logs), strict=True)
            )
        )


class ClosedLoop:
    """A simulator flown by the flight stack through motion capture.

    Parameters
    ----------
    sim : the truth simulator (its current state is the start).
    gains : flight-stack gains (checked against (17) and (19)).
    sensors : motion-capture noise and delay (default: exact and immediate).
    reference : a :class:`FormationTranslation`, or ``None`` to hold the start positions.
    target : (3,) m, the transport target written into every observation.
    disturbance_force : (n, 3) N, a constant world-frame force on each UAV (wind), unknown to
        the team; default none.

    ``run(seconds)`` advances and returns the log of that stretch; it can be called again to
    continue (for example after :meth:`Simulator.set_payload_mass`). If the simulation
    diverges, the :class:`SimulationDiverged` it raises carries the log so far as
    ``partial_log``.
    """

    def __init__(
        self,
        sim: Simulator,
        gains: ControlGains | None = None,
        sensors: MotionCapture | None = None,
        reference: FormationTranslation | None = None,
        target=(0.0, 0.0, 0.0),
        disturbance_force=None,
    ) -> None:
        self.sim = sim
        self.stack = FlightStack(sim.team, gains, sim.dt)
        self.sensor = (MotionCapture() if sensors is None else sensors).build(sim.n)
        self.obs = make_observation_arrays(sim.n, len(sim.obstacles))
        self.base = sim.state.uav_position.copy()
        self.reference = reference
        self.ref = hold_reference(self.base)
        self.obs.target[:] = as_array("target", target, (3,))
        self._f_ext = as_array(
            "disturbance_force", 0.0 if disturbance_force is None else disturbance_force, (sim.n, 3)
        )

    def _table(self, n_steps: int) -> np.ndarray:
        if self.reference is None:
            return hold_table()
        return self.reference.table(self.sim.dt, int(self.sim.arrays[1].step[0]) + n_steps)

    @property
    def observation(self) -> Observation:
        """What the team saw at the last step."""
        return Observation.snapshot(self.obs)

    def run(self, seconds: float, log_every: int = 10) -> RunLog:
        """Advance ``seconds`` of closed-loop flight; log every ``log_every`` steps."""
        if not seconds > 0.0:
            raise ConfigError(f"duration: must be > 0 s, got {seconds}")
        if int(log_every) < 1:
            raise ConfigError(f"log_every: must be >= 1, got {log_every}")
        sim = self.sim
        n_steps = round(seconds / sim.dt)
        log = make_log(n_steps // int(log_every) + 1, sim.n)
        model, st = sim.arrays
        status = run_steps(
            model,
            st,
            sim.workspace,
            self.sensor,
            self.obs,
            self.stack.params,
            self.stack.state,
            self.base,
            self._table(n_steps),
            self.ref,
            self._f_ext,
            log,
            int(log_every),
            n_steps,
        )
        result = RunLog.from_arrays(log)
        if status == STATUS_CONTROL_NONFINITE:
            err = SimulationDiverged(int(st.step[0]), float(st.time[0]), "the control command")
            err.partial_log = result
            raise err
        try:
            sim.check_status(status)
        except SimulationDiverged as err:
            err.partial_log = result
            raise
        return result
