"""The true state a step returns: a snapshot, safe to keep."""

from __future__ import annotations

from dataclasses import dataclass, fields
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

    Each field has the name of the packed :class:`~tetherlift.sim.layout.StateArrays` field
    it copies (one name per quantity across the package).

    Attributes
    ----------
    time : s
    step : steps taken since the start
    uav_pos, uav_vel : (n, 3) m, m/s, UAV centres
    euler : (n, 3) rad, ZYX Euler angles (roll, pitch, yaw)
    euler_rate : (n, 3) rad/s
    quat : (n, 4) (w, x, y, z), body to world
    body_rate : (n, 3) rad/s, body frame
    rotation : (n, 3, 3) body to world
    payload_pos, payload_vel : (3,) m, m/s
    tension : (n, 3) N, T_i pointing from the payload to UAV i (the cable pulls UAV i with
        -T_i and the payload with +T_i); the RK4-weighted mean over the last step
    taut : (n,) bool
    impulse : (n,) N s, impulse each cable applied at the end of the last step (slack-to-taut
        impacts and velocity corrections)
    slack_to_taut : cumulative number of slack-to-taut impacts
    uav_on_ground : (n,) bool
    payload_contact : PayloadContact
    thrust_applied : (n,) N, collective thrust after saturation
    torque_applied : (n, 3) N m, body torques after saturation
    obstacle_center : (m, 2) m
    uav_clearance : (n, m) m, UAV body sphere to cylinder surface, negative inside
    cable_hits : (n, m) bool, the cable's segment crosses the cylinder (in xy)
    payload_hits : (m,) bool
    wind : (3,) m/s, the wind now (mean plus gust)
    cable_cut : (n,) bool, the cable has snapped or been released
    """

    time: float
    step: int
    uav_pos: np.ndarray
    uav_vel: np.ndarray
    euler: np.ndarray
    euler_rate: np.ndarray
    quat: np.ndarray
    body_rate: np.ndarray
    rotation: np.ndarray
    payload_pos: np.ndarray
    payload_vel: np.ndarray
    tension: np.ndarray
    taut: np.ndarray
    impulse: np.ndarray
    slack_to_taut: int
    uav_on_ground: np.ndarray
    payload_contact: PayloadContact
    thrust_applied: np.ndarray
    torque_applied: np.ndarray
    obstacle_center: np.ndarray
    uav_clearance: np.ndarray
    cable_hits: np.ndarray
    payload_hits: np.ndarray
    wind: np.ndarray
    cable_cut: np.ndarray

    @property
    def tension_magnitude(self) -> np.ndarray:
        """(n,) N, |T_i|."""
        return np.linalg.norm(self.tension, axis=1)

    @classmethod
    def snapshot(cls, st: StateArrays) -> TrueState:
        """Copy the packed arrays into a new snapshot, field by field name."""
        values = {f.name: getattr(st, f.name).copy() for f in fields(cls)}
        values["time"] = float(st.time[0])
        values["step"] = int(st.step[0])
        values["slack_to_taut"] = int(st.slack_to_taut[0])
        values["payload_contact"] = PayloadContact(int(st.payload_contact[0]))
        return cls(**values)
