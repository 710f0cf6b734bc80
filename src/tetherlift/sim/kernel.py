"""One simulator step, and a compiled loop of steps, over the packed arrays of
:mod:`tetherlift.sim.layout`.

Integration scheme: explicit classical RK4 at a fixed step (default 1 ms), on the smooth
dynamics of the current contact and cable mode, followed by the discrete events and
projections of :mod:`tetherlift.sim.translation`. Why: with inextensible cables the tensions
are exact constraint multipliers, so the cables add no stiffness and a fourth-order explicit
scheme is accurate (energy and length drift far below what a 1 ms first-order scheme leaves)
and cheap (four structured O(n) solves); the non-smooth parts (slack-to-taut impacts, floor
contact) are handled at the velocity level after the step, where they conserve momentum by
construction. Stiff elastic cables are integrated with enough sub-steps to keep
``omega_max h`` below 0.5, inside RK4's stability region.
"""

import math

from numba import njit

from tetherlift.contracts import (
    STATUS_OK,
    STATUS_TENSION_SOLVE,
    CommandArrays,
    LoopStatus,
    SimulatorSignals,
)
from tetherlift.cylinders import obstacle_centers
from tetherlift.jit import inline_kernel, kernel
from tetherlift.sim.attitude import attitude_step, pack_attitude, unpack_attitude
from tetherlift.sim.cable_geometry import anchor_points
from tetherlift.sim.obstacles import obstacle_report
from tetherlift.sim.random_stream import normal
from tetherlift.sim.translation import translation_step

CUT_LENGTH_M = 1e9  # a cut cable's length: it never comes taut again
INPUT_NONFINITE = int(LoopStatus.INPUT_NONFINITE)
UAV_POSITION = int(LoopStatus.UAV_POSITION_NONFINITE)
UAV_VELOCITY = int(LoopStatus.UAV_VELOCITY_NONFINITE)
UAV_ATTITUDE = int(LoopStatus.UAV_ATTITUDE_NONFINITE)
UAV_BODY_RATES = int(LoopStatus.UAV_BODY_RATES_NONFINITE)
PAYLOAD_POSITION = int(LoopStatus.PAYLOAD_POSITION_NONFINITE)
PAYLOAD_VELOCITY = int(LoopStatus.PAYLOAD_VELOCITY_NONFINITE)
PAYLOAD_ATTITUDE = int(LoopStatus.PAYLOAD_ATTITUDE_NONFINITE)
PAYLOAD_RATES = int(LoopStatus.PAYLOAD_RATES_NONFINITE)
CABLE_TENSION = int(LoopStatus.CABLE_TENSION_NONFINITE)


@inline_kernel
def _first_nonfinite(st):
    """0 if the state is finite, else the LoopStatus of the first quantity that is not."""
    n = st.uav_pos.shape[0]
    for i in range(n):
        for c in range(3):
            if not math.isfinite(st.uav_pos[i, c]):
                return UAV_POSITION
            if not math.isfinite(st.uav_vel[i, c]):
                return UAV_VELOCITY
            if not math.isfinite(st.euler[i, c]):
                return UAV_ATTITUDE
            if not math.isfinite(st.body_rate[i, c]):
                return UAV_BODY_RATES
            if not math.isfinite(st.tension[i, c]):
                return CABLE_TENSION
    for c in range(3):
        if not math.isfinite(st.payload_pos[c]):
            return PAYLOAD_POSITION
        if not math.isfinite(st.payload_vel[c]):
            return PAYLOAD_VELOCITY
        if not math.isfinite(st.payload_omega[c]):
            return PAYLOAD_RATES
    for c in range(4):
        if not math.isfinite(st.payload_quat[c]):
            return PAYLOAD_ATTITUDE
    return 0


@inline_kernel
def refresh_reports(model, st):
    """Recompute the obstacle centres and the clearance and intersection reports."""
    obstacle_centers(
        st.time[0],
        model.obstacle_wp_start,
        model.obstacle_wp_time,
        model.obstacle_wp_xy,
        model.obstacle_velocity,
        st.obstacle_center,
    )
    anchor_points(
        model.payload_rigid,
        st.payload_pos,
        st.payload_rotation,
        model.payload_attach,
        st.cable_anchor,
    )
    obstacle_report(
        st.uav_pos,
        model.body_radius,
        st.payload_pos,
        st.payload_rotation,
        model.payload_corners,
        st.cable_anchor,
        st.obstacle_center,
        model.obstacle_radius,
        st.uav_clearance,
        st.cable_hits,
        st.payload_hits,
    )
    for i in range(st.cable_cut.shape[0]):
        if st.cable_cut[i]:  # no cable left to hit anything
            for k in range(st.cable_hits.shape[1]):
                st.cable_hits[i, k] = False


@kernel
def _blow(model, st):
    """Advance the wind by one step: the mean plus first-order (Dryden) gusts, each axis an
    Ornstein-Uhlenbeck process drawn from the state's own stream (``st.rng``, seeded by
    :attr:`~tetherlift.sim.params.Wind.seed`)."""
    tau = model.gust_time
    for c in range(3):
        gust = st.wind[c] - model.wind_mean[c]
        if tau > 0.0 and model.gust_sigma[c] > 0.0:
            decay = math.exp(-model.dt / tau)
            spread = model.gust_sigma[c] * math.sqrt(1.0 - decay * decay)
            gust = decay * gust + normal(st, spread)
        else:
            gust = 0.0
        st.wind[c] = model.wind_mean[c] + gust


