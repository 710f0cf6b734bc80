"""The truth simulator: build it from plain parameters, then ``step`` it.

>>> from tetherlift.sim import Simulator, UavTeam, Payload, Cables
>>> sim = Simulator(UavTeam.build(3), Payload(1.0), Cables.build([2.0, 2.0, 2.0]),
...                 uav_positions=[[1, 0, 3], [-0.5, 0.87, 3], [-0.5, -0.87, 3]])
>>> state = sim.step(thrust=sim.hover_thrust(), torque=[[0, 0, 0]] * 3)  # payload carried
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import nnls

from tetherlift.binding import bind
from tetherlift.contracts import STATUS_TENSION_SOLVE, LoopStatus
from tetherlift.cylinders import CylinderTracks
from tetherlift.errors import ConfigError, SimulationDiverged
from tetherlift.rotations import quat_from_euler, rotation_from_quat
from tetherlift.sim.attitude import pack_attitude, unpack_attitude
from tetherlift.sim.feasible import hanging_pose, lowest_feasible_point, nearest_feasible_point
from tetherlift.sim.kernel import (
    CUT_LENGTH_M,
    INPUT_NONFINITE,
    advance_bound_kernel,
    advance_series_kernel,
    refresh_reports,
)
from tetherlift.sim.layout import ModelArrays, StateArrays, make_state, make_workspace
from tetherlift.sim.params import (
    AttitudeModel,
    CableModel,
    Cables,
    Cylinder,
    Faults,
    Ground,
    Payload,
    RigidPayload,
    Wind,
    check_mass_ratio,
)
from tetherlift.sim.random_stream import stream_state
from tetherlift.sim.state import TrueState
from tetherlift.validation import as_array
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

log = logging.getLogger(__name__)

STABLE_OMEGA_H = 0.5  # RK4 sub-steps keep (fastest cable mode) x (sub-step) below this
CAPTURE_GAP_M = 1e-4  # a cable this close to its length is a tension candidate
STABILIZATION_PER_STEP = 0.2  # Baumgarte rate x sub-step
CONTACT_OMEGA_H = 0.3  # a rigid payload's floor contact: its natural frequency x sub-step
TAUT_REPORT_TOL_M = 1e-7


class Simulator:
    """Coupled team-cables-payload simulator (the only code that knows payload and cables).

    Parameters
    ----------
    team, payload, cables : the physical parameters (see :mod:`tetherlift.sim.params`); the
        payload a point mass (:class:`Payload`) or a rigid body (:class:`RigidPayload`).
    uav_positions : (n, 3) m, initial UAV centres.
    payload_position : (3,) m, initial payload position (a rigid body's centre of mass);
        ``None`` hangs it at rest at the lowest point the cables allow (a rigid body in its
        hanging pose, or at ``payload_euler`` if given).
    payload_euler : (3,) rad, a rigid payload's initial ZYX Euler angles (default level).
    payload_omega : (3,) rad/s, its initial body rates (default zero).
    uav_velocities, payload_velocity : initial velocities, m/s (default zero).
    uav_euler : (n, 3) rad initial ZYX Euler angles (default level).
    ground : a floor, or ``None``.
    obstacles : cylinders, reported on, never enforced.
    attitude_model : ``"euler"`` (the paper's (1d)-(1f), default) or ``"so3"``.
    faults : :class:`Faults` (rotors stopping, cables cut, at given times), default none.
    wind : :class:`Wind` (mean and gusts, by drag on the UAVs and the payload), default none.
    kinematic : (n,) bool, UAVs that follow the accelerations given to :meth:`step` and
        :meth:`advance` (``uav_accel``; zero: held still) whatever the cables pull, as if
        infinitely heavy: a UAV on a test stand, or flown along a recorded trajectory.
        Their thrust and extra force are ignored; their attitude still follows the torques.
    dt : s, the fixed step.
    start_tolerance_m : a start whose cables are over-stretched by at most this is repaired by
        moving the payload to the nearest feasible point (``notices`` says so); beyond it, an
        error.
    """

    def __init__(
        self,
        team: UavTeam,
        payload: Payload | RigidPayload,
        cables: Cables,
        uav_positions,
        payload_position=None,
        *,
        payload_euler=None,
        payload_omega=None,
        uav_velocities=None,
        payload_velocity=None,
        uav_euler=None,
        ground: Ground | None = None,
        obstacles: Sequence[Cylinder] = (),
        attitude_model: str | AttitudeModel = "euler",
        faults: Faults | None = None,
        wind: Wind | None = None,
        kinematic=None,
        dt: float = 1e-3,
        start_tolerance_m: float = 0.02,
    ) -> None:
        n = team.n
        if cables.n != n:
            raise ConfigError(f"cables.lengths: {cables.n} cables for {n} UAVs; need one per UAV")
        dt = float(as_array("dt", dt, ()))
        if not 0.0 < dt <= 0.05:
            raise ConfigError(f"dt: must be in (0, 0.05] s, got {dt}")
        try:
            att = (
                attitude_model
                if isinstance(attitude_model, AttitudeModel)
                else AttitudeModel[str(attitude_model).upper()]
            )
        except KeyError:
            raise ConfigError(
                f"attitude_model: expected 'euler' or 'so3', got {attitude_model!r}"
            ) from None
        self.kinematic = np.zeros(n, dtype=bool)
        if kinematic is not None:
            self.kinematic = np.asarray(kinematic, dtype=bool).reshape(-1)
            if self.kinematic.shape != (n,):
                raise ConfigError(f"kinematic: one flag per UAV ({n}), got {kinematic!r}")
        check_mass_ratio(team.mass, payload.mass, self.kinematic)
        self.rigid = isinstance(payload, RigidPayload)
        if self.rigid and payload.attachments.shape[0] != n:
            raise ConfigError(
                f"payload.attachments: {payload.attachments.shape[0]} attachment points for "
                f"{n} cables; need one per cable"
            )
        if not self.rigid and (payload_euler is not None or payload_omega is not None):
            raise ConfigError("payload_euler: a point-mass payload has no attitude")
        peuler = as_array("payload_euler", 0.0 if payload_euler is None else payload_euler, (3,))
        pomega = as_array("payload_omega", 0.0 if payload_omega is None else payload_omega, (3,))
        pquat = np.array(quat_from_euler(*peuler))
        protation = np.eye(3)
        rotation_from_quat(*pquat, protation)
        self._start_arms = (protation @ payload.attachments.T).T if self.rigid else np.zeros((n, 3))
        self.team, self.payload, self.cables, self.ground = team, payload, cables, ground
        self.faults, self.wind = faults, wind
        self.obstacles = tuple(obstacles)
        self.attitude_model = att
        self.notices: list[str] = []
        pos = as_array("uav_positions", uav_positions, (n, 3))
        vel = as_array("uav_velocities", 0.0 if uav_velocities is None else uav_velocities, (n, 3))
        pvel = as_array(
            "payload_velocity", 0.0 if payload_velocity is None else payload_velocity, (3,)
        )
        euler = as_array("uav_euler", 0.0 if uav_euler is None else uav_euler, (n, 3))
        if np.any(np.abs(euler[:, 1]) >= 0.5 * math.pi - 1e-6):
            raise ConfigError("uav_euler: pitch must be inside (-pi/2, pi/2)")
        ppos = self._feasible_start(pos, payload_position, float(start_tolerance_m))
        if self.rigid and payload_position is None and payload_euler is None:
            ppos, pquat = hanging_pose(pos, cables.length, payload.attachments, ppos)
            rotation_from_quat(*pquat, protation)
            self._start_arms = (protation @ payload.attachments.T).T
        lowest = ppos[2:3]
        if self.rigid:
            lowest = ppos[2:3] + np.min((protation @ payload.corners.T)[2])
        if ground is not None:
            for name, z in (("uav_positions", pos[:, 2]), ("payload_position", lowest)):
                below = np.flatnonzero(z < ground.height - 1e-9)
                if below.size:
                    raise ConfigError(
                        f"{name}[{int(below[0])}]: z = {z[below[0]]} m is below the ground at "
                        f"{ground.height} m"
                    )
        self.model = self._pack_model(dt)
        self._state, self._layout = make_state(n, len(self.obstacles))
        self._ws = make_workspace(n)
        self._bind()
        st = self._state
        st.uav_pos[:] = pos
        st.uav_vel[:] = vel
        st.payload_pos[:] = ppos
        st.payload_vel[:] = pvel
        if self.rigid:
            st.payload_quat[:] = pquat
            st.payload_omega[:] = pomega
            st.payload_rotation[:] = protation
        st.wind[:] = self.model.wind_mean
        st.rng[0] = stream_state(self.wind.seed if self.wind is not None else 0)
        st.euler[:] = euler
        for i in range(n):
            st.quat[i] = quat_from_euler(*euler[i])
        pack_attitude(int(att), st.euler, st.euler_rate, st.quat, st.body_rate, self._ws.att_y)
        unpack_attitude(
            int(att), self._ws.att_y, st.euler, st.euler_rate, st.quat, st.body_rate, st.rotation
        )
        refresh_reports(self.model, st)  # the cables' anchors first
        r = np.linalg.norm(pos - st.cable_anchor, axis=1)
        st.taut[:] = r >= cables.length - TAUT_REPORT_TOL_M
        self._zeros = {shape: np.zeros(shape) for shape in ((n,), (n, 3), (3,))}

    # ------------------------------------------------------------------ construction
    def _feasible_start(self, uav_pos: np.ndarray, payload_position, tol: float) -> np.ndarray:
        """The payload's start: each cable holds it at its anchor, the centre of mass plus
        its arm at the start attitude, so the centre is found as a point mass held by UAVs
        moved by minus the arms."""
        lengths = self.cables.length
        pos = uav_pos - self._start_arms
        if payload_position is None:
            return lowest_feasible_point(pos, lengths)
        ppos = as_array("payload_position", payload_position, (3,))
        span = np.linalg.norm(pos - ppos, axis=1)
        over = span - lengths
        worst = int(np.argmax(over))
        if over[worst] <= 0.0:
            return ppos
        if over[worst] > tol:
            raise ConfigError(
                f"cables.lengths[{worst}]: cable {worst + 1} is {lengths[worst]} m long but UAV "
                f"{worst + 1} (uav_positions[{worst}]) starts {span[worst]:.4f} m from the "
                f"payload (over by {over[worst]:.4f} m, more than the {tol} m start tolerance)"
            )
        fixed = nearest_feasible_point(ppos, pos, lengths)
        # land exactly on the spheres the repair touches (SLSQP may stop a hair outside)
        fixed_span = np.linalg.norm(pos - fixed, axis=1)
        shrink = fixed_span > lengths
        if np.any(shrink):
            fixed = nearest_feasible_point(fixed, pos, lengths - 1e-12)
        moved = float(np.linalg.norm(fixed - ppos))
        msg = (
            f"start repaired: cable {worst + 1} was over-stretched by {over[worst] * 1e3:.2f} mm; "
            f"payload moved {moved * 1e3:.2f} mm to {np.round(fixed, 4).tolist()}"
        )
        self.notices.append(msg)
        log.info(msg)
        return fixed

    def _pack_model(self, dt: float) -> ModelArrays:
        team, cables = self.team, self.cables
        faults = Faults.none(team.n) if self.faults is None else self.faults
        wind = Wind() if self.wind is None else self.wind
        faults.check(team.n)
        substeps = 1
        if cables.model == CableModel.ELASTIC:
            inv_mass = 1.0 / float(np.min(team.mass)) + 1.0 / self.payload.mass
            rate = max(
                math.sqrt(float(np.max(cables.stiffness)) * inv_mass),
                float(np.max(cables.damping)) * inv_mass,
            )
            substeps = max(1, math.ceil(rate * dt / STABLE_OMEGA_H))
        obs = self.obstacles
        tracks = CylinderTracks.of(obs)
        ground = self.ground
        payload = self.payload
        h = dt / substeps
        omega = CONTACT_OMEGA_H / h
        inertia = payload.inertia if self.rigid else np.eye(3)
        return ModelArrays(
            dt=dt,
            substeps=int(substeps),
            gravity=GRAVITY_M_S2,
            attitude_model=int(self.attitude_model),
            uav_mass=team.mass,
            uav_inv_mass=np.where(self.kinematic, 0.0, 1.0 / team.mass),
            uav_inertia=team.inertia,
            body_radius=team.body_radius,
            thrust_min=team.thrust_min,
            thrust_max=team.thrust_max,
            torque_max=team.torque_max,
            payload_mass=payload.mass,
            payload_drag=payload.drag,
            payload_rigid=self.rigid,
            payload_inertia=np.array(inertia, dtype=float),
            payload_inv_inertia=np.linalg.inv(inertia),
            payload_angular_drag=payload.angular_drag if self.rigid else 0.0,
            payload_attach=payload.attachments.copy() if self.rigid else np.zeros((team.n, 3)),
            payload_corners=payload.corners if self.rigid else np.zeros((0, 3)),
            contact_stiffness=payload.mass * omega * omega / 4.0,  # about four corners rest
            contact_damping=payload.mass * omega / 2.0,  # so critically damped
            cable_model=int(cables.model),
            cable_length=cables.length.copy(),  # a cut cable's grows out of reach
            cable_stiffness=cables.stiffness,
            cable_damping=cables.damping,
            capture_gap_m=CAPTURE_GAP_M,
            stabilization_rate=STABILIZATION_PER_STEP / (dt / substeps),
            ground_enabled=ground is not None,
            ground_height=0.0 if ground is None else ground.height,
            ground_friction=0.0 if ground is None else ground.friction,
            obstacle_radius=np.array([o.radius for o in obs], dtype=float),
            obstacle_wp_start=tracks.start,
            obstacle_wp_time=tracks.time,
            obstacle_wp_xy=tracks.xy,
            obstacle_velocity=tracks.velocity,
            uav_lost_time=faults.uav_lost_s.copy(),
            cable_cut_time=faults.cable_cut_s.copy(),
            wind_mean=np.array(wind.mean_m_s),
            gust_sigma=np.array(wind.gust_m_s),
            gust_time=float(wind.gust_time_s),
            uav_drag=np.zeros(team.n) if self.wind is None else wind.drag_per_uav(team.mass),
        )

    # ------------------------------------------------------------------ stepping
    @property
    def n(self) -> int:
        """Number of UAVs."""
        return self.team.n

    @property
    def dt(self) -> float:
        """Fixed step, s."""
        return self.model.dt

    @property
    def state(self) -> TrueState:
        """A snapshot of the current true state."""
        return TrueState.snapshot(self._layout)

    @property
    def arrays(self) -> tuple[ModelArrays, StateArrays]:
        """The packed model and the live state arrays, for compiled loops built on
        :func:`tetherlift.sim.kernel.step_kernel` (advanced use; the state is mutable)."""
        return self.model, self._state

    @property
    def live_state(self) -> StateArrays:
        """The live state arrays (mutable: what the step kernel advances), for compiled loops;
        :attr:`state` is a copy."""
        return self._state

    @property
    def workspace(self):
        """The scratch arrays the step kernel needs (for loops compiled around it)."""
        return self._ws

    def hover_thrust(self) -> np.ndarray:
        """(n,) N: the thrust of each UAV, level, that carries its own weight and its share of
        the payload's in the current geometry: its weight plus the vertical part of its
        cable's tension, the tensions being the non-negative ones of least norm that hold the
        payload's weight (and, for a rigid body, whose torques about its centre of mass
        cancel; slack cables carry none). The thrusts sum to the whole system's
        weight when the taut cables can hold the payload at rest (otherwise the shares are
        the least-squares ones). ``team.weight`` is the UAVs' weight alone."""
        st = self._state
        span = st.uav_pos - st.cable_anchor
        length = np.linalg.norm(span, axis=1)
        taut = length >= self.cables.length - TAUT_REPORT_TOL_M
        share = np.zeros(self.n)
        if taut.any():
            directions = (span[taut] / length[taut, None]).T  # (3, k), anchor to UAV
            rows = directions
            weight = np.zeros(6 if self.rigid else 3)
            weight[2] = self.payload.mass * GRAVITY_M_S2
            if self.rigid:  # and the torques about the centre of mass balance
                arms = (st.cable_anchor - st.payload_pos)[taut]
                rows = np.vstack([directions, np.cross(arms, directions.T).T])
            tension = np.linalg.pinv(rows) @ weight
            if np.any(tension < 0.0):  # the least-norm solution pushes on a cable
                tension = nnls(rows, weight)[0]
            share[taut] = tension * directions[2]
        return self.team.weight + share

    def _bind(self) -> None:
        """Bind (model, state, workspace) for the held-input step (after the model changes)."""
        self._bound = bind((self.model, self._state, self._ws))

    def _inputs(
        self, steps, thrust, torque, external_force, payload_force, uav_accel, checked=False
    ):
        """The inputs as arrays: each held (its own shape) or, with ``steps``, one row per step
        (a leading axis of ``steps``). Returns them and whether any changes per step. An
        array already of the kernels' shape and type is taken as it is, its values checked by
        the kernel (INPUT_NONFINITE), unless ``checked``: every input converted and checked
        here, naming the one that is wrong."""
        n = self.n
        given = (
            ("thrust", thrust, (n,)),
            ("torque", torque, (n, 3)),
            ("external_force", external_force, (n, 3)),
            ("payload_force", payload_force, (3,)),
            ("uav_accel", uav_accel, (n, 3)),
        )
        arrays, series = [], False
        for name, value, shape in given:
            if value is None:
                arrays.append(self._zeros[shape])  # read-only to the kernels
                continue
            if (  # already what the kernels take: checked at once, not converted
                type(value) is np.ndarray
                and value.shape == shape
                and value.dtype == np.float64
                and value.flags.c_contiguous
                and not checked
            ):
                arrays.append(value)
                continue
            per_step = steps is not None and np.ndim(value) == len(shape) + 1
            arrays.append(as_array(name, value, ((steps, *shape) if per_step else shape)))
            series |= per_step
        if series and not checked:  # the series kernel checks nothing: check all here
            return self._inputs(
                steps, thrust, torque, external_force, payload_force, uav_accel, True
            )
        accel = arrays[[name for name, _, _ in given].index("uav_accel")]
        if uav_accel is not None and not self.kinematic.any() and np.any(accel != 0.0):
            raise ConfigError("uav_accel: only kinematic UAVs follow it (Simulator(kinematic=))")
        return arrays, series

    def set_payload_mass(self, mass_kg: float) -> None:
        """Change the payload's mass from the next step on (cargo picked up or dropped mid-run).

        With elastic cables the number of sub-steps is recomputed for the new mass.
        """
        payload = self.payload.with_mass(mass_kg)
        check_mass_ratio(self.team.mass, payload.mass, self.kinematic)
        self.payload = payload
        self.model = self._pack_model(self.model.dt)
        self._bind()
        self.model.cable_length[self._state.cable_cut] = CUT_LENGTH_M  # still cut

    def check_status(self, status: int) -> None:
        """Raise :class:`SimulationDiverged` for a non-zero status of the step kernel."""
        if status == 0:
            return
        st = self._state
        step, t = int(st.step[0]), float(st.time[0])
        if status == STATUS_TENSION_SOLVE:
            raise SimulationDiverged(step, t, "the cable tension solve (pivot limit reached)")
        raise SimulationDiverged(step, t, LoopStatus(status).quantity)

    def step(
        self, thrust, torque=None, external_force=None, payload_force=None, uav_accel=None
    ) -> TrueState:
        """Advance one step.

        Parameters
        ----------
        thrust : (n,) N, collective thrust along each body z axis (clipped to the limits).
        torque : (n, 3) N m, body-frame torques (clipped); default zero.
        external_force : (n, 3) N, world-frame extra force on each UAV (wind, a push).
        payload_force : (3,) N, world-frame external force on the payload (a push, a hook).
        uav_accel : (n, 3) m/s^2, world-frame acceleration of each kinematic UAV (rows of the
            others must be 0); default zero: the kinematic UAVs keep their velocity.

        Notes
        -----
        Returns the new :class:`TrueState`. Raises :class:`SimulationDiverged` (naming the
        step and the quantity) if the state stops being finite.
        """
        return self.advance(1, thrust, torque, external_force, payload_force, uav_accel)

    def advance(
        self,
        n_steps: int,
        thrust,
        torque=None,
        external_force=None,
        payload_force=None,
        uav_accel=None,
    ) -> TrueState:
        """Advance ``n_steps`` steps in one compiled loop. Each input (as in :meth:`step`) is
        held over the steps, or given per step with a leading axis of ``n_steps`` (thrust
        (n_steps, n), torque (n_steps, n, 3), ...): time-varying inputs at compiled speed."""
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
            raise ConfigError(f"n_steps: must be an integer >= 0, got {n_steps!r}")
        n_steps = int(n_steps)
        arrays, series = self._inputs(
            n_steps, thrust, torque, external_force, payload_force, uav_accel
        )
        ws = self._ws
        try:
            if series:
                shapes = ((self.n,), (self.n, 3), (self.n, 3), (3,), (self.n, 3))
                rows = [
                    np.ascontiguousarray(np.broadcast_to(a, (n_steps, *shape)))
                    for a, shape in zip(arrays, shapes, strict=True)
                ]
                status = advance_series_kernel(self.model, self._state, ws, *rows, n_steps)
            else:
                thrust, torque, force, push, accel = arrays
                if payload_force is not None:
                    ws.payload_push[:] = push
                if uav_accel is not None:
                    ws.accel_held[:] = accel
                status = advance_bound_kernel(self._bound, thrust, torque, force, n_steps)
        finally:  # these inputs last for this call only
            if payload_force is not None:
                ws.payload_push[:] = 0.0
            if uav_accel is not None:
                ws.accel_held[:] = 0.0
        if status == INPUT_NONFINITE:  # name the input (this raises)
            self._inputs(n_steps, thrust, torque, external_force, payload_force, uav_accel, True)
        self.check_status(status)
        return TrueState.snapshot(self._layout)
