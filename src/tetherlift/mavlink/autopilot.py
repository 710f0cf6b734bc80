"""The simulated vehicles' own autopilot: what PX4's controllers do on each vehicle.

This is the truth side of the simulated fleet (:mod:`tetherlift.mavlink.sitl`): each vehicle
flies what its commander (:class:`~tetherlift.mavlink.px4.OffboardVehicle`) says, with its
own controllers, at the simulator's step:

* ``OFFBOARD_ATTITUDE``: the attitude setpoint tracked by the attitude law (20), the thrust
  as given (SET_ATTITUDE_TARGET);
* ``OFFBOARD_POSITION``, ``HOLD``, ``LAND``: its own position loop, the paper's sliding-mode
  law (18) with a disturbance observer (15) that takes up the cable's pull as PX4's hover
  thrust estimator and integrators do, on the reference the commander writes (the
  setpoint, the place the hold began, a descent);
* ``DISARMED``: no thrust and no torque (the fleet holds a disarmed vehicle on its stand).

The vehicle's state estimate is its true state (a PX4 EKF2 with a good external vision
fix); the bridge's team side still reads only what the vehicles send.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from tetherlift.contracts import (
    STATUS_CONTROL_NONFINITE,
    CommandArrays,
    ObservationArrays,
    ReferenceArrays,
    SensorSignals,
    SimulatorSignals,
)
from tetherlift.control.position import position_law
from tetherlift.control.stack import (
    advance_observer,
    attitude_stage,
    inputs_finite,
    read_observer,
)
from tetherlift.jit import kernel
from tetherlift.mavlink.px4 import Flight
from tetherlift.rotations import thrust_direction_from_euler
from tetherlift.sim.kernel import step_kernel
from tetherlift.sim.sensors import observe

FLIGHT_ATTITUDE = int(Flight.OFFBOARD_ATTITUDE)
FLIGHT_DISARMED = int(Flight.DISARMED)


class Setpoints(NamedTuple):
    """What each vehicle's commander asks its controllers for (world ENU, body FLU, SI)."""

    flight: np.ndarray  # (n,) int64, px4.Flight
    euler: np.ndarray  # (n, 3) rad, the attitude setpoint (roll, pitch, yaw; ZYX)
    thrust: np.ndarray  # (n,) N, the thrust setpoint
    ref: ReferenceArrays  # the position loop's reference (setpoint, hold, descent)


class AutopilotSignals(NamedTuple):
    """The autopilot's box: the vehicles' state in, their setpoints in, commands out."""

    obs: ObservationArrays  # in: each vehicle's own state estimate
    setpoints: Setpoints  # in
    cmd: CommandArrays  # out: views of the autopilot state's thrust and torque commands


def make_setpoints(start: np.ndarray) -> Setpoints:
    """Every vehicle disarmed, the position reference at ``start`` (n, 3) m."""
    n = start.shape[0]
    zeros = np.zeros((n, 3))
    ref = ReferenceArrays(start.copy(), zeros.copy(), zeros.copy(), zeros.copy(), np.zeros(n))
    return Setpoints(np.zeros(n, dtype=np.int64), zeros.copy(), np.zeros(n), ref)


@kernel
def autopilot_step(params, cs, signals):
    """One step of every vehicle's controllers (``params``, ``cs``: the flight stack's
    ControlParams and ControlState); returns 0, or CONTROL_NONFINITE."""
    obs, sp = signals.obs, signals.setpoints
    if not inputs_finite(obs, sp.ref):
        return STATUS_CONTROL_NONFINITE
    first = read_observer(params, cs, obs)
    finite = True
    for i in range(obs.uav_pos.shape[0]):
        flight = sp.flight[i]
        if flight == FLIGHT_ATTITUDE:
            m = params.mass[i]
            thrust = min(params.thrust_max[i], max(params.thrust_min[i], sp.thrust[i]))
            cs.thrust_cmd[i] = thrust
            roll, pitch, yaw = obs.euler[i, 0], obs.euler[i, 1], obs.euler[i, 2]
            d0, d1, d2 = thrust_direction_from_euler(roll, pitch, yaw)
            cs.known_force[i, 0] = thrust * d0
            cs.known_force[i, 1] = thrust * d1
            cs.known_force[i, 2] = thrust * d2 - m * params.gravity
            for c in range(3):
                cs.euler_d[i, c] = sp.euler[i, c]
                cs.euler_rate_d[i, c] = 0.0
        else:
            position_law(i, params, obs, sp.ref, cs)
        finite = attitude_stage(i, params, obs, cs, first) and finite
        if flight == FLIGHT_DISARMED:
            cs.thrust_cmd[i] = 0.0
            for c in range(3):
                cs.torque_cmd[i, c] = 0.0
    advance_observer(params, cs)
    return 0 if finite else STATUS_CONTROL_NONFINITE


@kernel
def fly_vehicles(sensor, sensing, autopilot, piloting, model, truth, simulating, n_steps):
    """``n_steps`` steps of the fleet: each vehicle's state estimate, its autopilot, the truth
    simulator. ``sensor`` and ``autopilot`` are :class:`~tetherlift.contracts.BoxArrays`, the
    others their signals and the simulator's model and (state, workspace); returns the first
    status that is not 0, or 0."""
    for _ in range(n_steps):
        observe(sensor.params, sensor.state, sensing)
        status = autopilot_step(autopilot.params, autopilot.state, piloting)
        if status != 0:
            return status
        status = step_kernel(model, truth, simulating)
        if status != 0:
            return status
    return 0


def fleet_signals(sim, sensor_obs, sensor_readings, setpoints, cs):
    """The fleet loop's signals on a simulator, its vehicles' observation buffers, their
    setpoints and the autopilot's state ``cs``."""
    model, st = sim.arrays
    cmd = CommandArrays(cs.thrust_cmd, cs.torque_cmd)
    return (
        SensorSignals(model, st, sensor_readings, sensor_obs),
        AutopilotSignals(sensor_obs, setpoints, cmd),
        SimulatorSignals(cmd, np.zeros((sim.n, 3))),
    )