@kernel
def step_kernel(model, state, signals):
    """Advance the truth by one step of ``model.dt`` seconds, in place (the simulator's box
    of the loop).

    ``state`` is the pair (StateArrays, Workspace); ``signals`` a
    :class:`~tetherlift.contracts.SimulatorSignals`: the commands ``cmd`` (thrust (n,) N
    along body z, torques (n, 3) N m in the body frame, both clipped to the model's limits)
    and ``f_ext`` (n, 3) N, a world-frame extra force on each UAV. Returns 0, the LoopStatus
    of the quantity if the new state is not finite, or STATUS_TENSION_SOLVE if a tension
    solve failed.
    """
    st, ws = state
    thrust, torque, f_ext = signals.cmd.thrust, signals.cmd.torque, signals.f_ext
    n = st.uav_pos.shape[0]
    now = st.time[0]
    for i in range(n):
        st.thrust_applied[i] = min(model.thrust_max[i], max(model.thrust_min[i], thrust[i]))
        for c in range(3):
            lim = model.torque_max[i, c]
            st.torque_applied[i, c] = min(lim, max(-lim, torque[i, c]))
        if now >= model.uav_lost_time[i]:  # its rotors have stopped
            st.thrust_applied[i] = 0.0
            for c in range(3):
                st.torque_applied[i, c] = 0.0
        if now >= model.cable_cut_time[i] and not st.cable_cut[i]:
            st.cable_cut[i] = True
            model.cable_length[i] = CUT_LENGTH_M
    _blow(model, st)
    for i in range(n):
        for c in range(3):
            drag = model.uav_drag[i] * (st.wind[c] - st.uav_vel[i, c])
            ws.force_held[i, c] = f_ext[i, c] + drag
    h = model.dt / model.substeps
    status = 0
    for i in range(n):
        ws.taut_prev[i] = st.taut[i]
        ws.lam_step[i] = 0.0
    impacts = 0
    for _ in range(model.substeps):
        pack_attitude(
            model.attitude_model, st.euler, st.euler_rate, st.quat, st.body_rate, ws.att_y
        )
        attitude_step(
            model.attitude_model,
            ws.att_y,
            model.uav_inertia,
            st.torque_applied,
            h,
            ws.att_k,
            ws.att_tmp,
            ws.thrust_dir,
        )
        unpack_attitude(
            model.attitude_model,
            ws.att_y,
            st.euler,
            st.euler_rate,
            st.quat,
            st.body_rate,
            st.rotation,
        )
        if translation_step(model, st, st.thrust_applied, ws.force_held, h, ws) != STATUS_OK:
            status = STATUS_TENSION_SOLVE
        for i in range(n):
            taut_now = ws.lam_avg[i] > 0.0 or st.impulse[i] > 0.0
            if taut_now and not ws.taut_prev[i] and st.impulse[i] > 1e-9:
                impacts += 1
            ws.taut_prev[i] = taut_now
            ws.lam_step[i] += ws.lam_avg[i] / model.substeps
    for i in range(n):
        st.taut[i] = ws.taut_prev[i]
        for c in range(3):
            st.tension[i, c] = ws.lam_step[i] * ws.q[i, c]
    st.slack_to_taut[0] += impacts
    st.time[0] = (st.step[0] + 1) * model.dt
    st.step[0] += 1
    refresh_reports(model, st)
    bad = _first_nonfinite(st)
    if bad:
        return bad
    return status


@kernel
def advance_kernel(model, st, ws, thrust, torque, f_ext, n_steps):
    """Run ``n_steps`` steps with the inputs held (zero-order hold). Stops at the first step
    whose status is not 0 and returns that status."""
    signals = SimulatorSignals(CommandArrays(thrust, torque), f_ext)
    for _ in range(n_steps):
        status = step_kernel(model, (st, ws), signals)
        if status != 0:
            return status
    return 0


@kernel
def _all_finite(values) -> bool:
    """Whether every entry of ``values`` (1-D) is finite."""
    for k in range(values.shape[0]):  # noqa: SIM110 (a generator in all() is slow in numba)
        if not math.isfinite(values[k]):
            return False
    return True


@njit(cache=True)  # a structref's fields are read through numba's runtime
def advance_bound_kernel(bound, thrust, torque, f_ext, n_steps):
    """:func:`advance_kernel` on the simulator's (model, state, workspace) bound once by
    :func:`tetherlift.binding.bind` (a Python call then unboxes only its inputs). Returns
    INPUT_NONFINITE, having stepped nothing, if an input (or the workspace's held payload
    push and kinematic accelerations) is not finite."""
    model, st, ws = bound.args
    for values in (thrust.ravel(), torque.ravel(), f_ext.ravel()):
        if not _all_finite(values):
            return INPUT_NONFINITE
    if not (_all_finite(ws.payload_push) and _all_finite(ws.accel_held.ravel())):
        return INPUT_NONFINITE
    return advance_kernel(model, st, ws, thrust, torque, f_ext, n_steps)


@kernel
def advance_series_kernel(model, st, ws, thrust, torque, f_ext, payload_force, uav_accel, n_steps):
    """Run ``n_steps`` steps with inputs that change every step: row k of ``thrust`` (K, n) N,
    ``torque`` (K, n, 3) N m, ``f_ext`` (K, n, 3) N, ``payload_force`` (K, 3) N and
    ``uav_accel`` (K, n, 3) m/s^2 (kinematic UAVs) drives step k. Stops at the first step
    whose status is not 0 and returns it."""
    n = st.uav_pos.shape[0]
    for k in range(n_steps):
        for c in range(3):
            ws.payload_push[c] = payload_force[k, c]
        for i in range(n):
            for c in range(3):
                ws.accel_held[i, c] = uav_accel[k, i, c]
        signals = SimulatorSignals(CommandArrays(thrust[k], torque[k]), f_ext[k])
        status = step_kernel(model, (st, ws), signals)
        if status != 0:
            return status
    return 0
