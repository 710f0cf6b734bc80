"""The true state a step returns: a snapshot, safe to keep.

A snapshot copies the simulator's few state buffers (every field of one dtype lies in one,
:class:`~tetherlift.sim.layout.StateLayout`) and makes a field's array, a view into its copy,
when it is first read: a step from Python costs microseconds, not one copy and one array per
field.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from tetherlift.sim.layout import StateLayout


class PayloadContact(IntEnum):
    """The payload's contact with the floor during the last step."""

    AIRBORNE = 0
    SLIDING = 1
    STICKING = 2


# the contact modes as the kernels compare them, and the floor's tolerances
CONTACT_FREE = int(PayloadContact.AIRBORNE)
CONTACT_SLIDING = int(PayloadContact.SLIDING)
CONTACT_STICKING = int(PayloadContact.STICKING)
CONTACT_TOL_M = 1e-9  # a body this close to the floor touches it
STICK_SPEED = 1e-4  # m/s: below this speed a payload on the floor may stick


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
    payload_pos, payload_vel : (3,) m, m/s, the payload's centre of mass
    payload_quat : (4,) (w, x, y, z), a rigid payload's attitude, body to world
    payload_omega : (3,) rad/s, its body rates (body frame)
    payload_rotation : (3, 3) its rotation, body to world (identity for a point mass)
    cable_anchor : (n, 3) m, where each cable holds the payload (the point mass itself, or
        its attachment point on the rigid body)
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

    __slots__ = ("_copies", "_places", "_views")

    FIELDS = (  # the arrays a snapshot has, by their StateArrays names
        *("uav_pos", "uav_vel", "euler", "euler_rate", "quat", "body_rate", "rotation"),
        *("payload_pos", "payload_vel", "payload_quat", "payload_omega", "payload_rotation"),
        *("cable_anchor", "tension", "taut", "impulse", "uav_on_ground"),
        *("thrust_applied", "torque_applied", "obstacle_center", "uav_clearance"),
        *("cable_hits", "payload_hits", "wind", "cable_cut"),
    )

    def __init__(self, copies: tuple, places: dict) -> None:
        self._copies, self._places, self._views = copies, places, {}

    @classmethod
    def snapshot(cls, layout: StateLayout) -> TrueState:
        """Copy the packed state laid out as ``layout`` (its buffers) into a new snapshot."""
        return cls(tuple(b.copy() for b in layout.buffers), layout.places)

    def _view(self, name: str) -> np.ndarray:
        view = self._views.get(name)
        if view is None:
            k, start, shape = self._places[name]
            size = int(np.prod(shape))
            view = self._views[name] = self._copies[k][start : start + size].reshape(shape)
        return view

    def __getattr__(self, name: str):
        if name in TrueState.FIELDS:
            return self._view(name)
        raise AttributeError(f"TrueState has no field {name!r}")

    def __dir__(self):
        return [*super().__dir__(), *TrueState.FIELDS]

    def __repr__(self) -> str:
        return f"TrueState(time={self.time}, step={self.step}, n={self.uav_pos.shape[0]})"

    @property
    def time(self) -> float:
        """s"""
        return float(self._view("time")[0])

    @property
    def step(self) -> int:
        """Steps taken since the start."""
        return int(self._view("step")[0])

    @property
    def slack_to_taut(self) -> int:
        """Cumulative number of slack-to-taut impacts."""
        return int(self._view("slack_to_taut")[0])

    @property
    def payload_contact(self) -> PayloadContact:
        """The payload's contact with the floor during the last step."""
        return PayloadContact(int(self._view("payload_contact")[0]))

    @property
    def tension_magnitude(self) -> np.ndarray:
        """(n,) N, |T_i|."""
        return np.linalg.norm(self.tension, axis=1)
