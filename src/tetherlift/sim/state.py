"""The true state a step returns: a snapshot, safe to keep."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from tetherlift.sim.layout import StateArrays


class PayloadContact(IntEnum):
    """The payload's contact with the floor during the last step."""

    AIRBORNE = 0
    SLIDING = 1
    STICKING = 2


@dataclass(frozen=True)
class TrueState:
    """Everything the simulator knows after a step. World frame (z up), SI units.

    Attributes
    ----------
    time : s
    step : steps taken since the start
    uav_position, uav_velocity : (n, 3) m, m/s, UAV centres
    euler : (n, 3) rad, ZYX Euler angles (roll, pitch, yaw)
    euler_rate : (n, 3) rad/s
    rotation : (n, 3, 3) body to world
    quaternion : (n, 4) (w, x, y, z), body to world
    body_rate : (n, 3) rad/s, body frame
    payload_position, payload_velocity : (3,) m, m/s
    cable_tension : (n, 3) N, T_i pointing from the payload to UAV i (the cable pulls UAV i
        with -T_i and the payload with +T_i); the RK4-weighted mean over the last step
    cable_taut : (n,) bool
    cable_impulse : (n,) N s, impulse each cable applied at the end of the last step
        (slack-to-taut impacts and velocity corrections)
    slack_to_taut_events : cumulative number of slack-to-taut impacts
    uav_on_ground : (n,) bool
    payload_contact : PayloadContact
    thrust_applied : (n,) N, collective thrust after saturation
    torque_applied : (n, 3) N m, body torques after saturation
    obstacle_center : (m, 2) m
    uav_obstacle_clearance : (n, m) m, UAV body sphere to cylinder surface, negative inside
    cable_hits_obstacle : (n, m) bool, the cable's segment crosses the cylinder (in xy)
    payload_hits_obstacle : (m,) bool
    """

    time: float
    step: int
    uav_position: np.ndarray
    uav_velocity: np.ndarray
    euler: np.ndarray
    euler_rate: np.ndarray
    rotation: np.ndarray
    quaternion: np.ndarray
    body_rate: np.ndarray
    payload_position: np.ndarray
    payload_velocity: np.ndarray
    cable_tension: np.ndarray
    cable_taut: np.ndarray
    cable_impulse: np.ndarray
    slack_to_taut_events: int
    uav_on_ground: np.ndarray
    payload_contact: PayloadContact
    thrust_applied: np.ndarray
    torque_applied: np.ndarray
    obstacle_center: np.ndarray
    uav_obstacle_clearance: np.ndarray
    cable_hits_obstacle: np.ndarray
    payload_hits_obstacle: np.ndarray

    @property
    def tension_magnitude(self) -> np.ndarray:
        """(n,) N, |T_i|."""
        return np.linalg.norm(self.cable_tension, axis=1)

    @classmethod
    def snapshot(cls, st: StateArrays) -> TrueState:
        """Copy the packed arrays into a new snapshot."""
        return cls(
            time=float(st.time[0]),
            step=int(st.step[0]),
            uav_position=st.uav_pos.copy(),
            uav_velocity=st.uav_vel.copy(),
            euler=st.euler.copy(),
            euler_rate=st.euler_rate.copy(),
            rotation=st.rotation.copy(),
            quaternion=st.quat.copy(),
            body_rate=st.body_rate.copy(),
            payload_position=st.payload_pos.copy(),
            payload_velocity=st.payload_vel.copy(),
            cable_tension=st.tension.copy(),
            cable_taut=st.taut.copy(),
            cable_impulse=st.impulse.copy(),
            slack_to_taut_events=int(st.slack_to_taut[0]),
            uav_on_ground=st.uav_on_ground.copy(),
            payload_contact=PayloadContact(int(st.payload_contact[0])),
            thrust_applied=st.thrust_applied.copy(),
            torque_applied=st.torque_applied.copy(),
            obstacle_center=st.obstacle_center.copy(),
            uav_obstacle_clearance=st.uav_clearance.copy(),
            cable_hits_obstacle=st.cable_hits.copy(),
            payload_hits_obstacle=st.payload_hits.copy(),
        )
