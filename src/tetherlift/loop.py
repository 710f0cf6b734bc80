"""The fixed-rate closed loop: truth simulator, motion capture, planner, flight stack.

This module is the only place where simulated time advances with the team in the loop. Each
step of ``dt`` (1 ms by default) runs, in one compiled call per batch of steps:

1. motion capture turns the true state into an observation (:mod:`tetherlift.sim.sensors`);
2. the reference for the step is written: a scripted one (:mod:`tetherlift.plan.scripted`,
   for example a take-off) until the planner starts, then the formation planner
   (:mod:`tetherlift.plan.planner`), from the observation and the stack's tension estimates;
3. the flight stack computes thrust and torques from the observation and the reference only
   (:mod:`tetherlift.control.stack`);
4. the simulator advances one step under those commands (:mod:`tetherlift.sim.kernel`).

Every ``log_every`` steps a row of the log is written, with true quantities (tensions,
payload) next to the team's estimates, for analysis only: nothing in the log flows back.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.control.gains import ControlGains
from tetherlift.control.reference import hold_reference
from tetherlift.control.stack import FlightStack, stack_update
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.jit import kernel
from tetherlift.observation import Observation, make_observation_arrays
from tetherlift.plan.gains import PlannerGains, make_planner_params
from tetherlift.plan.planner import make_planner_state, plan_step
from tetherlift.plan.routing import reroute
from tetherlift.plan.scripted import (
    FormationTransition,
    FormationTranslation,
    hold_profile,
    reference_from_profile,
)
from tetherlift.sim.kernel import step_kernel
from tetherlift.sim.sensors import MotionCapture, observe
from tetherlift.sim.simulator import Simulator
from tetherlift.validation import as_array

STATUS_CONTROL_NONFINITE = 200
STATUS_REPLAN = 201  # the planner stalled and asks for a route (not an error)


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
    ref_vel: np.ndarray  # (K, n, 3) m/s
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
    obstacle_center: np.ndarray  # (K, m, 2) m, as observed
    cost: np.ndarray  # (K, 5) the planner's J1 (N^2, estimated tensions), J2 and J2's spacing,
    # obstacle and target parts (m^2/s)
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
        taut=np.zeros((rows, n), dtype=np.bool_),
        impulse=f((rows, n)),
        saturated=np.zeros((rows, n, 3), dtype=np.bool_),
        obstacle_center=f((rows, m, 2)),
        cost=f((rows, 5)),
        planning=np.zeros(rows, dtype=np.bool_),
        payload_est=f((rows, 3)),
        route_index=np.zeros(rows, dtype=np.int64),
        stalls=np.zeros(rows, dtype=np.int64),
    )


@kernel
def _write_log(log, st, obs, ref, cs, ps, planning):
    row = log.count[0]
    if row >= log.time.shape[0]:
        return
    log.time[row] = st.time[0]
    for i in range(st.uav_pos.shape[0]):
        for c in range(3):
            log.uav_pos[row, i, c] = st.uav_pos[i, c]
            log.uav_vel[row, i, c] = st.uav_vel[i, c]
            log.ref_pos[row, i, c] = ref.pos[i, c]
            log.ref_vel[row, i, c] = ref.vel[i, c]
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
    for k in range(obs.obstacle_center.shape[0]):
        log.obstacle_center[row, k, 0] = obs.obstacle_center[k, 0]
        log.obstacle_center[row, k, 1] = obs.obstacle_center[k, 1]
    for k in range(ps.cost.shape[0]):
        log.cost[row, k] = ps.cost[k]
    log.planning[row] = planning
    for c in range(3):
        log.payload_est[row, c] = ps.payload_est[c]
    log.route_index[row] = ps.route_index[0]
    log.stalls[row] = ps.stalls[0]
    log.count[0] = row + 1


@kernel
def run_steps(
    model,
    st,
    ws,
    sensor,
    obs,
    params,
    cs,
    script,
    pp,
    ps,
    plan_start_step,
    ref,
    scratch,
    f_ext,
    log,
    log_every,
    n_steps,
):
    """Run ``n_steps`` closed-loop steps. ``script`` is (base, delta, profile) of the scripted
    reference, in charge before step ``plan_start_step``; the planner (pp, ps) from then on.
    Returns 0, STATUS_REPLAN after a step in which the planner stalled (the caller routes and
    runs the remaining steps), or the first error status (a simulator status, or
    STATUS_CONTROL_NONFINITE when a command was not finite); the state then stays at the last
    good step."""
    n = st.uav_pos.shape[0]
    base, delta, profile = script
    for _ in range(n_steps):
        step = st.step[0]
        observe(model, st, sensor, obs)
        planning = step >= plan_start_step
        if planning:
            plan_step(pp, obs, cs.tension_est, cs.tension_rate_est, ps, ref, scratch)
        else:
            reference_from_profile(base, delta, profile, step, ref)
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
            _write_log(log, st, obs, ref, cs, ps, planning)
        if ps.replan[0]:
            return STATUS_REPLAN
    return 0


@dataclass(frozen=True)
class RunLog:
    """The logged time series of one :meth:`ClosedLoop.run` (fields as in :class:`LogArrays`,
    trimmed to the rows written)."""

    time: np.ndarray
    uav_pos: np.ndarray
    uav_vel: np.ndarray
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
    taut: np.ndarray
    impulse: np.ndarray
    saturated: np.ndarray
    obstacle_center: np.ndarray
    cost: np.ndarray
    planning: np.ndarray
    payload_est: np.ndarray
    route_index: np.ndarray
    stalls: np.ndarray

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
    reference : a scripted reference (:class:`FormationTranslation` or
        :class:`FormationTransition`), or ``None`` to hold the start positions.
    planner : :class:`PlannerGains` to fly the formation planner, or ``None`` for the scripted
        reference alone.
    plan_start_s : when the planner takes over, s (default: when the scripted reference ends,
        or at once); it starts at rest from the reference it takes over.
    target : (3,) m, the transport target written into every observation.
    waypoints : (k, 3) m, points the planner flies through in order before the target.
    disturbance_force : (n, 3) N, a constant world-frame force on each UAV (wind), unknown to
        the team; default none.

    ``notices`` lists what the set-up adapted or warns about (the simulator's start, the
    planner's bands, gain conditions that are not met); ``planner_gains`` every number the
    planner flies with, derived defaults included.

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
        reference: FormationTranslation | FormationTransition | None = None,
        planner: PlannerGains | None = None,
        plan_start_s: float | None = None,
        target=(0.0, 0.0, 0.0),
        disturbance_force=None,
        waypoints=(),
    ) -> None:
        self.sim = sim
        self.stack = FlightStack(sim.team, gains, sim.dt)
        self.sensor = (MotionCapture() if sensors is None else sensors).build(sim.n)
        self.obs = make_observation_arrays(sim.n, len(sim.obstacles))
        self.base = sim.state.uav_position.copy()
        self.reference = reference
        self._profile_rows = None
        self.delta = np.zeros_like(self.base) if reference is None else reference.delta(self.base)
        self.ref = hold_reference(self.base)
        self.obs.target[:] = as_array("target", target, (3,))
        self._f_ext = as_array(
            "disturbance_force", 0.0 if disturbance_force is None else disturbance_force, (sim.n, 3)
        )
        scripted_end_s = 0.0 if reference is None else reference.end_s
        handover = self.base + self._profile(round(scripted_end_s / sim.dt))[-1, 0] * self.delta
        if planner is None:
            self.plan_start_step = np.iinfo(np.int64).max
            idle = PlannerGains(spacing_min_m=1e6, spacing_max_m=1e9)  # never consulted
            setup = make_planner_params(idle, sim.team, handover, sim.dt)
            self.planner_gains = None
        else:
            start_s = scripted_end_s if plan_start_s is None else plan_start_s
            if not start_s >= 0.0:
                raise ConfigError(f"plan_start_s: must be >= 0 s, got {start_s}")
            self.plan_start_step = round(start_s / sim.dt)
            setup = make_planner_params(planner, sim.team, handover, sim.dt)
            self.planner_gains = setup.gains
        self.planner_params = setup.params
        self.notices = [*sim.notices, *self.stack.notices, *(setup.notices if planner else [])]
        route = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        self.planner_state = make_planner_state(sim.n, as_array("waypoints", route, route.shape))
        self._scratch = np.zeros(6)

    def _profile(self, n_steps: int) -> np.ndarray:
        """The scripted profile covering steps 0..n_steps, computed once and extended only
        when a later run needs more of it."""
        if self.reference is None:
            return hold_profile()
        if self._profile_rows is None or self._profile_rows.shape[0] <= n_steps:
            self._profile_rows = self.reference.profile(self.sim.dt, n_steps)
        return self._profile_rows

    @property
    def observation(self) -> Observation:
        """What the team saw at the last step."""
        return Observation.snapshot(self.obs)

    def _advance(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        """Run ``n_steps`` steps, routing whenever the planner stalls; returns the status."""
        end_step = int(self.sim.arrays[1].step[0]) + n_steps
        while True:
            remaining = end_step - int(self.sim.arrays[1].step[0])
            status = self._run_steps(remaining, log, log_every)
            if status != STATUS_REPLAN:
                return status
            reroute(self.planner_params, self.planner_state, self.obs)

    def _run_steps(self, n_steps: int, log: LogArrays, log_every: int) -> int:
        sim = self.sim
        model, st = sim.arrays
        end_step = int(st.step[0]) + n_steps
        script = (self.base, self.delta, self._profile(min(end_step, self.plan_start_step)))
        return run_steps(
            model,
            st,
            sim.workspace,
            self.sensor,
            self.obs,
            self.stack.params,
            self.stack.state,
            script,
            self.planner_params,
            self.planner_state,
            self.plan_start_step,
            self.ref,
            self._scratch,
            self._f_ext,
            log,
            log_every,
            n_steps,
        )

    def compile(self) -> float:
        """Compile the loop (or load it from numba's disk cache) without advancing; returns
        the seconds it took. :meth:`run` does this on its first call anyway; calling it first
        keeps compilation out of a timing."""
        t0 = time.perf_counter()
        self._advance(0, make_log(1, self.sim.n, len(self.sim.obstacles)), 1)
        return time.perf_counter() - t0

    def run(self, seconds: float, log_every: int = 10) -> RunLog:
        """Advance ``seconds`` of closed-loop flight; log every ``log_every`` steps."""
        if not seconds > 0.0:
            raise ConfigError(f"duration: must be > 0 s, got {seconds}")
        if int(log_every) < 1:
            raise ConfigError(f"log_every: must be >= 1, got {log_every}")
        sim = self.sim
        n_steps = round(seconds / sim.dt)
        log = make_log(n_steps // int(log_every) + 1, sim.n, len(sim.obstacles))
        status = self._advance(n_steps, log, int(log_every))
        st = sim.arrays[1]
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
