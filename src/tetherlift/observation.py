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

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


class ObservationArrays(NamedTuple):
    """The packed, mutable form the compiled kernels read (fields as in :class:`Observation`)."""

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


@dataclass(frozen=True)
class Observation:
    """An immutable snapshot of what the team knows at ``time_s``.

    Attributes
    ----------
    time_s : s
    uav_position : (n, 3) m
    uav_velocity : (n, 3) m/s
    euler : (n, 3) rad, ZYX angles (roll, pitch, yaw)
    euler_rate : (n, 3) rad/s
    body_rate : (n, 3) rad/s, body frame
    thrust_command : (n,) N, the last collective thrust each UAV commanded
    torque_command : (n, 3) N m, the last body torques each UAV commanded
    obstacle_center : (m, 2) m, cylinder centres in the xy plane
    obstacle_velocity : (m, 2) m/s
    obstacle_radius : (m,) m
    target : (3,) m, the transport target
    """

    time_s: float
    uav_position: np.ndarray
    uav_velocity: np.ndarray
    euler: np.ndarray
    euler_rate: np.ndarray
    body_rate: np.ndarray
    thrust_command: np.ndarray
    torque_command: np.ndarray
    obstacle_center: np.ndarray
    obstacle_velocity: np.ndarray
    obstacle_radius: np.ndarray
    target: np.ndarray

    @property
    def n(self) -> int:
        """Number of UAVs."""
        return int(self.uav_position.shape[0])

    @classmethod
    def snapshot(cls, arrays: ObservationArrays) -> Observation:
        """Copy packed observation buffers into a read-only snapshot."""

        def frozen(a: np.ndarray) -> np.ndarray:
            c = np.array(a, dtype=float)
            c.flags.writeable = False
            return c

        return cls(
            float(arrays.time[0]),
            frozen(arrays.uav_pos),
            frozen(arrays.uav_vel),
            frozen(arrays.euler),
            frozen(arrays.euler_rate),
            frozen(arrays.body_rate),
            frozen(arrays.thrust_cmd),
            frozen(arrays.torque_cmd),
            frozen(arrays.obstacle_center),
            frozen(arrays.obstacle_velocity),
            frozen(arrays.obstacle_radius),
            frozen(arrays.target),
        )

    def pack(self) -> ObservationArrays:
        """Packed, writable copies of the fields, in the kernels' layout."""
        return ObservationArrays(
            np.array([self.time_s], dtype=float),
            *(
                np.array(a, dtype=float)
                for a in (
                    self.uav_position,
                    self.uav_velocity,
                    self.euler,
                    self.euler_rate,
                    self.body_rate,
                    self.thrust_command,
                    self.torque_command,
                    self.obstacle_center,
                    self.obstacle_velocity,
                    self.obstacle_radius,
                    self.target,
                )
            ),
        )
