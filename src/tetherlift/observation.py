"""The information boundary: everything the flying team is allowed to know.

An :class:`Observation` holds what a real team has at one instant: each UAV's own state (as
from motion capture, possibly noisy and delayed), its own last commands, the obstacles and
the target. It has no field for the payload's mass or state, nor for the cables: the
estimator, the controllers and the planner take an observation and nothing else, so they
cannot read what it does not carry. :func:`tetherlift.sim.sensors.observe` is the only
producer of observations from a simulation; it lives with the simulator.

Frames and units: world frame, z up, SI units. Euler angles are ZYX, stored
``(roll, pitch, yaw)``; body rates are in the body frame.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from tetherlift.contracts import ObservationArrays


@dataclass(frozen=True)
class Observation:
    """An immutable snapshot of what the team knows at ``time``.

    Its fields have the names, units and frames of the packed
    :class:`~tetherlift.contracts.ObservationArrays` the kernels read, and are mapped to them
    by name.

    Attributes
    ----------
    time : s
    uav_pos : (n, 3) m
    uav_vel : (n, 3) m/s
    euler : (n, 3) rad, ZYX angles (roll, pitch, yaw)
    euler_rate : (n, 3) rad/s
    body_rate : (n, 3) rad/s, body frame
    thrust_cmd : (n,) N, the last collective thrust each UAV commanded
    torque_cmd : (n, 3) N m, the last body torques each UAV commanded
    obstacle_center : (m, 2) m, cylinder centres in the xy plane
    obstacle_velocity : (m, 2) m/s
    obstacle_radius : (m,) m
    target : (3,) m, the transport target
    """

    time: float
    uav_pos: np.ndarray
    uav_vel: np.ndarray
    euler: np.ndarray
    euler_rate: np.ndarray
    body_rate: np.ndarray
    thrust_cmd: np.ndarray
    torque_cmd: np.ndarray
    obstacle_center: np.ndarray
    obstacle_velocity: np.ndarray
    obstacle_radius: np.ndarray
    target: np.ndarray

    @property
    def n(self) -> int:
        """Number of UAVs."""
        return int(self.uav_pos.shape[0])

    @classmethod
    def snapshot(cls, arrays: ObservationArrays) -> Observation:
        """Copy packed observation buffers into a read-only snapshot (field by field name)."""

        def frozen(a: np.ndarray) -> np.ndarray:
            c = np.array(a, dtype=float)
            c.flags.writeable = False
            return c

        values = {name: frozen(getattr(arrays, name)) for name in ObservationArrays._fields}
        values["time"] = float(arrays.time[0])
        return cls(**values)

    def pack(self) -> ObservationArrays:
        """Packed, writable copies of the fields, in the kernels' layout (by field name)."""
        values = {f.name: np.array(getattr(self, f.name), dtype=float) for f in fields(self)}
        values["time"] = values["time"].reshape(1)
        return ObservationArrays(**values)
