"""The signals that pass between the boxes of the closed loop, with their units and frames.

One control step of :mod:`tetherlift.loop` moves these packed arrays (named tuples of numpy
arrays, which the compiled kernels read and write in place) from box to box::

    truth --sensors--> SensorReadings --state estimator--+
      (or, ideal: straight into the observation)         |
                                                         v
    ObservationArrays ------------------------------+--> planner --> ReferenceArrays
                                                   |       ^              |
                                                   |       EstimateArrays |
                                                   v       |              v
                                                  controller (tension observer + flight laws)
                                                          |
                                                   CommandArrays --> truth

plus what each plug-in reports for the log (:class:`PlannerReport`, :class:`ControllerReport`,
:class:`EstimatorHealth`).
Nothing here carries the payload's mass or state or the cables: the planner and the controller
are handed these and their own parameters and state, nothing else (the information boundary,
see :mod:`tetherlift.observation`).

Frames and units everywhere: world frame, z up, SI units; Euler angles ZYX stored
``(roll, pitch, yaw)``; body rates and torques in the body frame. Shapes: n UAVs, m cylinders.

:class:`LoopStatus` is the status a step returns, shared by the kernels and Python.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any, NamedTuple

import numpy as np


class LoopStatus(IntEnum):
    """What a run of closed-loop steps (or of the simulator's) ended on; kernels return the
    integer. 1-7: the simulator's state stopped being finite, in this quantity."""

    OK = 0
    UAV_POSITION_NONFINITE = 1
    UAV_VELOCITY_NONFINITE = 2
    UAV_ATTITUDE_NONFINITE = 3
    UAV_BODY_RATES_NONFINITE = 4
    PAYLOAD_POSITION_NONFINITE = 5
    PAYLOAD_VELOCITY_NONFINITE = 6
    CABLE_TENSION_NONFINITE = 7
    PAYLOAD_ATTITUDE_NONFINITE = 8  # a rigid payload's quaternion
    PAYLOAD_RATES_NONFINITE = 9  # a rigid payload's body rates
    TENSION_SOLVE = 100  # the simulator's cable tension solve failed
    INPUT_NONFINITE = 101  # an input given to the simulator from Python was not finite
    CONTROL_NONFINITE = 200  # the controller's command (or its inputs) was not finite
    REPLAN = 201  # a planner's step asks for a route (not an error: the host routes, goes on)
    UAV_LOST = 202  # the loss monitor called a UAV lost (not an error: the team re-forms)

    @property
    def quantity(self) -> str:
        """What stopped being finite ("UAV position", ...), for the NONFINITE members."""
        name = self.name.removesuffix("_NONFINITE")
        return "" if name == self.name else name.replace("_", " ").lower().replace("uav", "UAV")


class BoxArrays(NamedTuple):
    """One box of the loop as its step reads them: ``params`` fixed, ``state`` its own and
    mutable (each a named tuple of numbers and arrays). Every box's ``build`` gives one."""

    params: Any
    state: Any


# the statuses a box's step returns, as plain integers for the kernels
STATUS_OK = int(LoopStatus.OK)
STATUS_CONTROL_NONFINITE = int(LoopStatus.CONTROL_NONFINITE)
STATUS_REPLAN = int(LoopStatus.REPLAN)
STATUS_UAV_LOST = int(LoopStatus.UAV_LOST)
STATUS_TENSION_SOLVE = int(LoopStatus.TENSION_SOLVE)


class SensorReadings(NamedTuple):
    """What the lab kind of sensors (:class:`~tetherlift.sim.sensors.LabSensors`) deliver in
    one control step: each UAV's own IMU samples, and the motion-capture frames that arrive
    now. The team's state estimator reads these and nothing else of the UAVs' motion."""

    time: np.ndarray  # (1,) s, now
    gyro: np.ndarray  # (n, 3) rad/s, body rates as measured (body frame, with bias and noise)
    accel: np.ndarray  # (n, 3) m/s^2, specific force as measured (body frame)
    frame_new: np.ndarray  # (n,) bool, a frame of UAV i arrived this step
    frame_time: np.ndarray  # (n,) s, when UAV i's last frame was exposed
    frame_pos: np.ndarray  # (n, 3) m, its position (world frame)
    frame_quat: np.ndarray  # (n, 4) its attitude, unit quaternion (w, x, y, z), body to world


class EstimatorHealth(NamedTuple):
    """What each UAV's state estimator reports of itself (the log and the metrics read it)."""

    fix_age_s: np.ndarray  # (n,) s, since the last motion-capture frame it accepted
    frames_accepted: np.ndarray  # (n,) int64
    frames_rejected: np.ndarray  # (n,) int64, by the innovation gate
    resets: np.ndarray  # (n,) int64, re-initialisations on frames after a long rejection


class LossReport(NamedTuple):
    """Which UAVs the team has dropped, when and why (the log and the metrics read it;
    :mod:`tetherlift.estimation.loss_monitor` writes it)."""

    lost: np.ndarray  # (n,) bool
    detected_at_s: np.ndarray  # (n,) s, when (NaN: never)
    cause: np.ndarray  # (n,) int64, LossCause


def make_loss_report(n: int) -> LossReport:
    """No UAV lost."""
    return LossReport(
        lost=np.zeros(n, dtype=np.bool_),
        detected_at_s=np.full(n, np.nan),
        cause=np.zeros(n, dtype=np.int64),
    )


class ObservationArrays(NamedTuple):
    """What the team measures and knows at one instant (see :class:`Observation`)."""

    time: np.ndarray  # (1,) s, when the measurement was taken (delay already applied)
    uav_pos: np.ndarray  # (n, 3) m
    uav_vel: np.ndarray  # (n, 3) m/s
    euler: np.ndarray  # (n, 3) rad
    euler_rate: np.ndarray  # (n, 3) rad/s
    body_rate: np.ndarray  # (n, 3) rad/s, body frame
    thrust_cmd: np.ndarray  # (n,) N, each UAV's last thrust command
    torque_cmd: np.ndarray  # (n, 3) N m, each UAV's last torque command, body frame
    obstacle_center: np.ndarray  # (m, 2) m
    obstacle_velocity: np.ndarray  # (m, 2) m/s
    obstacle_radius: np.ndarray  # (m,) m
    target: np.ndarray  # (3,) m


class EstimateArrays(NamedTuple):
    """The controller's estimates of what it cannot measure, for the planner."""

    tension: np.ndarray  # (n, 3) N, T^_i: cable i's tension, pointing from payload to UAV i
    tension_rate: np.ndarray  # (n, 3) N/s, its rate


class ReferenceArrays(NamedTuple):
    """Desired motion of every UAV (the planner's output, the controller's input)."""

    pos: np.ndarray  # (n, 3) m
    vel: np.ndarray  # (n, 3) m/s
    acc: np.ndarray  # (n, 3) m/s^2
    jerk: np.ndarray  # (n, 3) m/s^3
    yaw: np.ndarray  # (n,) rad


class CommandArrays(NamedTuple):
    """What each UAV's actuators are asked for (before the vehicle's own saturation)."""

    thrust: np.ndarray  # (n,) N, collective thrust along the body z axis
    torque: np.ndarray  # (n, 3) N m, body frame


class CostTerm(IntEnum):
    """The slots of a planner's ``report.cost`` (and the log's columns, PLANNER_COST_TERMS):
    J1 of the estimated tensions (N^2), then J2 (m^2/s) and its three parts, in this order
    (a kernel writes J2's parts as the slice from J2_SPACING)."""

    J1_EST = 0
    J2 = 1
    J2_SPACING = 2
    J2_OBSTACLES = 3
    J2_TARGET = 4


PLANNER_COST_TERMS = ("J1_est", "J2", "J2_spacing", "J2_obstacles", "J2_target")
COST_J1 = int(CostTerm.J1_EST)  # the slots as plain integers, for the kernels
COST_J2 = int(CostTerm.J2)
COST_J2_PARTS = int(CostTerm.J2_SPACING)  # J2's parts: cost[COST_J2_PARTS:]


class PlannerReport(NamedTuple):
    """What a planner tells the host and the log (a planner may leave any of it at zero)."""

    cost: np.ndarray  # (5,) J1 of the estimated tensions (N^2), J2 and its spacing, obstacle
    # and target parts (m^2/s): PLANNER_COST_TERMS
    payload_est: np.ndarray  # (3,) m, where the planner believes the payload is
    route_index: np.ndarray  # (1,) int64, the waypoint it flies to (= waypoints: the target)
    stalls: np.ndarray  # (1,) int64, stalls noticed so far


class ControllerReport(NamedTuple):
    """What a controller tells the log."""

    euler_d: np.ndarray  # (n, 3) rad, desired attitude
    euler_rate_d: np.ndarray  # (n, 3) rad/s, desired attitude rates
    saturated: np.ndarray  # (n, 3) bool: thrust, tilt, torque limit active this step


class Signals(NamedTuple):
    """Every signal buffer of one loop (what the log records, besides the truth)."""

    readings: SensorReadings
    health: EstimatorHealth
    losses: LossReport
    obs: ObservationArrays
    est: EstimateArrays  # the controller's: each UAV's cable plus the air's push on it
    cable: EstimateArrays  # the cables' alone (tetherlift.estimation.air_separation)
    ref: ReferenceArrays
    cmd: CommandArrays
    planner: PlannerReport
    controller: ControllerReport


# The signals of each box's step. Every box of the loop is one function
# ``step(params, state, signals) -> status``: ``params`` fixed, ``state`` its own and mutable,
# ``signals`` one of these named tuples (read the fields marked in, write those marked out),
# ``status`` a LoopStatus as an int (OK: carry on).


class SensorSignals(NamedTuple):
    """The sensors' (:func:`~tetherlift.sim.sensors.observe`): the only box that reads the
    truth."""

    model: Any  # in: the simulator's ModelArrays (obstacles, gravity)
    truth: Any  # in: the simulator's StateArrays now
    readings: SensorReadings  # out: the lab kind's IMU samples and frames of this step
    obs: ObservationArrays  # out: the ideal kind's view of the team; the obstacles (both)


class EstimatorSignals(NamedTuple):
    """The state estimator's (:func:`~tetherlift.estimation.state_estimator.estimate_states`)."""

    readings: SensorReadings  # in
    obs: ObservationArrays  # out: each UAV's state now


class PlannerSignals(NamedTuple):
    """A planner's (:class:`~tetherlift.plugins.Planner`)."""

    obs: ObservationArrays  # in
    est: EstimateArrays  # in: the cables' tension estimates of the step before
    ref: ReferenceArrays  # out (in on the first step: the reference taken over, at rest)
    report: PlannerReport  # out


class ControllerSignals(NamedTuple):
    """A controller's (:class:`~tetherlift.plugins.Controller`)."""

    obs: ObservationArrays  # in
    ref: ReferenceArrays  # in
    est: EstimateArrays  # out: each UAV's tension estimate (cable plus air)
    cmd: CommandArrays  # out
    report: ControllerReport  # out


class AirSignals(NamedTuple):
    """The air separation's (:func:`~tetherlift.estimation.air_separation.separate_air`)."""

    ref: ReferenceArrays  # in
    est: EstimateArrays  # in: the controller's
    cable: EstimateArrays  # out: the cables' share


class MonitorSignals(NamedTuple):
    """The loss monitor's (:func:`~tetherlift.estimation.loss_monitor.watch_losses`; it
    writes its :class:`LossReport` into its state)."""

    obs: ObservationArrays  # in
    est: EstimateArrays  # in: the controller's
    ref: ReferenceArrays  # in


class SimulatorSignals(NamedTuple):
    """The truth simulator's (:func:`~tetherlift.sim.kernel.step_kernel`; its state is the
    pair (StateArrays, Workspace))."""

    cmd: CommandArrays  # in: before the actuators' limits
    f_ext: np.ndarray  # in: (n, 3) N, an external world-frame force on each UAV


def make_observation_arrays(n: int, m: int) -> ObservationArrays:
    """Zeroed observation buffers for n UAVs and m obstacles."""
    f = np.zeros
    return ObservationArrays(
        time=f(1),
        uav_pos=f((n, 3)),
        uav_vel=f((n, 3)),
        euler=f((n, 3)),
        euler_rate=f((n, 3)),
        body_rate=f((n, 3)),
        thrust_cmd=f(n),
        torque_cmd=f((n, 3)),
        obstacle_center=f((m, 2)),
        obstacle_velocity=f((m, 2)),
        obstacle_radius=f(m),
        target=f(3),
    )


def make_sensor_readings(n: int) -> SensorReadings:
    """Zeroed readings for n UAVs (no frame arrived)."""
    quat = np.zeros((n, 4))
    quat[:, 0] = 1.0
    return SensorReadings(
        time=np.zeros(1),
        gyro=np.zeros((n, 3)),
        accel=np.zeros((n, 3)),
        frame_new=np.zeros(n, dtype=np.bool_),
        frame_time=np.zeros(n),
        frame_pos=np.zeros((n, 3)),
        frame_quat=quat,
    )


def make_estimator_health(n: int) -> EstimatorHealth:
    """Zeroed health for n UAVs."""
    return EstimatorHealth(
        fix_age_s=np.zeros(n),
        frames_accepted=np.zeros(n, dtype=np.int64),
        frames_rejected=np.zeros(n, dtype=np.int64),
        resets=np.zeros(n, dtype=np.int64),
    )


def make_estimate_arrays(n: int) -> EstimateArrays:
    """Zeroed estimates for n UAVs."""
    return EstimateArrays(tension=np.zeros((n, 3)), tension_rate=np.zeros((n, 3)))


def make_command_arrays(n: int) -> CommandArrays:
    """Zeroed commands for n UAVs."""
    return CommandArrays(thrust=np.zeros(n), torque=np.zeros((n, 3)))


def make_planner_report() -> PlannerReport:
    """A zeroed planner report."""
    return PlannerReport(
        cost=np.zeros(len(PLANNER_COST_TERMS)),
        payload_est=np.zeros(3),
        route_index=np.zeros(1, dtype=np.int64),
        stalls=np.zeros(1, dtype=np.int64),
    )


def make_controller_report(n: int) -> ControllerReport:
    """A zeroed controller report for n UAVs."""
    return ControllerReport(
        euler_d=np.zeros((n, 3)),
        euler_rate_d=np.zeros((n, 3)),
        saturated=np.zeros((n, 3), dtype=np.bool_),
    )
