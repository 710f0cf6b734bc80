"""The UAVs' own physical parameters: what each vehicle of the team knows about itself.

Both the truth simulator and the flight stack read these (a real team knows its own airframes);
nothing here describes the payload or the cables.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.validation import as_array, require_non_negative, require_positive

GRAVITY_M_S2 = 9.81
"""Magnitude of gravity; the world-frame gravity vector is (0, 0, -GRAVITY_M_S2)."""


@dataclass(frozen=True)
class UavTeam:
    """The n multirotors. Scalars broadcast to every UAV.

    Attributes
    ----------
    mass : (n,) kg
    inertia : (n, 3) kg m^2, principal moments (Ix, Iy, Iz) about the body axes
    body_radius : (n,) m, radius of the sphere that bounds the airframe (clearances use it)
    thrust_max : (n,) N, collective thrust is clipped to [thrust_min, thrust_max]
    thrust_min : (n,) N
    torque_max : (n, 3) N m, body torques are clipped to [-torque_max, torque_max]
    """

    mass: np.ndarray
    inertia: np.ndarray
    body_radius: np.ndarray
    thrust_max: np.ndarray
    thrust_min: np.ndarray
    torque_max: np.ndarray

    @property
    def weight(self) -> np.ndarray:
        """(n,) N, each UAV's weight."""
        return self.mass * GRAVITY_M_S2

    @property
    def n(self) -> int:
        """Number of UAVs."""
        return int(self.mass.shape[0])

    def subset(self, index) -> UavTeam:
        """The UAVs ``index`` (indices or a boolean mask), in that order."""
        return UavTeam(**{f.name: getattr(self, f.name)[index].copy() for f in fields(self)})

    @classmethod
    def build(
        cls,
        n: int,
        mass=4.0,
        inertia=(0.08, 0.08, 0.14),
        body_radius=0.3,
        thrust_max=None,
        thrust_min=0.0,
        torque_max=(5.0, 5.0, 2.0),
    ) -> UavTeam:
        """Validate and broadcast per-UAV parameters.

        ``thrust_max`` defaults to 4 times each UAV's weight (a thrust-to-weight ratio of 4).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
            raise ConfigError(f"uav count: must be an integer >= 3, got {n!r}")
        n = int(n)
        m = as_array("uav.mass", mass, (n,))
        require_positive("uav.mass", m)
        inertia_arr = as_array("uav.inertia", inertia, (n, 3))
        require_positive("uav.inertia", inertia_arr)
        radius = as_array("uav.body_radius", body_radius, (n,))
        require_positive("uav.body_radius", radius)
        if thrust_max is None:
            thrust_max = 4.0 * GRAVITY_M_S2 * m
        tmax = as_array("uav.thrust_max", thrust_max, (n,))
        require_positive("uav.thrust_max", tmax)
        tmin = as_array("uav.thrust_min", thrust_min, (n,))
        require_non_negative("uav.thrust_min", tmin)
        bad = np.flatnonzero(tmin >= tmax)
        if bad.size:
            i = int(bad[0])
            raise ConfigError(
                f"uav.thrust_min[{i}]: must be below uav.thrust_max ({tmin[i]} >= {tmax[i]})"
            )
        torque = as_array("uav.torque_max", torque_max, (n, 3))
        require_positive("uav.torque_max", torque)
        return cls(m, inertia_arr, radius, tmax, tmin, torque)


def formation_radius_m(positions) -> float:
    """The RMS horizontal distance (m) of a team's positions ((n, 3) m) from their centroid:
    the size of its formation, from what the team knows of itself."""
    xy = np.asarray(positions, dtype=float).reshape(-1, 3)[:, :2]
    return float(np.sqrt(np.mean(np.sum((xy - xy.mean(axis=0)) ** 2, axis=1))))
