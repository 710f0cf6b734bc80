"""Frames and units between tetherlift and MAVLink autopilots.

tetherlift's world frame is ENU (x east, y north, z up) and its body frame FLU (x forward,
y left, z up), quaternions ``(w, x, y, z)`` from body to world. PX4 and ArduPilot speak NED
(x north, y east, z down) and FRD (x forward, y right, z down) in LOCAL_POSITION_NED,
ODOMETRY, ATTITUDE_QUATERNION, SET_ATTITUDE_TARGET and SET_POSITION_TARGET_LOCAL_NED.

Both changes of frame are proper rotations by half a turn, each its own inverse: world
``M`` (about the axis (1, 1, 0)/sqrt(2): x and y swap, z flips) and body ``B`` (about x: y
and z flip). So a vector maps as ``v_ned = M v_enu`` and a body vector as ``v_frd = B v_flu``;
an attitude as ``R_ned_frd = M R_enu_flu B``, its quaternion ``q_M * q * q_B``. Every
function here works both ways.

An autopilot's attitude setpoint carries thrust normalised to [0, 1]; :class:`ThrustMap` is
the linear map to newtons, calibrated from the normalised thrust a vehicle hovers at (PX4's
``MPC_THR_HOVER``) or given as the thrust at full throttle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tetherlift.errors import ConfigError

_HALF = math.sqrt(0.5)
WORLD_TURN = np.array([0.0, _HALF, _HALF, 0.0])  # q_M: ENU <-> NED
BODY_TURN = np.array([0.0, 1.0, 0.0, 0.0])  # q_B: FLU <-> FRD


def world_vector(v) -> np.ndarray:
    """A world-frame vector (..., 3) from ENU to NED, or from NED to ENU."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def body_vector(v) -> np.ndarray:
    """A body-frame vector (..., 3) (rates, torques) from FLU to FRD, or from FRD to FLU."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 0], -v[..., 1], -v[..., 2]], axis=-1)


def _multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def attitude(q) -> np.ndarray:
    """A body-to-world attitude quaternion (w, x, y, z) from ENU/FLU to NED/FRD, or back;
    the sign is chosen with ``w >= 0``."""
    q = np.asarray(q, dtype=float)
    if q.shape != (4,) or not np.all(np.isfinite(q)) or not np.linalg.norm(q) > 0.0:
        raise ConfigError(f"attitude: a finite, non-zero quaternion (w, x, y, z), got {q}")
    out = _multiply(_multiply(WORLD_TURN, q / np.linalg.norm(q)), BODY_TURN)
    return -out if out[0] < 0.0 else out


def yaw(yaw_rad: float) -> float:
    """A heading from ENU (from east, counter-clockwise) to NED (from north, clockwise), or
    back, wrapped to (-pi, pi]."""
    value = math.pi / 2.0 - float(yaw_rad)
    return math.pi - (math.pi - value) % (2.0 * math.pi)


@dataclass(frozen=True)
class ThrustMap:
    """Collective thrust (N) to an autopilot's normalised thrust [0, 1] and back: linear,
    ``normalised = thrust / full_thrust_n``, clipped to [0, 1]."""

    full_thrust_n: float  # N, the thrust at normalised thrust 1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.full_thrust_n) and self.full_thrust_n > 0.0):
            raise ConfigError(f"full_thrust_n: must be > 0 N, got {self.full_thrust_n}")

    @classmethod
    def from_hover(cls, weight_n: float, hover_thrust: float) -> ThrustMap:
        """Calibrated from the normalised thrust ``hover_thrust`` (0, 1) at which a vehicle of
        weight ``weight_n`` (N, everything it carries in the hover included) hovers."""
        if not 0.0 < hover_thrust < 1.0:
            raise ConfigError(f"hover_thrust: must be in (0, 1), got {hover_thrust}")
        return cls(float(weight_n) / float(hover_thrust))

    def normalised(self, thrust_n) -> np.ndarray:
        """Normalised thrust of ``thrust_n`` (N), clipped to [0, 1]."""
        return np.clip(np.asarray(thrust_n, dtype=float) / self.full_thrust_n, 0.0, 1.0)

    def newtons(self, normalised) -> np.ndarray:
        """Thrust (N) of a normalised thrust (clipped to [0, 1] first)."""
        return np.clip(np.asarray(normalised, dtype=float), 0.0, 1.0) * self.full_thrust_n
